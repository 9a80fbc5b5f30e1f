#include <lvst/runtime/gl/uniform_blocks.hpp>

#include <cmath>

#include <lvst/runtime/direction.hpp>

namespace lvst::gl {

LvstMaterialBlock material_block(const Material& m, const TexelRect& slices, float theta_cap_deg,
                                 float surface, float collapse_pixels, float lod_bias) {
    LvstMaterialBlock b;
    // uv -> window texel positions use the window; lookups use what the slices cover.
    b.size = {float(m.width), float(m.height), 1.f / float(m.width), 1.f / float(m.height)};
    b.extent = {float(slices.x), float(slices.y), 1.f / float(slices.width), 1.f / float(slices.height)};
    b.params = {std::tan(theta_cap_deg * kDegToRad), 0.f, m.shadow_correlation, m.phase_weight};
    b.lod = {std::abs(m.layers.front().height - m.layers.back().height), collapse_pixels, lod_bias,
             0.f};
    b.normals = {m.slope_variance, 0.f, 0.f, 0.f};
    for (int n = 0; n < m.layer_count(); ++n)
        b.layer_height[n] = {m.layers[n].height - surface, 0.f, 0.f, 0.f};
    return b;
}

}  // namespace lvst::gl
