// Eq. 14: the diffuse radiance term Ld_n of a layer from the shadowed samples (Li_n < Li) only
// (fitter_state.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <glm/vec3.hpp>

#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "fitter_state.hpp"

namespace lvst::fit::detail {

void Fitter::solve_diffuse_radiance(int n) {
    Layer& layer = m_.layers[n];
    const std::size_t texels = layer.texel_count();
    std::vector<std::array<double, 2>> normal(texels, {0, 0});
    const EvalOptions eval = eval_options(options_, true);
    constexpr float kShadowed = 1.f - 1e-4f;  // Li_n below this counts as shadowed
    const auto ld_now = layer.plane(Channel::Ld);
    for_each_valid_sample(n, eval, options_.tuning.attenuation_samples,
                          [&](std::size_t t, const LayerContext& c, const RayGeometry& g) {
        if (!(c.light < kShadowed)) return;
        auto& ne = normal[t];
        // f N.wi, from the runtime's model with unit light and no Ld.
        TexelParams p = c.at_lookup;
        const double ld_rest = double(p.ld) - double(c.own_weight) * ld_now[t];
        p.ld = 0.f;
        const float a_view = view_attenuation(m_, g, c.at_lookup.a);
        const glm::vec3 fcos = layer_reflected(m_, p, g, 1.f);
        for (int ch = 0; ch < 3; ++ch) {
            const double u = double(c.visibility) * c.own_weight * fcos[ch];
            const double y = double(c.measured[ch]) - c.above[ch] -
                             double(c.visibility) *
                                 (fcos[ch] * (c.light + ld_rest) + a_view * c.below[ch]);
            ne[0] += u * u;
            ne[1] += u * y;
        }
    });
    std::vector<float> solved(texels);
    for (std::size_t t = 0; t < texels; ++t) {
        const double uu = normal[t][0], uy = normal[t][1];
        const double v = uu > 1e-12 ? uy / uu : 0.0;
        solved[t] = static_cast<float>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0));
    }
    std::copy(solved.begin(), solved.end(), ld_now.begin());
}

}  // namespace lvst::fit::detail
