# lvst::runtime: the asset (model, file format, the CPU evaluation). Depends on neither fit/
# nor synth/. lvst::runtime_gl: the GLSL library and the C++ GL helper on top of it.
file(GLOB LVST_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lvst_runtime ${LVST_RUNTIME_SOURCES})
add_library(lvst::runtime ALIAS lvst_runtime)
target_include_directories(lvst_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(lvst_runtime
  PUBLIC glm::glm
  PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json TBB::tbb Threads::Threads)
lvst_target_defaults(lvst_runtime)

if(LVST_BUILD_GL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gl/CMakeLists.txt)
  add_subdirectory(gl)
endif()
