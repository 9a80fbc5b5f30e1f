# The flags every project target gets, set PRIVATE on each target (never through a linked
# interface library: installed targets would then name it), so consumers of the libraries
# never inherit them.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(lvst_shadow_flag -Wshadow=local)
else()
  # clang has no -Wshadow=local; its -Wshadow is the nearest (locals shadowing locals).
  set(lvst_shadow_flag -Wshadow)
endif()
set(LVST_WARNING_FLAGS
  -Wall -Wextra -Wpedantic ${lvst_shadow_flag} -Wnon-virtual-dtor -Wcast-align
  -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough)

# LVST_SANITIZE (a -fsanitize list, see CMakeLists.txt) as compile and link flags. Every
# project target gets them, so the `lvst` executable that the tests run is instrumented too.
# Every report aborts the process (-fno-sanitize-recover=all): UBSan's reports otherwise only
# print, and the test would pass.
set(LVST_SANITIZE_COMPILE_FLAGS "")
set(LVST_SANITIZE_LINK_FLAGS "")
if(LVST_SANITIZE)
  set(lvst_sanitizers "${LVST_SANITIZE}")
  if(lvst_sanitizers MATCHES "^(ON|On|on|TRUE|True|true|YES|Yes|yes|1)$")
    set(lvst_sanitizers "address,undefined")
  endif()
  if(NOT lvst_sanitizers MATCHES "^[a-z,_-]+$")
    message(FATAL_ERROR
            "LVST_SANITIZE='${LVST_SANITIZE}': expected a list such as address,undefined")
  endif()
  list(APPEND LVST_SANITIZE_COMPILE_FLAGS -fsanitize=${lvst_sanitizers} -fno-omit-frame-pointer)
  list(APPEND LVST_SANITIZE_LINK_FLAGS -fsanitize=${lvst_sanitizers})
  list(APPEND LVST_SANITIZE_COMPILE_FLAGS -fno-sanitize-recover=all)
endif()
if(LVST_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LVST_BUILD_FUZZERS needs clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  if(NOT LVST_SANITIZE_LINK_FLAGS MATCHES "address")
    message(FATAL_ERROR "LVST_BUILD_FUZZERS needs LVST_SANITIZE to include address")
  endif()
  # Coverage feedback for libFuzzer in every library the targets reach; the fuzz executables
  # themselves link -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt).
  list(APPEND LVST_SANITIZE_COMPILE_FLAGS -fsanitize=fuzzer-no-link)
  list(APPEND LVST_SANITIZE_LINK_FLAGS -fsanitize=fuzzer-no-link)
endif()

# lvst_target_defaults(<target>)
function(lvst_target_defaults target)
  target_compile_options(${target} PRIVATE ${LVST_WARNING_FLAGS}
                         $<$<BOOL:${LVST_WARNINGS_AS_ERRORS}>:-Werror>)
  if(LVST_SANITIZE_COMPILE_FLAGS)
    target_compile_options(${target} PRIVATE ${LVST_SANITIZE_COMPILE_FLAGS})
    target_link_options(${target} PRIVATE ${LVST_SANITIZE_LINK_FLAGS})
  endif()
endfunction()
