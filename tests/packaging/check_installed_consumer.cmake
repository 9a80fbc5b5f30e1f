# Installs BUILD_DIR into a temporary prefix, checks what lvst::runtime brings along, builds
# samples/engine_consumer against the prefix and runs its programs on a packed material.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ${out}")
endfunction()

run("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# 1. The runtime's installed headers include the standard library, GLM and themselves only.
file(GLOB runtime_headers ${prefix}/include/lvst/runtime/*.hpp)
list(LENGTH runtime_headers n)
if(n LESS 10)
  message(FATAL_ERROR "only ${n} runtime headers installed")
endif()
foreach(header IN LISTS runtime_headers)
  execute_process(COMMAND ${CXX} -std=c++20 -M -I${prefix}/include -x c++ ${header}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE deps ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${header} does not compile on its own:\n${err}")
  endif()
  if(deps MATCHES "(OpenImageIO|OpenEXR|Imath|tbb|oneapi|nlohmann|opencv|eigen3|/GL/|glad|GLFW)")
    message(FATAL_ERROR "${header} pulls in ${CMAKE_MATCH_1} headers:\n${deps}")
  endif()
endforeach()
# ...and its exported target links GLM and nothing else.
file(READ ${prefix}/lib/cmake/lvst/lvst-runtime-targets.cmake targets)
string(REGEX MATCH "INTERFACE_LINK_LIBRARIES \"([^\"]*)\"" _ "${targets}")
if(NOT CMAKE_MATCH_1 STREQUAL "glm::glm")
  message(FATAL_ERROR "lvst::runtime links '${CMAKE_MATCH_1}', expected glm::glm only")
endif()

# 2. The standalone consumer, configured against the prefix alone.
run("consumer configure" ${CMAKE_COMMAND} -S ${SOURCE_DIR}/samples/engine_consumer
    -B ${WORK_DIR}/build -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix})
run("consumer build" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)

# 3. A material as the asset pipeline ships it, packed.
run("material" ${SAMPLE_EXE} --size 32 --out ${WORK_DIR}/pictures
    --write-material ${WORK_DIR}/tufts.lvst)
run("pack" ${LVST_EXE} pack ${WORK_DIR}/tufts.lvst -o ${WORK_DIR}/tufts.lvstpack)

# 4. Both programs, and what the runtime-only one links at run time.
run("consumer_runtime" ${WORK_DIR}/build/consumer_runtime ${WORK_DIR}/tufts.lvstpack)
run("consumer_gl" ${WORK_DIR}/build/consumer_gl ${WORK_DIR}/tufts.lvstpack)
execute_process(COMMAND ldd ${WORK_DIR}/build/consumer_runtime OUTPUT_VARIABLE libs)
if(libs MATCHES "(OpenImageIO|tbb|OpenEXR|GL)")
  message(FATAL_ERROR "consumer_runtime loads ${CMAKE_MATCH_1}:\n${libs}")
endif()
