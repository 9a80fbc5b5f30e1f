# Sample programs, each a folder with its own CMakeLists.txt.
#   headless_render  renders materials on meshes offscreen, as an application would
#   engine_consumer  a standalone project built against the installed package (see its README);
#                    the tests build it, it is not part of this tree's build
#   asset_pipeline   a standalone project that fits, synthesizes and packs a folder of BTF data
#                    sets with the lvst command (see its README.md); tests/samples builds it
add_subdirectory(headless_render)
#   vulkan_render    renders a material with the library compiled to SPIR-V, headless (lavapipe),
#                    as `lvst render` does with GL; tests/gl compares the two
add_subdirectory(vulkan_render)
#   web              draws a material in WebGL2 with the GLSL ES 3.00 library (index.html) from
#                    what lvst_sample_web_export writes; tests/gl compares it in headless chromium
add_subdirectory(web)
