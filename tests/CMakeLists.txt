# One Catch2 executable per part; every .cpp in tests/<part>/ belongs to it. Tests that need
# generated data find the `lvst` executable through LVST_EXE and write under LVST_TEST_TMP, a
# per-process folder in the build tree (scratch_dir.hpp).
include(Catch)

function(lvst_add_test_suite part)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(exe lvst_tests_${part})
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE Catch2::Catch2WithMain ${ARGN})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${exe} PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/scratch_dir.hpp)
  target_compile_definitions(${exe} PRIVATE
    LVST_EXE="$<TARGET_FILE:lvst>"
    LVST_TEST_TMP_BASE="${CMAKE_CURRENT_BINARY_DIR}/tmp_${part}"
    LVST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${exe} lvst)
  lvst_target_defaults(${exe})
  catch_discover_tests(${exe} TEST_PREFIX "${part}: " PROPERTIES TIMEOUT 600)
endfunction()

lvst_add_test_suite(runtime lvst::runtime nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
lvst_add_test_suite(fit lvst::fit lvst::groundtruth lvst::btf lvst::runtime nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
if(TARGET lvst::synth)
  lvst_add_test_suite(synth lvst::synth lvst::runtime lvst::fit lvst::groundtruth lvst::btf)
endif()
if(TARGET lvst::runtime_gl)
  lvst_add_test_suite(gl lvst::runtime_gl lvst::runtime lvst::fit lvst::groundtruth lvst::btf)
endif()
