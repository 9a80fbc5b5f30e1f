# Fuzz targets of the readers of untrusted input (fuzz_target.hpp). Each target_<name>.cpp is
# linked twice:
#   lvst_fuzz_<name>         libFuzzer (LVST_BUILD_FUZZERS, clang): scripts/fuzz.sh runs it
#   lvst_fuzz_replay_<name>  any compiler: ctest checks that the seeds are accepted and replays
#                            the saved crash inputs in regressions/<name>/ (if any)
set(LVST_FUZZ_SCRATCH_DIR ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# lvst_add_fuzz_target(<name> LIBS <targets>)
function(lvst_add_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LIBS")
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/target_${name}.cpp
              ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_support.cpp)

  set(replay lvst_fuzz_replay_${name})
  add_executable(${replay} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_link_libraries(${replay} PRIVATE ${arg_LIBS})
  # Targets may reuse the test suites' writers (tests/fit/ubo2014_writer.hpp).
  target_include_directories(${replay} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  lvst_target_defaults(${replay})

  if(LVST_BUILD_FUZZERS)
    set(fuzzer lvst_fuzz_${name})
    add_executable(${fuzzer} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/libfuzzer_entry.cpp)
    target_link_libraries(${fuzzer} PRIVATE ${arg_LIBS})
    target_include_directories(${fuzzer} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    lvst_target_defaults(${fuzzer})
    target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  endif()

  if(LVST_BUILD_TESTS)
    add_test(NAME "fuzz: ${name}: every seed is accepted and keeps the reader's contract"
             COMMAND ${replay} --check-seeds)
    set_tests_properties("fuzz: ${name}: every seed is accepted and keeps the reader's contract"
                         PROPERTIES TIMEOUT 120 LABELS fast
                                    ENVIRONMENT "LVST_FUZZ_SCRATCH=${LVST_FUZZ_SCRATCH_DIR}")
    set(saved ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    if(EXISTS ${saved})
      add_test(NAME "fuzz: ${name}: the saved crash inputs replay without a finding"
               COMMAND ${replay} ${saved})
      set_tests_properties("fuzz: ${name}: the saved crash inputs replay without a finding"
                           PROPERTIES TIMEOUT 120 LABELS fast
                                      ENVIRONMENT "LVST_FUZZ_SCRATCH=${LVST_FUZZ_SCRATCH_DIR}")
    endif()
  endif()
endfunction()

file(MAKE_DIRECTORY ${LVST_FUZZ_SCRATCH_DIR})
# A crash input saved into regressions/<name>/ (a new folder, or a new file in one) re-runs the
# configure step, so its replay test appears without a manual reconfigure.
set_property(DIRECTORY APPEND
             PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
file(GLOB lvst_fuzz_saved LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/regressions/*)
foreach(dir ${lvst_fuzz_saved})
  if(IS_DIRECTORY ${dir})
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${dir})
  endif()
endforeach()
lvst_add_fuzz_target(material_pack LIBS lvst::runtime)
lvst_add_fuzz_target(material_folder
  LIBS lvst::io lvst::runtime OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
lvst_add_fuzz_target(btf_manifest LIBS lvst::btf lvst::io lvst::runtime OpenImageIO::OpenImageIO)
# OpenImageIO for Imath's half in the writer of the seeds.
lvst_add_fuzz_target(ubo2014 LIBS lvst::btf lvst::runtime OpenImageIO::OpenImageIO)
# The OBJ reader of `render --mesh` and `view --mesh` (runtime/gl_tools), built with the GL part.
if(TARGET lvst::obj)
  lvst_add_fuzz_target(obj LIBS lvst::obj lvst::runtime_gl lvst::runtime)
endif()
# The KTX2 reader of the glTF asset's texture arrays (runtime/asset), built with the GL part.
if(TARGET lvst::asset)
  lvst_add_fuzz_target(ktx2 LIBS lvst::asset lvst::runtime)
  # The .glb reader as a whole: container, buffer views, extension, the arrays inside.
  lvst_add_fuzz_target(glb LIBS lvst::asset lvst::runtime)
endif()
