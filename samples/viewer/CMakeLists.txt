# The integration sample: a headless program that uses the GL helper the way an application
# would (context, Renderer, mesh, camera, light, framebuffer) and writes the pictures of
# docs/integration.md.
if(NOT TARGET lvst::runtime_gl)
  return()
endif()
add_executable(lvst_sample_viewer main.cpp)
target_link_libraries(lvst_sample_viewer PRIVATE lvst::runtime_gl lvst::runtime
                                                 OpenImageIO::OpenImageIO)
lvst_target_defaults(lvst_sample_viewer)
