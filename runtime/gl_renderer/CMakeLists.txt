# lvst::gl_renderer: an optional renderer on lvst::runtime_gl that calls GL only through the
# application's functions (GlApi, resolved by the application's own loader). It defines no GL
# symbols; its sources need the Khronos <GL/glcorearb.h> for types (Debian: libgl-dev), its
# public headers no GL header at all.
add_library(lvst_gl_renderer
  src/framebuffer.cpp
  src/gl_api.cpp
  src/material_textures.cpp
  src/plane_textures.cpp
  src/renderer.cpp)
add_library(lvst::gl_renderer ALIAS lvst_gl_renderer)
set_target_properties(lvst_gl_renderer PROPERTIES EXPORT_NAME gl_renderer POSITION_INDEPENDENT_CODE ON)
target_include_directories(lvst_gl_renderer
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lvst_gl_renderer PUBLIC lvst::runtime_gl lvst::runtime glm::glm)
lvst_target_defaults(lvst_gl_renderer)
lvst_install_component(gl_renderer lvst_gl_renderer ${CMAKE_CURRENT_SOURCE_DIR}/include)
