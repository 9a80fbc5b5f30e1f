#pragma once
// The packed in-memory form of a material: one contiguous, position-independent byte buffer
// that an engine stores in its own archives, streams, memory-maps or embeds, and reads back
// without files, OpenImageIO or exceptions. It carries exactly what the model evaluates (the
// window, tiling, BRDF model, and per layer its height, extent and parameter planes); the
// informational FitInfo of a `.lvst` folder is not part of it; the mesh surface height and the
// model's reading (transmittance, shadow correlation, phase weight, slope variance) are.
//
// Layout (all integers little-endian, every field at a fixed offset; docs/format.md):
//   0   char[8]  magic "LVSTPACK"
//   8   u32      version (kPackVersion)
//   12  u32      width            16  u32  height
//   20  u8       tileable (0|1)   21  u8   brdf (0 diffuse, 1 lafortune)
//   22  u8       scalar (0 half, 1 float32)   23  u8  transmittance (0 discrete, 1 slab)
//   24  u32      layer count      28  f32  surface height (NaN: unset, the bottom layer)
//   32  f32      shadow correlation (texels)  36  f32  phase weight
//   40  f32      slope variance (version 2; a version 1 buffer has none: 0, and its layer
//                records start at 40)
//   44  per layer, 20 bytes: f32 height, i32 extent.x, i32 extent.y, u32 extent.width,
//       u32 extent.height
//   ..  per layer, per channel in Channel order (channel_count(brdf) of them), extent.count()
//       scalars, row-major from the extent's first texel
//   end u64      FNV-1a 64 of every byte before it
//
// Reading checks every size against the buffer before it allocates anything, the checksum,
// and every invariant of the model (material_problem()), so a truncated, corrupted or hostile
// buffer gets a status, never a crash, an out-of-bounds read or an unbounded allocation.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <lvst/runtime/material.hpp>

namespace lvst {

inline constexpr std::uint32_t kPackVersion = 2;

enum class PackScalar : std::uint8_t {
    Half = 0,     // 2 bytes a value: what `.lvst` files store (round with quantize_to_half())
    Float32 = 1,  // 4 bytes a value: exact
};

enum class PackStatus : int {
    Ok = 0,
    Truncated,           // the buffer ends before what its header announces
    NotPacked,           // no "LVSTPACK" magic: not a packed material
    UnsupportedVersion,  // written by a newer format version
    BadHeader,           // sizes, flags or layer records out of range
    SizeMismatch,        // bytes follow the checksum, or the sizes disagree with the length
    ChecksumMismatch,    // the bytes were changed after writing
    InvalidMaterial,     // decoded, but breaks an invariant of the model (see `detail`)
    OutOfMemory,         // the material is valid but could not be allocated
};

// A short English description of a status ("buffer truncated").
std::string_view pack_status_text(PackStatus status) noexcept;

// Bytes pack_material() writes for `m` (0 if `m` is too large for the format's u32 fields).
std::size_t packed_size(const Material& m, PackScalar scalar = PackScalar::Half) noexcept;

// Packs a material that validate() accepts. Half storage rounds every value to half precision
// (as `.lvst` files do). Throws std::invalid_argument for a material that breaks an
// invariant, std::length_error for one beyond the format's limits.
std::vector<std::uint8_t> pack_material(const Material& m, PackScalar scalar = PackScalar::Half);

// Reads a packed material into `out`. Never throws. On any status other than Ok, `out` is
// left unchanged and `detail` (if given) receives one line naming the field or layer at
// fault. The buffer needs no alignment and is not referenced after the call returns.
PackStatus unpack_material(std::span<const std::uint8_t> bytes, Material& out,
                           std::string* detail = nullptr) noexcept;

}  // namespace lvst
