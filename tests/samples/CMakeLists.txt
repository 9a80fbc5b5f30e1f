# Tests of the sample projects that are not part of this tree's build: each runs a CMake script
# that configures and builds the sample against this build's `lvst`.
set(LVST_SAMPLES_TMP ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# samples/asset_pipeline on two tiny data sets made by `lvst gen`: every output is built, a
# second build has nothing to do, and touching one data set rebuilds that one alone. The check
# reads Ninja's own report ("no work to do"), so it needs Ninja whatever this tree uses.
find_program(LVST_NINJA_EXECUTABLE NAMES ninja ninja-build)
if(LVST_NINJA_EXECUTABLE)
  set(name "samples: the asset pipeline builds each data set once and rebuilds only a touched one")
  add_test(NAME "${name}"
           COMMAND ${CMAKE_COMMAND}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/samples/asset_pipeline
                   -DWORK_DIR=${LVST_SAMPLES_TMP}/asset_pipeline
                   -DLVST_EXE=$<TARGET_FILE:lvst>
                   -DNINJA=${LVST_NINJA_EXECUTABLE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_asset_pipeline.cmake)
  # Fast although it takes about 6 s: it is the one test of samples/ (docs/testing.md, Labels).
  set_tests_properties("${name}" PROPERTIES TIMEOUT 300 LABELS fast)
else()
  message(STATUS "ninja not found: the asset pipeline sample's test is not added")
endif()
