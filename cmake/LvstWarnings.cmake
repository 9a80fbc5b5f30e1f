# Warnings live on an INTERFACE target that each project target links PRIVATE, so that
# consumers of the libraries never inherit our flags.
add_library(lvst_warnings INTERFACE)
target_compile_options(lvst_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wimplicit-fallthrough
  $<$<BOOL:${LVST_WARNINGS_AS_ERRORS}>:-Werror>)

add_library(lvst_sanitize INTERFACE)
if(LVST_SANITIZE)
  target_compile_options(lvst_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(lvst_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# lvst_target_defaults(<target>): the flags every project target gets.
function(lvst_target_defaults target)
  target_link_libraries(${target} PRIVATE lvst_warnings lvst_sanitize)
endfunction()
