# lvst::gl_tools: what the project's own tools need around the renderer and engines bring
# themselves: a headless context (OSMesa), the interactive GLFW viewer, OBJ loading and the
# glad loader for code that calls GL directly (tests, framebuffer reads). Not installed.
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
# The generated loader is C and not ours: an object library without the project's warnings.
add_library(lvst_glad OBJECT ${LVST_GLAD_DIR}/src/gl.c)
target_include_directories(lvst_glad PUBLIC ${LVST_GLAD_DIR}/include)
set_target_properties(lvst_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The OBJ reader alone: no GL calls, no context, so that its fuzz target (tests/fuzz) links
# it without OSMesa or GLFW.
add_library(lvst_obj src/obj_mesh.cpp)
add_library(lvst::obj ALIAS lvst_obj)
target_include_directories(lvst_obj PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lvst_obj
  PUBLIC lvst::runtime_gl lvst::runtime
  PRIVATE tinyobjloader::tinyobjloader)
lvst_target_defaults(lvst_obj)

add_library(lvst_gl_tools
  src/gl_call_counter.cpp
  src/gl_loader.cpp
  src/offscreen_context.cpp
  src/viewer.cpp
  $<TARGET_OBJECTS:lvst_glad>)
add_library(lvst::gl_tools ALIAS lvst_gl_tools)
target_include_directories(lvst_gl_tools
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${LVST_GLAD_DIR}/include)
target_link_libraries(lvst_gl_tools
  PUBLIC lvst::obj lvst::gl_renderer lvst::runtime_gl lvst::runtime
  PRIVATE PkgConfig::OSMESA glfw Threads::Threads ${CMAKE_DL_LIBS})
lvst_target_defaults(lvst_gl_tools)
