#include <lvst/runtime/evaluate.hpp>

#include <array>
#include <cassert>
#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/sampling.hpp>

namespace lvst {

RayGeometry make_ray_geometry(const DirectionPair& dirs, const EvalOptions& options) {
    RayGeometry g;
    g.dirs = dirs;
    g.view_shift = parallax_per_height(dirs.wo, options.theta_cap_deg);
    g.light_shift = parallax_per_height(dirs.wi, options.theta_cap_deg);
    g.view_exponent = std::sqrt(1.f + glm::dot(g.view_shift, g.view_shift));
    g.light_exponent = std::sqrt(1.f + glm::dot(g.light_shift, g.light_shift));
    g.shift_gap = glm::length(g.view_shift - g.light_shift);
    // Lambert sphere: (sin g + (pi - g) cos g) / pi.
    const float c = std::clamp(glm::dot(dirs.wi, dirs.wo), -1.f, 1.f);
    const float angle = std::acos(c);
    g.phase = std::fmax(0.f, (std::sqrt(1.f - c * c) + (std::numbers::pi_v<float> - angle) * c) /
                                 std::numbers::pi_v<float>);
    return g;
}

RayResult evaluate_ray(const Material& m, const RayGeometry& g, const EvalOptions& options,
                       glm::vec2 p, std::span<LayerTerms> terms, const TermsNeeded& needed) {
    assert(terms.empty() || terms.size() == m.layers.size());
    RayResult result;
    const bool wrap = m.tileable;
    const int layer_count = m.layer_count();
    float transmittance = 1.f;  // prod_{m<n} a_m along the view ray
    float below_through = 1.f;  // the same product over the layers below needed.layer
    const bool slab = m.transmittance == Transmittance::Slab;
    const bool correlated = m.shadow_correlation > 0.f;
    const float inv_correlation = correlated ? 1.f / m.shadow_correlation : 0.f;
    for (int n = 0; n < layer_count; ++n) {
        if (n == needed.layer && transmittance < needed.min_visibility && !terms.empty()) {
            // The caller drops this ray: say so in the one entry it reads first.
            terms[n].view_transmittance = transmittance;
            break;
        }
        const Layer& layer = m.layers[n];
        const glm::vec2 q = p + layer.height * g.view_shift;
        const BilinearFootprint f = bilinear_footprint(layer.extent, wrap, q);
        bool valid = f.valid;
        TexelParams params = sample_layer(layer, m.brdf, f);
        if (!options.diffuse_term) params.ld = 0.f;

        // Shadowing: the light reaching q on layer n crosses every layer above at
        // q + (h_m - h_n) t(wi).
        float light = options.incident_radiance;
        if (options.shadows) {
            for (int above = 0; above < n; ++above) {
                const Layer& occluder = m.layers[above];
                const float dh = occluder.height - layer.height;
                const glm::vec2 s = q + dh * g.light_shift;
                const BilinearFootprint fs = bilinear_footprint(occluder.extent, wrap, s);
                valid = valid && fs.valid;
                // Fully shadowed: the remaining occluders cannot change the light (a >= 0).
                // A tileable material's lookups are all valid, so nothing else depends on
                // them; a clamped one still checks every lookup's validity.
                if (light <= 0.f) {
                    if (wrap) break;
                    continue;
                }
                float a = sample_plane(occluder.planes[static_cast<int>(Channel::A)].data(), fs);
                if (slab) a = slab_transmittance(a, g.light_exponent);
                if (correlated) {
                    // The view ray met this occluder at q_above = q - dh t(wo), dh |t(wo) - t(wi)|
                    // from the light lookup; having passed there, the light passes with
                    // P(pass y | pass x) = a + rho (1 - a) for a field of correlation rho.
                    // Written as 1 - (1 - rho)(1 - a): exactly 1 where the lookups coincide.
                    const float rho = 1.f - dh * g.shift_gap * inv_correlation;
                    if (rho > 0.f) a = 1.f - (1.f - rho) * (1.f - a);
                }
                light *= a;
            }
        }
        glm::vec3 reflected = layer_reflected(m, params, g, light);
        if (options.ambient != glm::vec3(0.f) || options.environment) {
            // Ambient light reaches q through the layers straight above it; an environment's
            // irradiance is taken at the normal the cosine law uses (docs/model.md).
            float open = 1.f;
            for (int above = 0; above < n; ++above) {
                const BilinearFootprint fa = bilinear_footprint(m.layers[above].extent, wrap, q);
                float a = sample_plane(m.layers[above].planes[static_cast<int>(Channel::A)].data(), fa);
                open *= a;
            }
            glm::vec3 ambient = options.ambient;
            if (options.environment) {
                const glm::vec3 normal =
                    m.slope_variance > 0.f
                        ? visible_normal(params, visible_slope_lean(m.slope_variance, g.view_shift))
                              .normal()
                        : params.normal();
                ambient += sh_irradiance(*options.environment, normal);
            }
            reflected += params.kd * ambient * open;
        }
        const float through = slab ? slab_transmittance(params.a, g.view_exponent) : params.a;
        if (!terms.empty()) {
            // Field by field: an aggregate built on the stack and copied as a whole stalls on
            // store-to-load forwarding (measured: a sixth of this function's time in a fit).
            LayerTerms& t = terms[n];
            t.reflected = reflected;
            t.attenuation = params.a;
            t.view_attenuation = through;
            t.view_transmittance = transmittance;
            t.light_reaching = light;
            t.position = q;
            t.valid = valid;
        }
        result.radiance += reflected * transmittance;
        // Only layers that are visible along the ray decide whether the pixel is valid.
        if (transmittance > 0.f) result.valid = result.valid && valid;
        transmittance *= through;
        // Below an (almost) opaque point nothing is visible; stop early. The bottom layer is
        // opaque by construction, so this also ends every ray there.
        if (transmittance <= 0.f && terms.empty()) break;
        if (needed.layer >= 0 && n >= needed.layer) {
            if (!needed.below) break;
            if (n > needed.layer) below_through *= through;
            if (below_through <= 0.f) break;
        }
    }
    return result;
}

void render_rectified_rows(const Material& m, const RayGeometry& g, const EvalOptions& options,
                           int first_row, int end_row, RgbImage& image, ValidityMask* valid) {
    assert(image.width == m.width && image.height == m.height);
    assert(!valid || valid->size() == image.pixel_count());
    for (int y = first_row; y < end_row; ++y)
        for (int x = 0; x < m.width; ++x) {
            const RayResult r =
                evaluate_ray(m, g, options, {static_cast<float>(x), static_cast<float>(y)});
            float* px = image.pixel(x, y);
            px[0] = r.radiance.r;
            px[1] = r.radiance.g;
            px[2] = r.radiance.b;
            if (valid) (*valid)[static_cast<std::size_t>(y) * m.width + x] = r.valid;
        }
}

RgbImage render_rectified(const Material& m, const DirectionPair& dirs, const EvalOptions& options,
                          const ParallelFor& parallel, ValidityMask* valid) {
    RgbImage image(m.width, m.height);
    if (valid) valid->assign(image.pixel_count(), 0);
    const RayGeometry g = make_ray_geometry(dirs, options);
    run_parallel(parallel, static_cast<std::size_t>(m.height), 4,
                 [&](std::size_t y0, std::size_t y1) {
                     render_rectified_rows(m, g, options, static_cast<int>(y0),
                                           static_cast<int>(y1), image, valid);
                 });
    return image;
}

}  // namespace lvst
