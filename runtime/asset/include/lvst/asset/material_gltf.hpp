#pragma once
// A material as a glTF 2.0 asset (written with tinygltf): a mesh (the plane of the window, or
// one the caller gives), a fallback material whose base colour is the plain diffuse texture
// (for viewers that do not know the extension), and the vendor extension LVST_layered_material
// that carries the layer stack and references the KTX2 texture arrays of export_material_ktx2()
// (docs/format.md, glTF 2.0 asset): by URI in a .gltf, by buffer view in a .glb. No I/O: the
// caller writes the bytes and, for a .gltf, the files it names.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <lvst/asset/material_ktx2.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::asset {

inline constexpr std::string_view kGltfExtension = "LVST_layered_material";

// An indexed triangle mesh in glTF's conventions, n vertices as flat arrays:
// - positions: 3n floats; normals: 3n, unit length;
// - tangents: 4n, xyz unit length and w = +1 or -1, the bitangent w * cross(N, T) pointing up
//   the texture (towards smaller v), as glTF defines it; the material's tangent frame
//   (docs/model.md: X = +column, Y = +row) is then X = T, Y = -bitangent;
// - uvs: 2n, (0, 0) at the window's top-left texel corner, (1, 1) at its bottom-right, a tile
//   per unit (glTF's uv origin is the image's top-left, as the material's row 0 is);
// - indices: triangles, counter-clockwise seen from outside, each < n.
// material_gltf() and material_glb() throw std::invalid_argument when the sizes disagree.
struct GltfMesh {
    std::string name;
    std::vector<float> positions, normals, tangents, uvs;
    std::vector<std::uint32_t> indices;
};

// The window's plane: `tiles_u` wide and tiles_v * height / width tall (square texels), in the
// XY plane facing +Z, centred on the origin, uv (0, 0) at its top-left corner and (tiles_u,
// tiles_v) at its bottom-right; 4 vertices, 2 triangles. The default mesh of both writers.
GltfMesh gltf_plane(const Material& m, float tiles_u = 1.f, float tiles_v = 1.f);

// The .gltf JSON (buffers embedded as a data URI) with `mesh`; its material names
// `baseline_uri` (an 8-bit sRGB PNG of the window's plain diffuse colour,
// lvst::gl::baseline_color()) as the base colour, and its extension the layer stack and the
// KTX2 files `ktx.names`, relative to the .gltf.
std::string material_gltf(const Material& m, const MaterialKtx2& ktx,
                          const std::string& baseline_uri);
std::string material_gltf(const Material& m, const MaterialKtx2& ktx,
                          const std::string& baseline_uri, const GltfMesh& mesh);

// The same asset as one binary glTF (.glb): the mesh, `baseline_png` (the PNG's bytes) and
// every KTX2 file `ktx.files` in its binary chunk, each as a buffer view; the extension's
// planes name their buffer view instead of a URI.
std::vector<std::uint8_t> material_glb(const Material& m, const MaterialKtx2& ktx,
                                       const std::vector<std::uint8_t>& baseline_png);
std::vector<std::uint8_t> material_glb(const Material& m, const MaterialKtx2& ktx,
                                       const std::vector<std::uint8_t>& baseline_png,
                                       const GltfMesh& mesh);

}  // namespace lvst::asset
