# One Catch2 executable per part; every .cpp in tests/<part>/ belongs to it. Tests that need
# generated data find the `lvst` executable through LVST_EXE and write under LVST_TEST_TMP, a
# per-process folder in the build tree (scratch_dir.hpp).
include(Catch)

# lvst_add_test_suite(<part> SOURCES <files in tests/<part>/> LIBS <targets>)
function(lvst_add_test_suite part)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBS")
  list(TRANSFORM arg_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${part}/)
  set(sources ${arg_SOURCES})
  set(exe lvst_tests_${part})
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE Catch2::Catch2WithMain ${arg_LIBS})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${exe} PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/scratch_dir.hpp)
  target_compile_definitions(${exe} PRIVATE
    LVST_EXE="$<TARGET_FILE:lvst>"
    LVST_TEST_TMP_BASE="${CMAKE_CURRENT_BINARY_DIR}/tmp_${part}"
    LVST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${exe} lvst)
  lvst_target_defaults(${exe})
  # A case that cannot run here (e.g. no xvfb-run for a window) prints LVST_TEST_SKIPPED and
  # returns; ctest reports it as skipped rather than passed. Cases tagged [slow] (more than
  # about 2.5 s on 2 cores) are labelled slow, every other case fast: `ctest -L fast` is the
  # loop after a change (docs/testing.md, Labels).
  catch_discover_tests(${exe} TEST_PREFIX "${part}: " TEST_SPEC "~[slow]"
                       PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "LVST_TEST_SKIPPED"
                                  LABELS fast)
  # COST starts the slow cases first where ctest has no timings yet (a fresh build), so that
  # the quick ones fill the gaps instead of a long case running alone at the end.
  catch_discover_tests(${exe} TEST_PREFIX "${part}: " TEST_SPEC "[slow]"
                       PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "LVST_TEST_SKIPPED"
                                  LABELS slow COST 1000)
endfunction()

lvst_add_test_suite(runtime
  SOURCES test_layer_extents.cpp test_material_io.cpp test_material_pack.cpp test_model.cpp
          test_pack_cli.cpp test_material_encodings.cpp test_text_file.cpp test_lighting.cpp
  LIBS lvst::runtime lvst::io nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
lvst_add_test_suite(fit
  SOURCES test_bad_input_cli.cpp test_dataset_layout.cpp test_dataset_store.cpp
          test_fit_schedule.cpp test_ekf_step.cpp
          test_dataset_validation.cpp test_eval_baselines.cpp test_eval_cli.cpp
          test_empty_layers.cpp test_fit_beyond_window.cpp test_fit_cli.cpp test_fit_gradient.cpp
          test_fit_hard_cases.cpp test_ray_gradient.cpp test_fit_ceiling.cpp
          test_fit_solver.cpp test_joint_refine.cpp
          test_fit_window_borders.cpp test_groundtruth_capture.cpp test_groundtruth_dataset.cpp
          test_groundtruth_model_agreement.cpp test_groundtruth_properties.cpp
          test_height_estimate_window.cpp test_interrupt_cli.cpp test_ubo2014.cpp
          test_capture_targets.cpp test_output_policy_cli.cpp
          test_texel_fill.cpp
  LIBS lvst::fit lvst::groundtruth lvst::btf lvst::runtime lvst::io nlohmann_json::nlohmann_json
       OpenImageIO::OpenImageIO Eigen3::Eigen)
# The output rule's cases for render and view run where the lvst executable has them.
if(TARGET lvst::gl_tools)
  target_compile_definitions(lvst_tests_fit PRIVATE LVST_TEST_HAVE_GL)
endif()
lvst_add_test_suite(synth
  SOURCES test_cli_synth.cpp test_synthesize.cpp
  LIBS lvst::synth lvst::runtime lvst::io lvst::fit lvst::groundtruth lvst::btf)
if(TARGET lvst::gl_tools)
  lvst_add_test_suite(gl
    SOURCES test_cli.cpp test_geometry.cpp test_layer_extents.cpp test_level_of_detail.cpp
            test_render_geometry.cpp
            test_render_matches_cpu.cpp test_render_lights.cpp test_renderer_resources.cpp
            test_shader_library.cpp
            test_view_cli.cpp test_vulkan_sample.cpp test_web_sample.cpp
    LIBS lvst::runtime_gl lvst::gl_renderer lvst::gl_tools lvst::runtime lvst::io lvst::fit
         lvst::groundtruth lvst::btf ${OpenCV_LIBS})
  # The glTF asset loaded back and drawn (lvst::asset is built with the GL part).
  if(TARGET lvst::asset)
    target_sources(lvst_tests_gl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/gl/test_gltf_render.cpp)
    target_link_libraries(lvst_tests_gl PRIVATE lvst::asset)
  endif()
  # test_vulkan_sample.cpp runs samples/vulkan_render where it is built.
  if(TARGET lvst_sample_vulkan_render)
    target_compile_definitions(lvst_tests_gl PRIVATE
      LVST_VULKAN_SAMPLE_EXE="$<TARGET_FILE:lvst_sample_vulkan_render>")
    add_dependencies(lvst_tests_gl lvst_sample_vulkan_render)
  endif()
  # test_web_sample.cpp runs samples/web's exporter and drives the page with node (chromium and
  # puppeteer-core are looked for at run time; the case skips without them).
  find_program(LVST_NODE_EXECUTABLE NAMES node nodejs)
  if(TARGET lvst_sample_web_export AND LVST_NODE_EXECUTABLE)
    target_compile_definitions(lvst_tests_gl PRIVATE
      LVST_WEB_EXPORT_EXE="$<TARGET_FILE:lvst_sample_web_export>"
      LVST_NODE_EXE="${LVST_NODE_EXECUTABLE}")
    add_dependencies(lvst_tests_gl lvst_sample_web_export)
  endif()
endif()
if(TARGET lvst::asset)
  lvst_add_test_suite(asset
    SOURCES test_gltf_export.cpp test_gltf_load.cpp test_ktx2_cli.cpp test_ktx2_codec.cpp
            test_ktx2_material.cpp test_ktx2_reader.cpp
    LIBS lvst::asset lvst::runtime_gl lvst::runtime lvst::io nlohmann_json::nlohmann_json)
  # The npm package with the independent readers (ktx-parse, gltf-validator; scripts/setup.sh
  # runs npm ci).
  target_compile_definitions(lvst_tests_asset PRIVATE LVST_NPM_DIR="${PROJECT_SOURCE_DIR}/tools/npm")
endif()
# The fuzz targets' seed checks and saved crash inputs, replayed without libFuzzer.
add_subdirectory(fuzz)
add_subdirectory(packaging)
add_subdirectory(samples)
