# A standalone project that uses an installed lvst the way an engine does:
#   cmake -S samples/engine_consumer -B build-consumer -DCMAKE_PREFIX_PATH=<lvst prefix>
# consumer_runtime links lvst::runtime alone (GLM is its only dependency) and loads a material
# from memory; consumer_gl brings its own GL context (OSMesa) and its own loader (glad) and
# draws through lvst::gl_renderer, which resolves its functions through the same loader.
cmake_minimum_required(VERSION 3.20)
project(lvst_engine_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

option(CONSUMER_GL "Build the GL consumer too (needs OSMesa and python3-glad)" ON)

find_package(Threads REQUIRED)
find_package(lvst 0.1 CONFIG REQUIRED COMPONENTS runtime)
add_executable(consumer_runtime consumer_runtime.cpp)
target_link_libraries(consumer_runtime PRIVATE lvst::runtime Threads::Threads)

if(CONSUMER_GL)
  find_package(lvst 0.1 CONFIG REQUIRED COMPONENTS runtime runtime_gl gl_renderer)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_program(GLAD glad REQUIRED)
  # The application's own loader, as an engine has one: glad globals in this program only.
  set(GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
  add_custom_command(
    OUTPUT ${GLAD_DIR}/src/gl.c ${GLAD_DIR}/include/glad/gl.h
    COMMAND ${GLAD} --quiet --reproducible --api gl:core=3.3 --extensions= --out-path ${GLAD_DIR} c
    VERBATIM)
  add_executable(consumer_gl consumer_gl.cpp osmesa_context.cpp ${GLAD_DIR}/src/gl.c)
  target_include_directories(consumer_gl PRIVATE ${GLAD_DIR}/include)
  target_link_libraries(consumer_gl PRIVATE lvst::gl_renderer lvst::runtime_gl lvst::runtime
                                            PkgConfig::OSMESA)
endif()
