# Configures SOURCE_DIR with only the runtime enabled and builds it. A dependency the runtime
# does not declare fails the build; one the configure step asks for beyond GLM fails the check
# on the cache (no OpenImageIO, TBB, OpenCV, ... searched for).
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR} -G ${GENERATOR}
          -DCMAKE_BUILD_TYPE=Release -DLVST_BUILD_IO=OFF -DLVST_BUILD_GL=OFF
          -DLVST_BUILD_OFFLINE=OFF -DLVST_INSTALL=ON
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configure failed:\n${out}\n${err}")
endif()
file(STRINGS ${WORK_DIR}/CMakeCache.txt cache REGEX "_DIR:PATH=")
foreach(entry IN LISTS cache)
  if(entry MATCHES "^(OpenImageIO|TBB|OpenCV|flann|Eigen3|CLI11|nlohmann_json|glfw3|Catch2)_DIR:")
    message(FATAL_ERROR "a runtime-only configure looked for ${entry}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR} --target lvst_runtime
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "build failed:\n${out}\n${err}")
endif()
message(STATUS "runtime alone: configured and built (${cache})")
