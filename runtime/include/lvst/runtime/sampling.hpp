#pragma once
// Bilinear sampling of layer planes at continuous texel positions. Texel (x, y) has its centre
// at position (x, y). A tileable material wraps; otherwise positions outside what the plane
// holds are clamped to its edge for the value and reported as invalid (docs/model.md).
#include <cmath>
#include <cstdint>

#include <glm/vec2.hpp>

#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst {

// The four texel indices and the fractional position of a bilinear lookup.
struct BilinearFootprint {
    std::uint32_t i00, i10, i01, i11;
    float fx, fy;  // weight of the +1 neighbour along x and y
    bool valid;
};

inline int wrap_index(int i, int n) {
    const int r = i % n;
    return r < 0 ? r + n : r;
}

inline BilinearFootprint bilinear_footprint(int width, int height, bool wrap, glm::vec2 pos) {
    const float fx0 = std::floor(pos.x), fy0 = std::floor(pos.y);
    const float fx = pos.x - fx0, fy = pos.y - fy0;
    int x0 = static_cast<int>(fx0), y0 = static_cast<int>(fy0);
    int x1 = x0 + 1, y1 = y0 + 1;
    bool valid = true;
    if (wrap) {
        // One division per axis: the +1 neighbour of a wrapped index wraps at most once.
        x0 = wrap_index(x0, width);
        y0 = wrap_index(y0, height);
        x1 = x0 + 1 == width ? 0 : x0 + 1;
        y1 = y0 + 1 == height ? 0 : y0 + 1;
    } else {
        // A footprint that needs texels beyond the border (with non-zero weight) is invalid.
        constexpr float kEdge = 1e-4f;  // positions within this of the last texel count as on it
        valid = pos.x >= -kEdge && pos.y >= -kEdge && pos.x <= float(width - 1) + kEdge &&
                pos.y <= float(height - 1) + kEdge;
        auto clampi = [](int v, int hi) { return v < 0 ? 0 : (v > hi ? hi : v); };
        x0 = clampi(x0, width - 1);
        x1 = clampi(x1, width - 1);
        y0 = clampi(y0, height - 1);
        y1 = clampi(y1, height - 1);
    }
    const auto w = static_cast<std::uint32_t>(width);
    return {static_cast<std::uint32_t>(y0) * w + static_cast<std::uint32_t>(x0),
            static_cast<std::uint32_t>(y0) * w + static_cast<std::uint32_t>(x1),
            static_cast<std::uint32_t>(y1) * w + static_cast<std::uint32_t>(x0),
            static_cast<std::uint32_t>(y1) * w + static_cast<std::uint32_t>(x1),
            fx, fy, valid};
}

// The footprint of window position `pos` in a layer that holds `extent` (Layer::extent): the
// indices are into the layer's planes. A wrapping layer's extent is the window itself.
inline BilinearFootprint bilinear_footprint(const TexelRect& extent, bool wrap, glm::vec2 pos) {
    return bilinear_footprint(extent.width, extent.height, wrap,
                              pos - glm::vec2{static_cast<float>(extent.x), static_cast<float>(extent.y)});
}

// Nested lerps a + f (b - a) rather than four weights: a constant plane then samples to
// exactly its value (weights that sum to 1 - ulp would dim a fully transparent layer).
inline float sample_plane(const float* plane, const BilinearFootprint& f) {
    const float a = plane[f.i00], b = plane[f.i10], c = plane[f.i01], d = plane[f.i11];
    const float top = a + f.fx * (b - a);
    const float bottom = c + f.fx * (d - c);
    return top + f.fy * (bottom - top);
}

// All parameters of `layer` at the footprint (channels the model lacks keep their defaults).
TexelParams sample_layer(const Layer& layer, BrdfModel model, const BilinearFootprint& f);

// The parameters of one texel, without interpolation.
TexelParams texel_params(const Layer& layer, BrdfModel model, std::size_t texel);

// Writes `p` into texel `texel` of `layer` (channels the model lacks are ignored).
void set_texel_params(Layer& layer, BrdfModel model, std::size_t texel, const TexelParams& p);

}  // namespace lvst
