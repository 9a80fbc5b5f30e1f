#include <lvst/runtime/gl/uniform_blocks.hpp>

#include <cassert>
#include <cmath>

#include <glm/geometric.hpp>

#include <lvst/runtime/direction.hpp>

namespace lvst::gl {

namespace {

glm::vec4 light_position(const LightSource& s) {
    return s.kind == LightKind::Directional ? glm::vec4(glm::normalize(s.vector), 0.f)
                                            : glm::vec4(s.vector, 1.f);
}

}  // namespace

void set_view_lighting(LvstViewBlock& view, const Lighting& lighting) {
    assert(lighting_problem(lighting).empty());
    const std::size_t count = lighting.lights.size();
    if (count > 0) {
        view.light_dir = light_position(lighting.lights[0]);
        view.light_radiance = glm::vec4(lighting.lights[0].radiance, 1.f);
    } else {
        view.light_dir = {0.f, 0.f, 1.f, 0.f};
        view.light_radiance = {0.f, 0.f, 0.f, 1.f};
    }
    view.ambient = glm::vec4(lighting.ambient, 0.f);
    view.light_count = {count > 1 ? static_cast<int>(count) - 1 : 0, 0, 0, 0};
    for (int k = 0; k < kMaxLights - 1; ++k) {
        const std::size_t i = static_cast<std::size_t>(k) + 1;
        view.lights[k] = i < count ? LvstLightBlock{light_position(lighting.lights[i]),
                                                    glm::vec4(lighting.lights[i].radiance, 0.f)}
                                   : LvstLightBlock{};
    }
    for (int c = 0; c < 9; ++c)
        view.sh[c] = lighting.environment
                         ? glm::vec4(lighting.environment->coefficients[c], 0.f)
                         : glm::vec4(0.f);
}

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

void set_plane_values(LvstMaterialBlock& b, std::span<const PlaneArray> planes) {
    for (const PlaneArray& p : planes) {
        const auto k = static_cast<std::size_t>(p.kind);
        b.plane_offset[k] = p.offset;
        b.plane_scale[k] = p.scale;
    }
}

}  // namespace lvst::gl
