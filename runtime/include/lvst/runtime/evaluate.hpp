#pragma once
// THE evaluation of the LVST model (docs/model.md). Every other part of the toolkit (the fitter's
// forward model, render-btf, the CPU reference renderer, the GLSL tests) calls this, so there
// is one definition of parallax, sampling, shadowing, BRDF and compositing.
//
// For a rectified pixel p and directions (wi, wo):
//   layer n is seen at q_n = p + h_n t(wo)                      (docs/model.md, Parallax)
//   light reaching it  Li_n = Li * prod_{m<n} a_m(q_n + (h_m - h_n) t(wi))  (shadows)
//   Ll_n = f_n(wi, wo) (Li_n + Ld_n) max(0, N_n . wi)  [+ Kd_n E(N_n) prod_{m<n} a_m(q_n)]
//   (E = ambient + the SH environment's irradiance / pi at the shading normal)
//   Lo   = sum_n Ll_n(q_n) prod_{m<n} a_m(q_m)
// Material::transmittance = Slab reads every a along a ray of polar angle theta as
// a^(1/cos theta) (view ray: theta_o, light ray: theta_i; the capped angle of the parallax);
// Material::shadow_correlation = r > 0 replaces each shadow factor a_m(y), y the light lookup,
// by a_m(y) + rho (1 - a_m(y)), rho = max(0, 1 - |x - y| / r), x the view ray's lookup on
// layer m: light and view rays through the same texels are blocked together (the hot spot);
// Material::slope_variance = s > 0 shades every layer with the normal the view sees,
// visible_normal(), leaned towards it by visible_slope_lean(s, t(wo)).
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/environment.hpp>
#include <lvst/runtime/image.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/parallel_hook.hpp>

namespace lvst {

struct EvalOptions {
    bool shadows = true;              // layers above attenuate the light (off while fitting)
    float theta_cap_deg = 85.f;       // |t(w)| is capped at tan(cap) (docs/model.md)
    float incident_radiance = 1.f;    // Li of the sample
    // Uniform ambient light from above, for display (0 for BTF samples and fitting): each layer
    // adds Kd * ambient times the transmittance of the layers straight above it, so relief
    // keeps its depth and no surface turned from the key light is black.
    glm::vec3 ambient{0.f};
    // An environment (docs/model.md, Lights and environment): each layer adds Kd times its SH
    // irradiance at the layer's shading normal, sh_irradiance(), through the same layers
    // straight above; with it the ambient is added to that irradiance. A constant
    // environment sh_constant(A) is the ambient A. Unset: none.
    std::optional<ShEnvironment> environment;
    // Whether Ld_n is added to the light (docs/model.md, Rendering): off for every light after
    // the first when several light the sample (render_rectified_lit()), so Ld counts once.
    bool diffuse_term = true;
};

// What each layer contributes along one ray; the fitter's per-layer quantities (docs/model.md,
// Fitting) are formed from these.
struct LayerTerms {
    glm::vec3 reflected{0.f};       // Ll_n at the layer's view-warped position
    float attenuation = 1.f;        // a_n sampled there
    float view_attenuation = 1.f;   // layer n's transmittance along the view ray (a_n, or
                                    // a_n^(1/cos theta_o) for a slab material)
    float view_transmittance = 1.f; // prod_{m<n} a_m along the view ray (the visibility w_n)
    float light_reaching = 1.f;     // Li_n (incident radiance after shadowing by layers above)
    glm::vec2 position{0.f};        // q_n, the continuous texel position of the lookup
    bool valid = true;              // every lookup of this layer stayed inside the material
};

// Geometry of one direction pair that all pixels share, computed once.
struct RayGeometry {
    DirectionPair dirs;
    glm::vec2 view_shift{0.f};   // t(wo), capped
    glm::vec2 light_shift{0.f};  // t(wi), capped
    // 1 / cos of the capped polar angles, sqrt(1 + |t|^2): the slab exponents (Transmittance).
    float view_exponent = 1.f;
    float light_exponent = 1.f;
    float phase = 1.f;      // the Lambert-sphere phase function P(g), g = angle(wi, wo)
    float shift_gap = 0.f;  // |t(wo) - t(wi)|: the view and light lookups of a layer dh above
                            // the point lit lie dh * shift_gap apart
};

// a^s, a slab's transmittance along a ray whose exponent is s = 1/cos theta (>= 1).
inline float slab_transmittance(float a, float s) { return a > 0.f ? std::pow(a, s) : 0.f; }
// Its derivative d(a^s)/da = s a^(s-1), evaluated at max(a, floor) so that a solve started
// at (or driven to) a = 0 can leave it (the true derivative vanishes there for s > 1).
inline float slab_transmittance_derivative(float a, float s, float floor = 0.f) {
    const float x = std::fmax(a, floor);
    return x > 0.f ? s * std::pow(x, s - 1.f) : (s == 1.f ? 1.f : 0.f);
}
// The normal a view sees (Material::slope_variance s, docs/model.md): the texel's normal N
// with its slope N.xy / N.z moved by `lean` = s t(wo), i.e. N + N.z lean, renormalised.
inline TexelParams visible_normal(const TexelParams& p, glm::vec2 lean) {
    const glm::vec3 n = p.normal();
    glm::vec3 seen{n.x + n.z * lean.x, n.y + n.z * lean.y, n.z};
    seen /= std::sqrt(seen.x * seen.x + seen.y * seen.y + seen.z * seen.z);
    TexelParams out = p;
    out.nx = seen.x;
    out.ny = seen.y;
    return out;
}
// How far the mean slope of the facets a view sees leans towards it, for facet slopes of
// variance s and the view's parallax t = t(wo) (docs/model.md, Visible normals). For Gaussian
// slopes weighted by their projected area it is t s Phi(z) / (Phi(z) + |t| sigma phi(z)),
// z = 1 / (|t| sigma): s t near the normal, saturating at 1.25 sigma where the view grazes
// and only facets facing it are seen. s t / sqrt(1 + 0.64 s |t|^2) has both limits
// (0.64 = 1 / 1.25^2, close to 2 / pi) and stays within 8% of it in between (+7.6% at
// |t| sigma = 2.7), without erf, which GLSL lacks; the Gaussian is itself a model of the
// facets, not a measurement of them.
inline glm::vec2 visible_slope_lean(float s, glm::vec2 t) {
    return (s / std::sqrt(1.f + 0.64f * s * (t.x * t.x + t.y * t.y))) * t;
}
// Ll_n, the radiance a layer reflects: layer_radiance() (the cosine law) with the normal the
// view sees, or with a particle phase (Material::phase_weight w > 0)
// (1 - w) layer_radiance() + w Kd (Li_n + Ld) P(g).
inline glm::vec3 layer_reflected(const Material& m, const TexelParams& p, const RayGeometry& g,
                                 float light) {
    const glm::vec3 surface =
        m.slope_variance > 0.f
            ? layer_radiance(m.brdf, visible_normal(p, visible_slope_lean(m.slope_variance, g.view_shift)),
                             g.dirs.wi, g.dirs.wo, light)
            : layer_radiance(m.brdf, p, g.dirs.wi, g.dirs.wo, light);
    if (!(m.phase_weight > 0.f)) return surface;
    return (1.f - m.phase_weight) * surface + (m.phase_weight * g.phase * (light + p.ld)) * p.kd;
}
// The transmittance along the view ray of a layer whose (bilinearly sampled) attenuation is a.
inline float view_attenuation(const Material& m, const RayGeometry& g, float a) {
    return m.transmittance == Transmittance::Slab ? slab_transmittance(a, g.view_exponent) : a;
}
RayGeometry make_ray_geometry(const DirectionPair& dirs, const EvalOptions& options);

struct RayResult {
    glm::vec3 radiance{0.f};
    bool valid = true;
};

// Which layers' terms a caller of evaluate_ray needs: every layer (layer < 0), or layers
// 0..layer and, when `below`, the layers under it only while the view ray still passes all
// layers between `layer` and them. When the view ray reaches `layer` with a transmittance
// below `min_visibility`, only terms[layer].view_transmittance is written (that transmittance)
// and the layers from `layer` on are not evaluated. A fitter solving one layer reads nothing
// else and drops such rays, and skipping the layers under an opaque point saves their O(n)
// shadow lookups each.
struct TermsNeeded {
    int layer = -1;
    bool below = true;
    float min_visibility = 0.f;
};

// Evaluates the ray that meets the reference plane at continuous position `p`. When `terms`
// is non-empty it must hold layer_count() entries and receives the per-layer breakdown; with
// `needed` set, only the entries it names are written and the result covers those layers only.
RayResult evaluate_ray(const Material& m, const RayGeometry& g, const EvalOptions& options,
                       glm::vec2 p, std::span<LayerTerms> terms = {},
                       const TermsNeeded& needed = {});

// Renders the rectified image of the material for one direction pair (pixel (x, y) is the ray
// through texel position (x, y)), split over rows by `parallel` (empty: on this thread).
// `valid` (optional) receives the mask. The result does not depend on the split.
RgbImage render_rectified(const Material& m, const DirectionPair& dirs, const EvalOptions& options,
                          const ParallelFor& parallel = {}, ValidityMask* valid = nullptr);

// Rows [first_row, end_row) of the same image into `image` (m.width x m.height) and `valid`
// (null, or pixel_count() entries): for callers that schedule rows themselves.
void render_rectified_rows(const Material& m, const RayGeometry& g, const EvalOptions& options,
                           int first_row, int end_row, RgbImage& image,
                           ValidityMask* valid = nullptr);

}  // namespace lvst
