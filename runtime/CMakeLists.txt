# The runtime, in layers an engine takes as far as it needs:
#   lvst::runtime      the asset (material, BRDFs, sampling, the one CPU evaluation of the model,
#                      the packed in-memory form). GLM only: no I/O libraries, no threads of
#                      its own, no exceptions from the reader of untrusted bytes.
#   lvst::io           the .lvst folder (OpenImageIO), progress and a oneTBB thread pool: what
#                      the project's own tools and offline parts use.
#   lvst::runtime_gl   the GLSL library and everything around it that needs no GL calls.
#   lvst::gl_renderer  an optional renderer that calls GL through the application's functions.
#   lvst::asset        KTX2 texture arrays with GPU-compressed planes (libsquish, astcenc), on
#                      lvst::runtime_gl's packing and mip levels, and the glTF asset of them
#                      (tinygltf), written to memory and loaded back from files (the reader's
#                      only file I/O, plain stdio) (never installed yet).
#   lvst::gl_tools     contexts, the interactive viewer, OBJ loading and the GL loader of the
#                      project's own tools (never installed for engines).
# None of them depends on fit/ or synth/.
add_library(lvst_runtime
  src/color.cpp
  src/environment.cpp
  src/evaluate.cpp
  src/lighting.cpp
  src/material.cpp
  src/material_pack.cpp
  src/sampling.cpp)
add_library(lvst::runtime ALIAS lvst_runtime)
set_target_properties(lvst_runtime PROPERTIES EXPORT_NAME runtime POSITION_INDEPENDENT_CODE ON)
target_include_directories(lvst_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lvst_runtime PUBLIC glm::glm)
lvst_target_defaults(lvst_runtime)
lvst_install_component(runtime lvst_runtime ${CMAKE_CURRENT_SOURCE_DIR}/include)

# The GLSL library as files, for engines that assemble shaders their own way.
if(LVST_INSTALL)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/shaders/ DESTINATION ${LVST_INSTALL_SHADERDIR}
          COMPONENT runtime_gl)
endif()

if(LVST_BUILD_IO)
  add_subdirectory(io)
endif()
if(LVST_BUILD_GL)
  add_subdirectory(gl)
  # KTX2 and GPU-compressed planes (on lvst::runtime_gl's packing and mip levels).
  add_subdirectory(asset)
endif()
