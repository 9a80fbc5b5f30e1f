# Packaging tests: what an engine links. Each runs a CMake script against this build tree.
# The symbol and documentation checks are labelled fast; the two that configure and build
# another tree slow (docs/testing.md, Labels).
set(LVST_PACKAGING_TMP ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# The GL-side libraries an engine links contain no GL entry points and no loader globals
# (neither defined nor called directly): they cannot clash with the engine's loader.
if(TARGET lvst::gl_renderer)
  add_test(NAME "package: runtime_gl and gl_renderer neither define nor call GL symbols"
           COMMAND ${CMAKE_COMMAND}
                   -DNM=${CMAKE_NM}
                   "-DLIBRARIES=$<TARGET_FILE:lvst_runtime_gl>;$<TARGET_FILE:lvst_gl_renderer>"
                   "-DFORBIDDEN=^_?(gl[A-Z]|glad|GLAD|OSMesa|glfw|glX|egl[A-Z])"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
  set_tests_properties("package: runtime_gl and gl_renderer neither define nor call GL symbols"
                       PROPERTIES LABELS fast)
endif()
# lvst::runtime references nothing from the I/O and threading libraries.
add_test(NAME "package: lvst::runtime references no OpenImageIO, oneTBB, JSON or GL symbol"
         COMMAND ${CMAKE_COMMAND}
                 -DNM=${CMAKE_NM}
                 "-DLIBRARIES=$<TARGET_FILE:lvst_runtime>"
                 "-DFORBIDDEN=(OpenImageIO|OIIO|tbb|nlohmann|Imath|Imf|^_?gl[A-Z]|glad)"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_symbols.cmake)
set_tests_properties("package: lvst::runtime references no OpenImageIO, oneTBB, JSON or GL symbol"
                     PROPERTIES LABELS fast)

# Building only the runtime needs GLM alone: a fresh configure of this source tree with every
# other part off, then a build of it.
add_test(NAME "package: the runtime alone configures and builds with GLM only"
         COMMAND ${CMAKE_COMMAND}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${LVST_PACKAGING_TMP}/runtime-only
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_runtime_alone.cmake)
set_tests_properties("package: the runtime alone configures and builds with GLM only"
                     PROPERTIES LABELS slow COST 1000)

# Install into a temporary prefix, build samples/engine_consumer against it with
# find_package(lvst COMPONENTS ...), and run both of its programs headless.
if(TARGET lvst::gl_renderer AND TARGET lvst_sample_headless_render)
  add_test(NAME "package: an installed lvst serves a standalone consumer (runtime and GL)"
           COMMAND ${CMAKE_COMMAND}
                   -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${LVST_PACKAGING_TMP}/consumer
                   -DGENERATOR=${CMAKE_GENERATOR}
                   -DLVST_EXE=$<TARGET_FILE:lvst>
                   -DCXX=${CMAKE_CXX_COMPILER}
                   -DSAMPLE_EXE=$<TARGET_FILE:lvst_sample_headless_render>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_installed_consumer.cmake)
  set_tests_properties("package: an installed lvst serves a standalone consumer (runtime and GL)"
                       PROPERTIES TIMEOUT 600 LABELS slow COST 1000)
endif()

# The walkthrough in docs/integration.md shows the code the consumer test builds.
add_test(NAME "package: the integration guide's code is the consumer sample's code"
         COMMAND ${CMAKE_COMMAND} -DDOC=${PROJECT_SOURCE_DIR}/docs/integration.md
                 -DSAMPLE_DIR=${PROJECT_SOURCE_DIR}/samples/engine_consumer
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_snippets.cmake)
set_tests_properties("package: the integration guide's code is the consumer sample's code"
                     PROPERTIES LABELS fast)
