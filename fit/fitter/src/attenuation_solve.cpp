// Eq. 13: a layer's attenuation from the radiance it reflects and what the layers below send
// (fitter_state.hpp), for the discrete reading (two unknowns, linear) and the slab (a grid over
// a, then a parabola).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <glm/vec3.hpp>

#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "fitter_state.hpp"

namespace lvst::fit::detail {

namespace {

constexpr int kSlabGrid = 33;  // candidate a of the slab's Eq. 13 (spacing 1/32, then a parabola)
constexpr int kSlabStride = 3 + 2 * kSlabGrid;  // accumulated sums per texel (see below)

// The slab's a for one texel from its sums `e` (uu, vv, yy, then sum u r_k and sum r_k^2 for
// every candidate k): the candidate of least reduced error, refined by a parabola through its
// neighbours; `current` where no sample saw the texel or the refinement is not finite.
float slab_minimum(const double* e, float current) {
    constexpr int K = kSlabGrid;
    if (!(e[0] > 0.0)) return current;
    // The same ridge as the discrete Eq. 13: towards alpha1 = 1 and the current a.
    const double ridge = 1e-3 * (e[0] + e[1]) + 1e-12;
    std::array<double, K> j{};
    int best = 0;
    for (int k = 0; k < K; ++k) {
        const double sur = e[3 + 2 * k] + ridge;
        const double a = double(k) / double(K - 1);
        j[k] = e[2] + e[4 + 2 * k] + ridge - sur * sur / (e[0] + ridge) +
               ridge * (a - current) * (a - current);
        if (j[k] < j[best]) best = k;
    }
    double a = double(best) / double(K - 1);
    if (best > 0 && best < K - 1) {
        const double curv = j[best - 1] - 2.0 * j[best] + j[best + 1];
        if (curv > 0.0)
            a += std::clamp(0.5 * (j[best - 1] - j[best + 1]) / curv, -0.5, 0.5) / double(K - 1);
    }
    if (!std::isfinite(a)) a = current;
    return static_cast<float>(std::clamp(a, 0.0, 1.0));
}

}  // namespace

// ---- Eq. 13: a_n from min over (alpha1, alpha2) of sum [alpha1 Ll + alpha2 Lo_n+1 - Lo_n]^2
double Fitter::solve_attenuation(int n, bool shadows) {
    if (m_.transmittance == Transmittance::Slab) return solve_attenuation_slab(n, shadows);
    Layer& layer = m_.layers[n];
    const std::size_t texels = layer.texel_count();
    // Per texel normal equations of the 2-unknown problem (in observed units, i.e. every
    // term multiplied by the visibility T). Where the lookup spans several texels, the
    // neighbours' current attenuation makes up the rest of a at the lookup.
    std::vector<std::array<double, 5>> normal(texels, {0, 0, 0, 0, 0});
    const EvalOptions eval = eval_options(options_, shadows);
    const auto a_now = layer.plane(Channel::A);
    for_each_valid_sample(n, eval, options_.tuning.attenuation_samples,
                          [&](std::size_t t, const LayerContext& c, const RayGeometry& g) {
        auto& ne = normal[t];
        const glm::vec3 ll = layer_reflected(m_, c.at_lookup, g, c.light);
        const double rest = double(c.at_lookup.a) - double(c.own_weight) * a_now[t];
        for (int ch = 0; ch < 3; ++ch) {
            const double u = double(c.visibility) * ll[ch];
            const double v = double(c.visibility) * c.own_weight * c.below[ch];
            const double y = double(c.measured[ch]) - c.above[ch] -
                             double(c.visibility) * rest * c.below[ch];
            ne[0] += u * u;
            ne[1] += u * v;
            ne[2] += v * v;
            ne[3] += u * y;
            ne[4] += v * y;
        }
    });
    std::vector<float> solved(texels);
    double sum = 0.0;
    for (std::size_t t = 0; t < texels; ++t) {
        const auto& ne = normal[t];
        // Flat, featureless texels make Ll and Lo_n+1 (nearly) collinear and a_n ambiguous
        // (the paper's Sec. 4.3): a small ridge pulls (alpha1, alpha2) towards (1, a_now),
        // i.e. keeps the current estimate, whenever the data cannot tell them apart.
        const double ridge = 1e-3 * (ne[0] + ne[2]) + 1e-12;
        const double a11 = ne[0] + ridge, a12 = ne[1], a22 = ne[2] + ridge;
        const double b1 = ne[3] + ridge * 1.0, b2 = ne[4] + ridge * a_now[t];
        const double det = a11 * a22 - a12 * a12;
        double alpha2 = det > 0.0 ? (a11 * b2 - a12 * b1) / det : a_now[t];
        if (!std::isfinite(alpha2)) alpha2 = a_now[t];
        solved[t] = static_cast<float>(std::clamp(alpha2, 0.0, 1.0));
        sum += solved[t];
    }
    std::copy(solved.begin(), solved.end(), a_now.begin());
    return sum / double(std::max<std::size_t>(texels, 1));
}

// ---- Eq. 13 for a slab: the layer's share of the residual is alpha1 Ll + a^s Lo_n+1 with
// s = 1/cos theta_o varying per sample, so the problem is nonlinear in a. For fixed a the
// best alpha1 is closed form, so the reduced objective J(a) is evaluated on a grid of
// candidate a, all accumulated in one pass over the samples (the same samples the discrete
// Eq. 13 uses), and the minimum refined by a parabola through its neighbours.
double Fitter::solve_attenuation_slab(int n, bool shadows) {
    constexpr int K = kSlabGrid;
    Layer& layer = m_.layers[n];
    const std::size_t texels = layer.texel_count();
    // Per texel: uu, vv (the ridge's scale), then for every candidate k:
    // sum u r_k and sum r_k^2, with r_k = y - a_k^s v, u = T Ll, v = T Lo_n+1.
    constexpr int stride = kSlabStride;
    std::vector<double> acc(texels * stride, 0.0);
    const EvalOptions eval = eval_options(options_, shadows);
    const auto a_now = layer.plane(Channel::A);
    for_each_valid_sample(n, eval, options_.tuning.attenuation_samples,
                          [&](std::size_t t, const LayerContext& c, const RayGeometry& g) {
        double* e = acc.data() + t * stride;
        const glm::vec3 ll = layer_reflected(m_, c.at_lookup, g, c.light);
        const double rest = double(c.at_lookup.a) - double(c.own_weight) * a_now[t];
        double uu = 0, uv = 0, vv = 0, uy = 0, vy = 0, yy = 0;
        for (int ch = 0; ch < 3; ++ch) {
            const double u = double(c.visibility) * ll[ch];
            const double v = double(c.visibility) * c.below[ch];
            const double y = double(c.measured[ch]) - c.above[ch];
            uu += u * u;
            uv += u * v;
            vv += v * v;
            uy += u * y;
            vy += v * y;
            yy += y * y;
        }
        e[0] += uu;
        e[1] += vv * double(c.own_weight) * double(c.own_weight);
        e[2] += yy;
        for (int k = 0; k < K; ++k) {
            const double a = rest + double(c.own_weight) * (double(k) / double(K - 1));
            const double pw = slab_transmittance(float(std::max(a, 0.0)), g.view_exponent);
            e[3 + 2 * k] += uy - pw * uv;
            e[4 + 2 * k] += pw * (pw * vv - 2.0 * vy);
        }
    });
    std::vector<float> solved(texels);
    double sum = 0.0;
    for (std::size_t t = 0; t < texels; ++t) {
        solved[t] = slab_minimum(acc.data() + t * stride, a_now[t]);
        sum += solved[t];
    }
    std::copy(solved.begin(), solved.end(), a_now.begin());
    return sum / double(std::max<std::size_t>(texels, 1));
}

}  // namespace lvst::fit::detail
