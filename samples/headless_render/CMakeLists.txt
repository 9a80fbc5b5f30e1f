# The integration sample: a headless program that uses the GL helper the way an application
# would (context, Renderer, mesh, camera, light, framebuffer) and writes the pictures of
# docs/integration.md.
if(NOT TARGET lvst::gl_tools)
  return()
endif()
add_executable(lvst_sample_headless_render main.cpp)
target_link_libraries(lvst_sample_headless_render PRIVATE lvst::gl_tools lvst::gl_renderer lvst::runtime_gl lvst::runtime lvst::io)
lvst_target_defaults(lvst_sample_headless_render)
