#pragma once
// Loading the glTF 2.0 asset that `lvst export --format gltf|glb` writes (material_gltf.hpp): the
// LVST_layered_material extension gives the layer stack and, per parameter kind, a KTX2
// texture array (ktx2_file.hpp) with its format, offset and scale; the arrays' base levels are
// decoded (decode_kind_planes(), the decoding the export measures its error with) back into a
// Material, as a GPU samples them. What is refused: docs/format.md, glTF 2.0 asset.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <lvst/asset/gpu_format.hpp>
#include <lvst/asset/material_ktx2.hpp>
#include <lvst/asset/plane_kind.hpp>
#include <lvst/runtime/gl/plane_arrays.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::asset {

// What the asset stores, beyond the material: one entry per kind, in the material's file order
// (plane_kinds()).
struct GltfKindInfo {
    StoredKind stored;        // kind, format, offset and scale
    std::string uri;          // as the extension names it, relative to the .gltf; or empty,
    int buffer_view = -1;     // and this buffer view holds the file (a .glb); else -1
    std::size_t file_bytes;   // the KTX2 file
    std::size_t level_bytes;  // its texel data, every level (what a GPU holds of it)
    int levels;
};
struct GltfMaterialInfo {
    TexelRect extent;  // the arrays' texels in window coordinates (the union of the layers')
    std::vector<GltfKindInfo> kinds;
};

// The material of the .gltf or .glb `file` (told apart by the GLB magic), each layer over its own
// extent as exported (an asset whose layers carry none: over the arrays' extent, the union of
// the layers', where the arrays replicate each layer's edge), FitInfo empty, surface_height set
// from the asset. KTX2 URIs are read relative to the .gltf's
// folder; one that is absolute, has a scheme or percent escapes, or leads outside that folder (a
// `..` component or a symbolic link) is refused. A plane may name a buffer view instead (what a
// .glb holds); every buffer view must lie inside its buffer. Throws InputError "<file>: <problem>"
// on anything it refuses, naming the KTX2 file when the problem lies in one; the result passes
// validate(). With `info`, also what the asset stores per kind.
// With `planes`, also the KTX2 arrays as stored, every level, with their GL formats and the
// offsets and scales (0 and 1 for half floats), for the shaders' LVST_PLANES: what a GPU
// holds of the asset (plane_arrays.hpp).
Material load_material_gltf(const std::filesystem::path& file, GltfMaterialInfo* info = nullptr,
                            std::vector<gl::PlaneArray>* planes = nullptr);

}  // namespace lvst::asset
