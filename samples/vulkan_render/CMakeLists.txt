# The Vulkan sample: draws a material with the GLSL library compiled to SPIR-V (glslang's
# library) into an offscreen image and writes it as `lvst render` does. Built where the Vulkan
# loader and glslang are installed (libvulkan-dev, glslang-dev; scripts/setup.sh installs them).
find_package(Vulkan QUIET)
find_package(glslang CONFIG QUIET)
if(NOT Vulkan_FOUND OR NOT glslang_FOUND OR NOT TARGET lvst::io OR NOT TARGET lvst::runtime_gl)
  message(STATUS "Vulkan or glslang not found: samples/vulkan_render is not built")
  return()
endif()
add_executable(lvst_sample_vulkan_render main.cpp)
target_link_libraries(lvst_sample_vulkan_render PRIVATE
  lvst::runtime_gl lvst::runtime lvst::io Vulkan::Vulkan
  glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits)
lvst_target_defaults(lvst_sample_vulkan_render)
