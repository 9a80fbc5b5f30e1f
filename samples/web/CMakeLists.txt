# The web sample: index.html draws a material in WebGL2 with the library's GLSL ES 3.00 sources;
# lvst_sample_web_export writes what it loads (assembled shaders, layer texels, mesh, uniform
# block bytes). tests/gl drives the page in headless chromium with puppeteer-core.
if(NOT TARGET lvst::io OR NOT TARGET lvst::runtime_gl OR NOT TARGET lvst::asset)
  return()
endif()
add_executable(lvst_sample_web_export export_scene.cpp)
target_link_libraries(lvst_sample_web_export PRIVATE
  lvst::asset lvst::runtime_gl lvst::runtime lvst::io nlohmann_json::nlohmann_json)
lvst_target_defaults(lvst_sample_web_export)
