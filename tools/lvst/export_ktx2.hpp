#pragma once
// `lvst export M --format ktx2|gltf|glb [--compress MODE] [--mesh NAME] [--tiles U,V] -o DIR`
// (cmd_export_ktx2.cpp).
#include <filesystem>
#include <optional>
#include <string>

#include <lvst/runtime/material.hpp>

namespace lvst::tool {

// What goes around the KTX2 arrays.
enum class AssetContainer {
    None,  // the arrays alone
    Gltf,  // material.gltf and baseline.png beside them
    Glb,   // material.glb alone: mesh, baseline PNG and arrays in its binary chunk
};

struct AssetOptions {
    AssetContainer container = AssetContainer::None;
    // The asset's mesh: "plane" (the window's aspect, asset::gltf_plane()), "sphere",
    // "cylinder", "torus" or an .obj file, as `lvst render --mesh` takes them.
    std::string mesh = "plane";
    std::string tiles;  // "U,V" texture repeats over the mesh; empty: the mesh's default
    // --kind-psnr: the PSNR each kind's renders must keep for auto and auto-hdr (empty: the
    // library's, asset::kKindRenderPsnr).
    std::optional<double> kind_psnr;
};

// Checks `compress` and the folder `output` (empty, absent or an earlier KTX2 export), writes
// `m` (read from `input`) as one KTX2 texture array per parameter kind into it (through a
// temporary sibling renamed into place), or the glTF 2.0 asset `options` asks for
// (material_gltf.hpp), prints each kind's format, bytes and measured error, and returns the
// material as a GPU samples the files' base levels (decoded_material()). Throws InputError on
// bad input.
Material export_ktx2(const Material& m, const std::filesystem::path& input,
                     const std::filesystem::path& output, const std::string& compress,
                     const AssetOptions& options = {});

}  // namespace lvst::tool
