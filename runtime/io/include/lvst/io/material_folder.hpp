#pragma once
// The `.lvst` material folder (docs/format.md): material.json plus one half-float OpenEXR per layer
// (layer_00.exr is the top layer) with named channels "Kd.R Kd.G Kd.B a Ld N.x N.y" and, for
// Lafortune, "Ks.R Ks.G Ks.B C.x C.y C.z k", so that standard image tools open them.
#include <filesystem>

#include <lvst/runtime/material.hpp>

namespace lvst {

// Version 2: a layer's EXR data window may extend beyond its display window (the material's
// window), and material.json repeats each layer's extent. Version 1 files (data window =
// display window) read as before.
inline constexpr int kLvstFormatVersion = 2;

// Reads and validates a material. Throws InputError naming the file and the problem.
Material read_material(const std::filesystem::path& folder);

// Writes atomically: everything goes to a temporary sibling folder first, which then replaces
// `folder` by rename; if anything fails, an existing `folder` is left untouched. Parameters are
// stored as half floats (call quantize_to_half() first to keep the in-memory copy identical).
void write_material(const Material& m, const std::filesystem::path& folder);

// Storage in bytes of the parameter planes as written (half floats), without compression.
std::size_t material_parameter_bytes(const Material& m);

}  // namespace lvst
