# lvst::runtime_gl: the GLSL library (runtime/shaders, embedded at build time) and everything
# around it that needs no GL calls: shader assembly, the packing of planes into texture arrays,
# fin slices and geometry, meshes, cameras and the uniform blocks as C++ structs. GLM only.
set(LVST_SHADER_DIR ${PROJECT_SOURCE_DIR}/runtime/shaders)
set(LVST_SHADER_FILES
  ${LVST_SHADER_DIR}/lvst_brdf.glsl
  ${LVST_SHADER_DIR}/lvst_common.glsl
  ${LVST_SHADER_DIR}/lvst_diffuse.frag
  ${LVST_SHADER_DIR}/lvst_fins.frag
  ${LVST_SHADER_DIR}/lvst_fins.vert
  ${LVST_SHADER_DIR}/lvst_layers.glsl
  ${LVST_SHADER_DIR}/lvst_parallax.frag
  ${LVST_SHADER_DIR}/lvst_shells.frag
  ${LVST_SHADER_DIR}/lvst_shells.vert
  ${LVST_SHADER_DIR}/lvst_surface.vert)
set(LVST_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${LVST_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${LVST_SHADER_DIR} -DOUTPUT=${LVST_EMBEDDED_SHADERS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${LVST_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding the LVST GLSL library"
  VERBATIM)

add_library(lvst_runtime_gl
  src/camera.cpp
  src/fin_slices.cpp
  src/mesh.cpp
  src/plane_arrays.cpp
  src/shader_library.cpp
  src/layer_mips.cpp
  src/texture_layout.cpp
  src/uniform_blocks.cpp
  ${LVST_EMBEDDED_SHADERS})
add_library(lvst::runtime_gl ALIAS lvst_runtime_gl)
set_target_properties(lvst_runtime_gl PROPERTIES EXPORT_NAME runtime_gl POSITION_INDEPENDENT_CODE ON)
target_include_directories(lvst_runtime_gl
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lvst_runtime_gl PUBLIC lvst::runtime glm::glm)
lvst_target_defaults(lvst_runtime_gl)
lvst_install_component(runtime_gl lvst_runtime_gl ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_subdirectory(${PROJECT_SOURCE_DIR}/runtime/gl_renderer ${CMAKE_BINARY_DIR}/runtime/gl_renderer)
add_subdirectory(${PROJECT_SOURCE_DIR}/runtime/gl_tools ${CMAKE_BINARY_DIR}/runtime/gl_tools)
