// Where a fit puts its layers: their heights over a range, and the texels each must hold so that
// every training ray's lookups stay inside it (fitter.hpp).
#include <lvst/fit/fitter.hpp>

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/vec2.hpp>

#include <lvst/runtime/sampling.hpp>

namespace lvst::fit {

std::vector<float> layer_heights(float bottom, float top, int layers) {
    std::vector<float> h;
    if (layers <= 0) return h;
    if (layers == 1) return {0.5f * (bottom + top)};
    for (int n = 0; n < layers; ++n)
        h.push_back(top - (top - bottom) * static_cast<float>(n) / static_cast<float>(layers - 1));
    return h;
}

std::vector<TexelRect> layer_extents(int width, int height, std::span<const DirectionPair> dirs,
                                     std::span<const float> heights, float theta_cap_deg,
                                     int guard) {
    // Offsets from the window of every lookup a training ray makes on layer n: its view lookup
    // h_n t(wo), and the light lookups of the points below it on their way to the light,
    // h_j t(wo) + (h_n - h_j) t(wi) for every layer j under n.
    const std::size_t layers = heights.size();
    std::vector<glm::vec2> lo(layers, glm::vec2{0.f}), hi(layers, glm::vec2{0.f});
    for (const DirectionPair& d : dirs) {
        const glm::vec2 to = parallax_per_height(d.wo, theta_cap_deg);
        const glm::vec2 ti = parallax_per_height(d.wi, theta_cap_deg);
        for (std::size_t n = 0; n < layers; ++n) {
            auto add = [&](glm::vec2 v) {
                lo[n] = glm::min(lo[n], v);
                hi[n] = glm::max(hi[n], v);
            };
            add(heights[n] * to);
            for (std::size_t j = n + 1; j < layers; ++j)
                add(heights[j] * to + (heights[n] - heights[j]) * ti);
        }
    }
    std::vector<TexelRect> extents(layers);
    for (std::size_t n = 0; n < layers; ++n) {
        // A bilinear lookup at offset v needs texels floor(v) .. ceil(v) beyond the border
        // texels; the slack absorbs rounding of positions that land on a texel exactly.
        constexpr float kSlack = 1e-3f;
        const int x0 = std::min(0, static_cast<int>(std::floor(lo[n].x + kSlack)));
        const int y0 = std::min(0, static_cast<int>(std::floor(lo[n].y + kSlack)));
        const int x1 = std::max(width, width + static_cast<int>(std::ceil(hi[n].x - kSlack)));
        const int y1 = std::max(height, height + static_cast<int>(std::ceil(hi[n].y - kSlack)));
        extents[n] = {x0, y0, x1 - x0, y1 - y0};
        if (guard > 0 && !(extents[n] == TexelRect{0, 0, width, height}))
            extents[n] = {x0 - guard, y0 - guard, x1 - x0 + 2 * guard, y1 - y0 + 2 * guard};
    }
    return extents;
}

}  // namespace lvst::fit
