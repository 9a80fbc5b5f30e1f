#pragma once
// A plain interleaved linear-RGB float image, the currency between the model, the data sets and
// the tools. Row 0 is the first row stored in a file (docs/model.md, Conventions).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lvst {

struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;  // width * height * 3, linear

    RgbImage() = default;
    RgbImage(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0.f) {}
    std::size_t pixel_count() const { return static_cast<std::size_t>(width) * height; }
    float* pixel(int x, int y) { return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3; }
    const float* pixel(int x, int y) const {
        return rgb.data() + (static_cast<std::size_t>(y) * width + x) * 3;
    }
};

// Per-pixel validity (1 = the pixel's footprint stayed inside the material, docs/model.md,
// Sampling).
using ValidityMask = std::vector<std::uint8_t>;

}  // namespace lvst
