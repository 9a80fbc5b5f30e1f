# The `lvst` command: one executable, one file per subcommand.
file(GLOB LVST_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lvst ${LVST_TOOL_SOURCES})
target_link_libraries(lvst PRIVATE lvst::runtime lvst::btf lvst::groundtruth lvst::fit CLI11::CLI11 nlohmann_json::nlohmann_json
                                   TBB::tbb)
if(TARGET lvst::synth)
  target_link_libraries(lvst PRIVATE lvst::synth)
  target_compile_definitions(lvst PRIVATE LVST_HAVE_SYNTH=1)
endif()
if(TARGET lvst::runtime_gl)
  target_link_libraries(lvst PRIVATE lvst::runtime_gl)
  target_compile_definitions(lvst PRIVATE LVST_HAVE_GL=1)
endif()
lvst_target_defaults(lvst)
