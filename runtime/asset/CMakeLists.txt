# lvst::asset: the material in the containers and GPU formats engines load: KTX 2.0 texture
# arrays (written to the Khronos specification; Debian has no libktx) and a glTF 2.0 asset with a
# vendor extension (tinygltf), BC1/BC3/BC4/BC5 through
# libsquish and ASTC LDR through astcenc, with formats chosen by measured error; and the reader
# of both that loads the glTF asset back into a material (material_gltf_reader.hpp, its only
# file I/O). Uses the runtime's packing and mip levels (lvst::runtime_gl, no GL calls).
find_package(astcenc CONFIG REQUIRED)   # astcenc::astcenc (defines ASTCENC_DYNAMIC_LIBRARY)
# libsquish has no CMake config, and Debian's libsquish.pc names "/include" (a prefix left
# empty), which CMake rejects in an imported target: find the header and library directly.
find_package(TinyGLTF CONFIG REQUIRED)  # TinyGLTF::TinyGLTF, <tiny_gltf.h> (a shared library)
find_path(LVST_SQUISH_INCLUDE_DIR squish.h REQUIRED)
find_library(LVST_SQUISH_LIBRARY squish REQUIRED)

add_library(lvst_asset
  src/block_codec.cpp
  src/gpu_format.cpp
  src/ktx2_file.cpp
  src/material_gltf.cpp
  src/material_gltf_reader.cpp
  src/material_ktx2.cpp
  src/plane_kind.cpp)
add_library(lvst::asset ALIAS lvst_asset)
set_target_properties(lvst_asset PROPERTIES EXPORT_NAME asset POSITION_INDEPENDENT_CODE ON)
target_include_directories(lvst_asset PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lvst_asset
  PUBLIC lvst::runtime lvst::runtime_gl
  PRIVATE astcenc::astcenc TinyGLTF::TinyGLTF ${LVST_SQUISH_LIBRARY})
target_include_directories(lvst_asset SYSTEM PRIVATE ${LVST_SQUISH_INCLUDE_DIR})
target_compile_definitions(lvst_asset PRIVATE LVST_ASSET_VERSION="${PROJECT_VERSION}")
lvst_target_defaults(lvst_asset)
