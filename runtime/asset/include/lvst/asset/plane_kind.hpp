#pragma once
// The parameter kinds the KTX2 export puts into one texture array each (docs/format.md, KTX2
// containers): where their channels lie in the runtime's packed layer slices
// (texture_layout.hpp), the formats that may hold them, and the range they are encoded from.
// Which format `auto` takes is decided by the renders (material_ktx2.hpp).
#include <array>
#include <optional>
#include <span>
#include <string_view>

#include <lvst/asset/gpu_format.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::asset {

enum class PlaneKind {
    Colour,       // Kd.R, Kd.G, Kd.B
    Attenuation,  // a
    Normal,       // N.x, N.y
    Radiance,     // Ld, the diffuse radiance term
    Specular,     // Lafortune: Ks.R, Ks.G, Ks.B, k
    Lobe,         // Lafortune: C.x, C.y, C.z
};

struct PlaneKindInfo {
    std::string_view name;            // "colour", "attenuation", "normal", "radiance", ...
    std::string_view file;            // "colour.ktx2", ...
    int components;                   // 1-4
    std::array<Channel, 4> channels;  // the first `components` are used
    int slice;                        // slice of a layer in pack_layer_slices() (0-3)
    int first;                        // first RGBA component of that slice
    // The range the 8-bit and compressed formats always encode, widened to the data's own:
    // offset = min(lo, data min), scale = max(hi, data max) - offset.
    float lo, hi;
    bool lafortune;  // only in Lafortune materials
};

const PlaneKindInfo& plane_kind_info(PlaneKind k);
// The kinds a material of `brdf` exports, in file order.
std::span<const PlaneKind> plane_kinds(BrdfModel brdf);

// How the formats are chosen (`lvst export --compress`).
enum class Compression {
    Auto,    // per kind, the fewest bits per texel whose renders keep kKindRenderPsnr
    None,    // half floats (R16F, RG16F, RGBA16F)
    Unorm8,  // R8, RG8, RGBA8
    Bc,      // BC1 colour, BC4 attenuation and radiance, BC5 normal
    Astc4x4,
    Astc6x6,
    Astc8x8,
    Astc4x4Hdr,  // ASTC HDR blocks for every kind (the GPU needs the ASTC HDR extension)
    Astc6x6Hdr,
    Astc8x8Hdr,
    AutoHdr,  // Auto with the ASTC HDR formats too, which also compress the Lafortune kinds
};
std::optional<Compression> compression_from_name(std::string_view name);
std::string_view compression_name(Compression c);

// The formats `c` considers for `k`, fewest bits per texel first (Auto and AutoHdr: all of
// them; the others one). The Lafortune kinds take them too, each component mapped from its own
// range (material_ktx2.hpp, KindExport), since their exponents and lobe axes span ranges
// unlike their albedos'; the specular kind's four components go to BC3 where the others'
// three go to BC1.
std::span<const GpuFormat> candidate_formats(PlaneKind k, Compression c);

}  // namespace lvst::asset
