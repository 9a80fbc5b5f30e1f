cmake_minimum_required(VERSION 3.20)
# Builds samples/asset_pipeline (SOURCE_DIR) on two tiny data sets made by LVST_EXE gen, with
# NINJA, in WORK_DIR, and checks that
#   1. every data set gets its fitted, synthesized and packed material, the packed one a valid
#      32 x 32 tileable file;
#   2. a second build has nothing to do (Ninja says "no work to do");
#   3. touching one image of one data set reruns fit, synth and pack of that data set only;
#   4. the build after that has nothing to do again.
file(REMOVE_RECURSE ${WORK_DIR})
set(datasets ${WORK_DIR}/datasets)
set(build ${WORK_DIR}/build)
set(assets ${build}/assets)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_output "${out}${err}" PARENT_SCOPE)
endfunction()

# The smallest data sets that still fit: 16 x 16 windows, 9 views x 9 lights (81 images).
# lvst creates no folders: the parent of an output must exist (docs/testing.md, "Outputs").
file(MAKE_DIRECTORY ${datasets})
foreach(preset carpet pebbles)
  run("gen ${preset}" ${LVST_EXE} -q gen ${preset} --size 16 --views 9 --lights 9
      -o ${datasets}/${preset})
endforeach()

# Two layers and two sweeps keep each fit near a second; one thread per lvst run and -j2 let
# Ninja run the two data sets side by side on two cores.
run("configure" ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${build} -G Ninja
    -DCMAKE_MAKE_PROGRAM=${NINJA}
    -DLVST_EXECUTABLE=${LVST_EXE} -DLVST_DATASETS_DIR=${datasets}
    "-DLVST_FIT_ARGS=--layers 2 --sweeps 2" -DLVST_TILE_SIZE=32 -DLVST_THREADS=1)

# 1. Everything is built.
run("first build" ${NINJA} -C ${build} -j2)
set(first "${run_output}")
foreach(name carpet pebbles)
  foreach(step "lvst fit ${name}" "lvst synth ${name}" "lvst pack ${name}")
    string(FIND "${first}" "${step}" at)
    if(at LESS 0)
      message(FATAL_ERROR "the first build did not run '${step}':\n${first}")
    endif()
  endforeach()
  foreach(file ${name}/${name}.lvst/material.json ${name}/${name}_tile.lvst/material.json
               ${name}/${name}.lvstpack)
    if(NOT EXISTS ${assets}/${file})
      message(FATAL_ERROR "the first build did not write ${assets}/${file}")
    endif()
  endforeach()
  run("info ${name}" ${LVST_EXE} info ${assets}/${name}/${name}.lvstpack)
  if(NOT run_output MATCHES "size +32 x 32 texels, tileable")
    message(FATAL_ERROR "${assets}/${name}/${name}.lvstpack is not a 32 x 32 tileable "
                        "material:\n${run_output}")
  endif()
endforeach()

# 2. Up to date: nothing runs.
run("second build" ${NINJA} -C ${build} -j2)
if(NOT run_output MATCHES "ninja: no work to do")
  message(FATAL_ERROR "the second build did work although nothing changed:\n${run_output}")
endif()

# 3. One image of one data set is newer than the outputs: that data set alone is redone.
file(GLOB_RECURSE images ${datasets}/pebbles/*.png)
list(GET images 0 image)
file(TOUCH ${image})
run("build after touching ${image}" ${NINJA} -C ${build} -j2)
set(third "${run_output}")
foreach(step "lvst fit pebbles" "lvst synth pebbles" "lvst pack pebbles")
  string(FIND "${third}" "${step}" at)
  if(at LESS 0)
    message(FATAL_ERROR "touching ${image} did not rerun '${step}':\n${third}")
  endif()
endforeach()
string(FIND "${third}" "carpet" at)
if(at GREATER_EQUAL 0)
  message(FATAL_ERROR "touching a pebbles image rebuilt carpet too:\n${third}")
endif()

# 4. And then nothing again.
run("fourth build" ${NINJA} -C ${build} -j2)
if(NOT run_output MATCHES "ninja: no work to do")
  message(FATAL_ERROR "the build after the rebuild did work:\n${run_output}")
endif()
message(STATUS "asset pipeline: 2 data sets built, up to date, one rebuilt alone")
