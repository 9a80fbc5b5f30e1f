#pragma once
// A material as KTX2 texture arrays, one file per parameter kind (plane_kind.hpp), each array
// layer a layer of the material (top first), with the mip levels the runtime builds for level
// of detail (layer_mips.hpp: coverage kept), in formats chosen by measured error
// (docs/format.md, KTX2 containers). Bytes in memory; no I/O.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <lvst/asset/gpu_format.hpp>
#include <lvst/asset/plane_kind.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::asset {

// What the choice of formats measures a kind's renders with (kRenderProbePairs direction
// pairs, shadows on, at most kRenderProbeSide x kRenderProbeSide evenly spaced pixels of the
// window: the CPU model, docs/format.md, KTX2 containers), and the PSNR they must keep.
inline constexpr int kRenderProbePairs = 12;
inline constexpr int kRenderProbeSide = 48;
// The default 8-bit sRGB PSNR the probe's renders with one kind decoded from a format (the
// others as they are) must keep against the material's own: 40 dB is an RMS error of 2.5 sRGB
// codes, so that four to six kinds compressed together stay near 35 dB, far closer than a fit
// comes to its data (docs/format.md, KTX2 containers, gives the figures).
inline constexpr double kKindRenderPsnr = 40.0;

// The error of one format on one kind's base level, in parameter units, over every layer and
// every texel of the texture extent, and in the renders of the material with only this kind
// decoded from it.
struct FormatMeasurement {
    GpuFormat format = GpuFormat::RGBA16F;
    std::size_t bytes = 0;  // base level, every layer
    double rmse = 0, max_error = 0;
    double render_psnr = 0;  // the probe's 8-bit sRGB PSNR (infinity: identical)
    bool within = false;     // render_psnr at least the export's bound (kKindRenderPsnr)
};

// Per component of a kind (components beyond the kind's unused): how stored texels map to
// values.
using ComponentValues = std::array<float, 4>;

struct KindExport {
    PlaneKind kind = PlaneKind::Colour;
    GpuFormat format = GpuFormat::RGBA16F;  // the one written
    // value = offset[c] + scale[c] * stored for component c (UNORM, BC, ASTC). One range for
    // every component of a kind in one unit (colour, attenuation, normal, radiance); each its
    // own for the Lafortune kinds, whose components differ in unit and range (albedos and
    // exponent; the lobe's axes).
    ComponentValues offset{0.f, 0.f, 0.f, 0.f}, scale{1.f, 1.f, 1.f, 1.f};
    FormatMeasurement chosen;                 // its measurement
    std::vector<FormatMeasurement> measured;  // every format measured, in the order tried
    std::size_t file_bytes = 0;               // the KTX2 file, every level
    std::size_t level_bytes = 0;              // texel data of every level
    std::size_t half_level_bytes = 0;         // the same levels' components as half floats
};

struct MaterialKtx2 {
    std::vector<KindExport> kinds;
    std::vector<std::string> names;                     // file names, one per kind
    std::vector<std::vector<std::uint8_t>> files;       // their bytes
    int width = 0, height = 0, layers = 0, levels = 0;  // the arrays (texture_extent()'s size)
    // What the runtime's RGBA16F layer array of the same levels takes (material_textures.hpp).
    std::size_t runtime_half_bytes = 0;
};

// Exports `m` (valid: validate()) with the formats `c` chooses. Auto measures the candidates of
// each kind from the fewest bits per texel up and takes the first whose renders (that kind
// alone decoded from it) keep `kind_psnr` dB (at equal bits the higher PSNR); the half-float
// format ends every list and is taken when nothing else meets it.
MaterialKtx2 export_material_ktx2(const Material& m, Compression c,
                                  double kind_psnr = kKindRenderPsnr);

// `m` as a GPU samples the exported files' base levels (`ktx` from export_material_ktx2(m, ...)):
// every plane decoded and mapped back with its offset and scale, each layer at its own extent.
// A decoded normal outside the unit disc is scaled onto it (the model needs |N.xy| <= 1), and
// the attenuation is clamped to [0, 1]; everything else is as decoded.
Material decoded_material(const Material& m, const MaterialKtx2& ktx);

// How one kind's array stores its values: value = offset[c] + scale[c] * stored for the UNORM
// and compressed formats, the stored value itself for half floats.
struct StoredKind {
    PlaneKind kind = PlaneKind::Colour;
    GpuFormat format = GpuFormat::RGBA16F;
    ComponentValues offset{0.f, 0.f, 0.f, 0.f}, scale{1.f, 1.f, 1.f, 1.f};
};

// The one decoding of an exported kind, shared by decoded_material() and the glTF reader
// (material_gltf_reader.hpp): decodes `base` (a base level of arrays of `array.width` x
// `array.height` texels whose texel (0, 0) lies at (`array.x`, `array.y`) in window
// coordinates: image_bytes(k.format, array.width, array.height) bytes per layer,
// m.layer_count() layers, layer 0 first) into the kind's planes of every layer of `m`, each
// at its own extent, which must lie inside `array`. A decoded normal outside the unit disc is
// scaled onto it (the model needs |N.xy| <= 1), and the attenuation is clamped to [0, 1]
// (compression may overshoot both by a few codes). Throws std::invalid_argument on sizes that
// disagree (a precondition: readers check the files first).
void decode_kind_planes(Material& m, const StoredKind& k, const TexelRect& array,
                        std::span<const std::uint8_t> base);

// The texels of kind `k` of layer `layer` in the runtime's packed layer slices `slices`
// (pack_layer_slices() or a level of build_layer_mips(): `spl` slices per layer, `texels` RGBA
// texels each): `texels` texels of the kind's components, in parameter units.
std::vector<float> kind_texels(PlaneKind k, const float* slices, std::size_t texels, int spl,
                               int layer);

}  // namespace lvst::asset
