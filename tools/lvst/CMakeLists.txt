# The `lvst` command: one executable, one file per subcommand.
add_executable(lvst
  cmd_demo.cpp
  cmd_eval.cpp
  cmd_export.cpp
  cmd_export_ktx2.cpp
  cmd_fit.cpp
  cmd_gen.cpp
  cmd_info.cpp
  cmd_pack.cpp
  cmd_render.cpp
  cmd_render_btf.cpp
  cmd_synth.cpp
  cmd_view.cpp
  interrupt.cpp
  light_options.cpp
  main.cpp
  tool_common.cpp)
target_link_libraries(lvst PRIVATE lvst::runtime lvst::io lvst::btf lvst::groundtruth lvst::fit
                                   lvst::synth CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
# The version `lvst --version` prints is the project's (CMakeLists.txt), written once.
target_compile_definitions(lvst PRIVATE LVST_VERSION="${PROJECT_VERSION}")
if(TARGET lvst::gl_tools)
  target_link_libraries(lvst PRIVATE lvst::runtime_gl lvst::gl_renderer lvst::gl_tools)
  target_compile_definitions(lvst PRIVATE LVST_HAVE_GL=1)
endif()
if(TARGET lvst::asset)
  target_link_libraries(lvst PRIVATE lvst::asset)
  target_compile_definitions(lvst PRIVATE LVST_HAVE_ASSET=1)
endif()
lvst_target_defaults(lvst)
