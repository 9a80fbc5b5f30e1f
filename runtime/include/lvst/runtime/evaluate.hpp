#pragma once
// THE evaluation of the LVST model (docs/model.md). Every other part of the toolkit (the fitter's
// forward model, render-btf, the CPU reference renderer, the GLSL tests) calls this, so there
// is one definition of parallax, sampling, shadowing, BRDF and compositing.
//
// For a rectified pixel p and directions (wi, wo):
//   layer n is seen at q_n = p + h_n t(wo)                      (docs/model.md, Parallax)
//   light reaching it  Li_n = Li * prod_{m<n} a_m(q_n + (h_m - h_n) t(wi))  (shadows)
//   Ll_n = f_n(wi, wo) (Li_n + Ld_n) max(0, N_n . wi)  [+ Kd_n ambient prod_{m<n} a_m(q_n)]
//   Lo   = sum_n Ll_n(q_n) prod_{m<n} a_m(q_m)
#include <cstddef>
#include <span>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/runtime/direction.hpp>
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
};

// What each layer contributes along one ray; the fitter's per-layer quantities (docs/model.md,
// Fitting) are formed from these.
struct LayerTerms {
    glm::vec3 reflected{0.f};       // Ll_n at the layer's view-warped position
    float attenuation = 1.f;        // a_n sampled there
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
};
RayGeometry make_ray_geometry(const DirectionPair& dirs, const EvalOptions& options);

struct RayResult {
    glm::vec3 radiance{0.f};
    bool valid = true;
};

// Evaluates the ray that meets the reference plane at continuous position `p`. When `terms`
// is non-empty it must hold layer_count() entries and receives the per-layer breakdown.
RayResult evaluate_ray(const Material& m, const RayGeometry& g, const EvalOptions& options,
                       glm::vec2 p, std::span<LayerTerms> terms = {});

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
