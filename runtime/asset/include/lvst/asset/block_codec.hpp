#pragma once
// Encoding and decoding one image in a GpuFormat: half floats and 8-bit UNORM by rounding, BC1,
// BC3, BC4 and BC5 through libsquish (BC4 and BC5 decoded here: libsquish 1.15 decodes them
// wrongly), ASTC LDR through the Arm ASTC encoder (astcenc). Decoding
// is what a GPU's sampler returns for each texel (without filtering), so the error of a format
// is measured on what the renderer will read.
#include <cstdint>
#include <span>
#include <vector>

#include <lvst/asset/gpu_format.hpp>

namespace lvst::asset {

// `texels` holds width * height texels of `components` (1-4) interleaved values, row-major.
// For a half-float format they are stored as they are; for the others they must lie in [0, 1]
// (values outside are clamped). Components the format holds beyond `components` are written as
// 0 (green, blue) and 1 (alpha), except that a single component goes into red, green and blue
// of BC1, BC3 and ASTC (a grey image; BC4 reads red); a format with fewer components than
// `components` is an std::invalid_argument. Returns image_bytes(f, width, height) bytes.
std::vector<std::uint8_t> encode_image(GpuFormat f, int width, int height, int components,
                                       std::span<const float> texels);

// The inverse: width * height texels of `components` values, as a GPU reads them.
std::vector<float> decode_image(GpuFormat f, int width, int height, int components,
                                std::span<const std::uint8_t> data);

}  // namespace lvst::asset
