#pragma once
// Layers that contribute (almost) nothing to any render, found after a fit and removed from the
// material. The fitter keeps every layer it is given; where the data holds nothing at a layer's
// height the solve can leave it transparent and black, and such a layer still costs its planes'
// storage and, in a renderer, its lookups (a shell or parallax step, and one shadow lookup for
// every layer below it). `lvst fit` removes them by default for `--layers auto`
// (docs/fitting.md, Choosing the model).
//
// Which layers. Layer e (never the bottom layer: the model needs it opaque, a_N = 0, to end
// every ray, docs/model.md) is empty for eps when over every texel of its extent
//     1 - eps <= a <= 1   and   rho_e = max |Kd| + max Ks * P <= eps,
// the maxima over texels and channels, P the largest value the Lafortune lobe takes on the
// layer (1 for a diffuse material, which has no lobe). The lobe's base C.x o.x i.x + C.y o.y
// i.y + C.z o.z i.z is at most c = max |C| (Cauchy-Schwarz, o and i unit vectors), so for
// exponents k >= 0 the lobe is at most P = max(1, c)^(max k): P = 1 for every fitted material
// (the fitter keeps |C| <= 1, k in [1, 100]); a negative k is unbounded and such a layer with
// Ks > 0 is never empty. Every lookup is a convex (bilinear) combination of the extent's
// texels, clamped or wrapped, so every sampled a, |Kd|, Ks, |C| and k lies within the same
// bounds: the layer's BRDF is at most rho_e along any ray.
//
// The bound. With T_n the view transmittance above layer n, Lo = sum_n Ll_n T_n (docs/model.md,
// Rendering). Removing a set E of k empty layers
// - drops their own terms: Ll_e T_e <= rho_e (Li + Ld_e + ambient), since N.wi <= 1, the
//   particle phase P(g) <= 1, T_e <= 1 and the ambient term is Kd ambient times a product <= 1
//   (Ld_e the layer's largest |Ld|, ambient EvalOptions::ambient);
// - takes the removed layers' factors out of every other layer's view transmittance T_n and
//   light Li_n (and ambient product): each factor lies in [(1 - eps)^s, 1], s = 1 for
//   Transmittance::Discrete, s = 1/cos(theta) <= 1/cos(theta_cap) for Slab (11.5 at the 85
//   degree cap); a correlated shadow's a + rho (1 - a) lies between a and 1. For non-negative
//   Kd, Ks and Ld (every fitted material) each other term Ll_n T_n is therefore the term
//   without the layers, Ll'_n T'_n, times a factor in [(1 - eps)^(k (s_o + s_i)), 1].
// So, for every pixel and direction pair, Lo' being the render without the layers:
//     |Lo - Lo'| <= sum_e rho_e (Li + Ld_e + ambient) + (1 - prod_e amin_e^(s_o + s_i)) Lo'
//                <= k eps (Li + max Ld + ambient) + 2 k eps Lo'        (discrete: s = 1).
// For a BTF sample (Li = 1, no ambient) of a fitted material (Ld in [0, 1]) each removed layer
// changes the radiance by at most 2 eps plus 2 eps of the value. A pixel's validity can only
// improve: the removed layers' lookups no longer take part in it.
//
// The default eps = 1/1024: per removed layer 2 eps = 1/512 absolute lies below half a code of
// a linear 8-bit image (0.5/255 = 1/510), and 2 eps relative below half a code of an sRGB one
// (0.45% at the top code, more below); eps is two half-float steps below 1 (2^-11), so a
// transparent texel rounded for storage still counts. In sRGB the absolute part exceeds half a
// code below linear 0.24 (code 135) and reaches 6 codes at black: a worst case (Kd = eps over the
// whole layer and Ld = 1), which is why the explanation states the bound of the layers actually
// removed (0 for a = 1 and black exactly). Measured: fits stop short of empty (upper layers of
// a model render that were exactly empty came out at a >= 0.983 and reflectance 0.004-0.007),
// so at this eps nothing was removed from any fit measured (docs/fitting.md, Choosing the
// model); `lvst fit --empty-layer-epsilon` trades a larger stated bound for removal.
#include <string>
#include <vector>

#include <lvst/runtime/material.hpp>

namespace lvst::fit {

inline constexpr float kEmptyLayerEpsilon = 1.f / 1024.f;

struct EmptyLayerOptions {
    float epsilon = kEmptyLayerEpsilon;  // in (0, 0.5]
    // The cap of the parallax (EvalOptions::theta_cap_deg): a slab's exponent 1/cos theta is
    // at most 1/cos of it.
    float theta_cap_deg = 85.f;
};

// How close one layer comes to empty.
struct LayerEmptiness {
    float min_attenuation = 1.f;  // smallest a over the extent
    float max_attenuation = 1.f;  // largest a
    float reflectance = 0.f;      // rho: max |Kd| + max Ks * lobe peak (infinity: unbounded lobe)
    float max_ld = 0.f;           // largest |Ld|
    bool bottom = false;          // the bottom layer: never empty
    bool empty = false;           // not the bottom, 1 - eps <= a <= 1 and rho <= eps
};

// Measures layer `index` (0 = the top layer) of `m`. Throws std::out_of_range for a bad index.
LayerEmptiness measure_layer_emptiness(const Material& m, int index,
                                       const EmptyLayerOptions& options = {});

// The bound of the header for a set of removed layers, at Li = 1 and no ambient (a BTF sample):
// |Lo - Lo'| <= absolute + relative * Lo'. With light Li and ambient A the absolute part is
// sum_e rho_e (Li + Ld_e + A) instead (light_share * (Li + A) + ld_share).
struct EmptyLayerBound {
    double light_share = 0.0;  // sum_e rho_e: the share of Li (and of the ambient) reflected
    double ld_share = 0.0;     // sum_e rho_e Ld_e
    double absolute = 0.0;     // light_share + ld_share (Li = 1, no ambient)
    double relative = 0.0;     // 1 - prod_e amin_e^(s_o + s_i)
};

struct EmptyLayerRemoval {
    std::vector<int> removed;    // indices into the material's layers before removal, ascending
    std::vector<float> heights;  // their heights
    int layers_before = 0;
    float epsilon = kEmptyLayerEpsilon;
    EmptyLayerBound bound;
    // One line for the progress notes, empty when nothing was removed:
    // "removed 2 empty layers (n = 3, 5 of 8 from the top, at heights 4.20, 2.10): each within
    // 1/1024 of transparent and black (...), so a render at unit light changes by at most
    // 0.0012 + 0.15% of its value; 6 layers kept" (the bound's figures rounded up).
    std::string explanation;
};

// The empty layers of `m`, ascending (never the bottom layer).
std::vector<int> find_empty_layers(const Material& m, const EmptyLayerOptions& options = {});

// Removes the empty layers from `m`. The result keeps every invariant of material_problem()
// when `m` does: the remaining heights still strictly decrease, every extent and plane is the
// layer's own, the bottom layer stays, and surface_height (absolute) and every per-material
// field are unchanged. Throws InputError for an epsilon outside (0, 0.5].
EmptyLayerRemoval remove_empty_layers(Material& m, const EmptyLayerOptions& options = {});

}  // namespace lvst::fit
