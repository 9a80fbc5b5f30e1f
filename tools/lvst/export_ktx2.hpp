#pragma once
// `lvst export M --format ktx2 [--compress MODE] -o DIR` (cmd_export_ktx2.cpp).
#include <filesystem>
#include <string>

#include <lvst/runtime/material.hpp>

namespace lvst::tool {

// Checks `compress` and the folder `output` (empty, absent or an earlier KTX2 export), writes
// `m` (read from `input`) as one KTX2 texture array per parameter kind into it (through a
// temporary sibling renamed into place), with `gltf` also material.gltf and baseline.png (the
// glTF 2.0 asset, material_gltf.hpp), prints each kind's format, bytes and measured error,
// and returns the material as a GPU samples the files' base levels (decoded_material()).
// Throws InputError on bad input.
Material export_ktx2(const Material& m, const std::filesystem::path& input,
                     const std::filesystem::path& output, const std::string& compress,
                     bool gltf = false);

}  // namespace lvst::tool
