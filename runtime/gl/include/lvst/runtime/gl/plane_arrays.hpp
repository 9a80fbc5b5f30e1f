#pragma once
// A material's parameters as the glTF asset stores them (docs/format.md, KTX2 containers): one
// texture array per parameter kind, each array layer a material layer (top first), in the
// format the export chose (BC, ASTC, 8-bit UNORM or half floats), with every mip level. The
// shaders sample them as stored with LVST_PLANES (lvst_plane_*), mapping each component through
// its offset and scale, so the GPU holds the compressed bytes; the runtime's own lvst_layers
// holds decoded floats. Data only, no GL calls: GL enum values name the formats, as a KTX2
// loader's format table gives them (lvst::asset::load_material_gltf() fills these).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::gl {

// The kinds, in the order of lvst_plane_offset / lvst_plane_scale and of the sampler units
// (Bindings::planes_unit + kind).
inline constexpr int kPlaneKinds = 6;

struct PlaneArray {
    enum Kind { Colour, Attenuation, Normal, Radiance, Specular, Lobe };
    Kind kind = Colour;
    // The GL internal format: a compressed one (GL_COMPRESSED_RGBA_S3TC_DXT1_EXT,
    // GL_COMPRESSED_RED_RGTC1, GL_COMPRESSED_RGBA_ASTC_4x4_KHR, ...) uploaded with
    // glCompressedTexImage3D, else a sized one (GL_R8, GL_RGBA16F, ...) uploaded with
    // glTexImage3D from `format` and `type` (GL_RED, GL_UNSIGNED_BYTE, GL_HALF_FLOAT, ...).
    unsigned internal_format = 0;
    bool compressed = false;
    unsigned format = 0, type = 0;
    std::string format_name;  // the asset's name of it ("bc5", "astc6x6", ...), for messages
    // The GL extension that samples the format ("GL_EXT_texture_compression_s3tc",
    // "GL_KHR_texture_compression_astc_ldr", "GL_KHR_texture_compression_astc_hdr"; empty:
    // core GL 3.3). The ASTC HDR blocks share the LDR formats' enums, and a GL without the HDR
    // profile decodes them to the error colour without an error: the extension is checked.
    std::string gl_extension;
    int width = 0, height = 0, layers = 0;  // level 0; layers: the material's
    // levels[0] is the base level; level l is max(1, width >> l) x max(1, height >> l), every
    // array layer of it, layer 0 first. Rows tightly packed.
    std::vector<std::vector<std::uint8_t>> levels;
    // value = offset[c] + scale[c] * stored texel for component c (half floats: 0 and 1).
    glm::vec4 offset{0.f}, scale{1.f};
};

// What keeps `planes` from standing for `m`'s parameters over `extent` (texture_extent(m)):
// a kind missing or twice (Specular and Lobe exactly for a Lafortune material), an array of
// another size or layer count, no level, or more levels than the chain has. Empty: none.
std::string plane_arrays_problem(std::span<const PlaneArray> planes, const Material& m,
                                 const TexelRect& extent);

// The GPU bytes of the planes' texels, every level.
std::size_t plane_array_bytes(std::span<const PlaneArray> planes);

}  // namespace lvst::gl
