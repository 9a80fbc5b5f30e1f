#pragma once
// The `.lvst` material folder (docs/format.md): material.json plus one half-float OpenEXR per layer
// (layer_00.exr is the top layer) with named channels "Kd.R Kd.G Kd.B a Ld N.x N.y" and, for
// Lafortune, "Ks.R Ks.G Ks.B C.x C.y C.z k", so that standard image tools open them.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <lvst/runtime/material.hpp>

namespace lvst {

// Version 2: a layer's EXR data window may extend beyond its display window (the material's
// window), and material.json repeats each layer's extent. Version 1 files (data window =
// display window) read as before.
// Version 3: the planes may be quantised PNGs ("encoding"; written only for those, so that
// EXR materials stay readable by version 2 readers).
inline constexpr int kLvstFormatVersion = 3;

// How a folder stores the parameter planes (docs/format.md, Plane encodings).
//   ExrHalf: one half-float OpenEXR per layer with named channels: the toolkit's own format.
//   Png8, Png16: per layer, the channels in groups of three (channel order) as 8- or 16-bit
//     RGB PNGs, every channel quantised evenly over its own [min, max] in that layer (so values
//     at the extremes, a transparent a = 1 or an opaque a = 0, stay exact), the Lafortune
//     exponent on a log scale; material.json (format version 3) records the ranges. What an
//     engine loads as ordinary textures; `lvst export` writes them and prints what each costs.
enum class PlaneEncoding { ExrHalf, Png8, Png16 };
std::string_view plane_encoding_name(PlaneEncoding e);  // "exr-half" | "png8" | "png16"
std::optional<PlaneEncoding> plane_encoding_from_name(std::string_view name);

// Reads and validates a material in any encoding (reported in `encoding` when not null).
// Throws InputError naming the file and the problem.
Material read_material(const std::filesystem::path& folder, PlaneEncoding* encoding = nullptr);

// Writes atomically: everything goes to a temporary sibling folder first, which then replaces
// `folder` by rename; if anything fails, an existing `folder` is left untouched. Parameters are
// stored as half floats (call quantize_to_half() first to keep the in-memory copy identical).
void write_material(const Material& m, const std::filesystem::path& folder);
// The same in another encoding (ExrHalf: the above). Quantised encodings round every value to
// its channel's grid; read_material() gives back the rounded values.
void write_material(const Material& m, const std::filesystem::path& folder, PlaneEncoding encoding);

// The first parameter value beyond half precision (|v| > 65504, which a half float stores as
// infinity) as "layer L channel C holds V", or empty. write_material() (ExrHalf) and
// write_packed_material() (PackScalar::Half) refuse such a material before writing anything.
std::string half_precision_problem(const Material& m);

// Storage in bytes of the parameter planes as written (half floats, or 1 or 2 bytes per value
// of each three-channel image), without compression.
std::size_t material_parameter_bytes(const Material& m, PlaneEncoding encoding = PlaneEncoding::ExrHalf);

}  // namespace lvst
