# lvst::runtime_gl: the GLSL library (runtime/shaders, embedded at build time) and the C++ GL
# helper (texture upload, mesh/shell/fin geometry, uniforms, an OSMesa context). Depends on
# lvst::runtime and GL-side libraries only, never on fit/ or synth/.
find_program(LVST_GLAD_EXECUTABLE glad REQUIRED)

# The GL loader is generated at build time by Debian's python3-glad from its bundled Khronos
# XML (--reproducible: no download); it is loaded through OSMesaGetProcAddress or
# glfwGetProcAddress, so one build serves headless and windowed contexts.
set(LVST_GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${LVST_GLAD_DIR}/src/gl.c ${LVST_GLAD_DIR}/include/glad/gl.h
         ${LVST_GLAD_DIR}/include/KHR/khrplatform.h
  COMMAND ${LVST_GLAD_EXECUTABLE} --quiet --reproducible --api gl:core=4.5 --extensions=
          --out-path ${LVST_GLAD_DIR} c
  COMMENT "Generating the GL 4.5 core loader with glad"
  VERBATIM)

set(LVST_SHADER_DIR ${PROJECT_SOURCE_DIR}/runtime/shaders)
file(GLOB LVST_SHADER_FILES CONFIGURE_DEPENDS
     ${LVST_SHADER_DIR}/*.glsl ${LVST_SHADER_DIR}/*.vert ${LVST_SHADER_DIR}/*.frag)
set(LVST_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${LVST_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${LVST_SHADER_DIR} -DOUTPUT=${LVST_EMBEDDED_SHADERS}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${LVST_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding the LVST GLSL library"
  VERBATIM)

file(GLOB LVST_RUNTIME_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The generated loader is C and not ours: an object library without the project's warnings.
add_library(lvst_glad OBJECT ${LVST_GLAD_DIR}/src/gl.c)
target_include_directories(lvst_glad PUBLIC ${LVST_GLAD_DIR}/include)
set_target_properties(lvst_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(lvst_runtime_gl ${LVST_RUNTIME_GL_SOURCES} ${LVST_EMBEDDED_SHADERS}
            $<TARGET_OBJECTS:lvst_glad>)
add_library(lvst::runtime_gl ALIAS lvst_runtime_gl)
target_include_directories(lvst_runtime_gl
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<BUILD_INTERFACE:${LVST_GLAD_DIR}/include>
         $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lvst_runtime_gl
  PUBLIC lvst::runtime glm::glm
  PRIVATE PkgConfig::OSMESA glfw tinyobjloader::tinyobjloader Threads::Threads ${CMAKE_DL_LIBS})
lvst_target_defaults(lvst_runtime_gl)
set_target_properties(lvst_runtime_gl PROPERTIES POSITION_INDEPENDENT_CODE ON)

