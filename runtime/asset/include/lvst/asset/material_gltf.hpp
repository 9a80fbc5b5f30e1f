#pragma once
// A material as a glTF 2.0 asset (written with tinygltf): a plane mesh, a fallback material
// whose base colour is the plain diffuse texture (for viewers that do not know the extension),
// and the vendor extension LVST_layered_material that carries the layer stack and references
// the KTX2 texture arrays of export_material_ktx2() (docs/format.md, glTF 2.0 asset). No I/O:
// the caller writes the JSON and the files it names.
#include <string>
#include <string_view>

#include <lvst/asset/material_ktx2.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::asset {

inline constexpr std::string_view kGltfExtension = "LVST_layered_material";

// The .gltf JSON (buffers embedded as a data URI): a 1 x (height / width) plane in the XY plane
// facing +Z, centred on the origin, texture coordinates (0, 0) at its top-left corner over the
// window; its material names `baseline_uri` (an 8-bit sRGB PNG of the window's plain diffuse
// colour, lvst::gl::baseline_color()) as the base colour, and its extension the layer stack
// and the KTX2 files `ktx.names`, relative to the .gltf.
std::string material_gltf(const Material& m, const MaterialKtx2& ktx,
                          const std::string& baseline_uri);

}  // namespace lvst::asset
