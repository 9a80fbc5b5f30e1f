# The flags every project target gets, set PRIVATE on each target (never through a linked
# interface library: installed targets would then name it), so consumers of the libraries
# never inherit them.
set(LVST_WARNING_FLAGS
  -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wimplicit-fallthrough)

# lvst_target_defaults(<target>)
function(lvst_target_defaults target)
  target_compile_options(${target} PRIVATE ${LVST_WARNING_FLAGS}
                         $<$<BOOL:${LVST_WARNINGS_AS_ERRORS}>:-Werror>)
  if(LVST_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
