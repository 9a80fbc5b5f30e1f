#pragma once
// Internal to lvst::fit (the fitter's solves): what one sample says about one texel of the layer being
// solved, from the current model of the other layers.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/sampling.hpp>

namespace lvst::fit::detail {

// What one sample says about texel q of layer n, from the current model (docs/model.md,
// Fitting):
//   measured   Lo at the pixel p whose ray meets layer n nearest to the texel
//   above      sum_{m<n} Ll_m prod_{j<m} a_j    (contributions of the layers above)
//   T          prod_{m<n} a_m                   (visibility of layer n, Eq. 7)
//   below      Lo_{n+1} = sum_{m>n} Ll_m prod_{n<j<m} a_j   (Eq. 9)
//   light      Li_n (Eq. 10; = Li without shadows)
//   at_lookup  layer n's parameters where the ray meets it (bilinear, current planes)
//   own_weight the bilinear weight texel q has in that lookup (1 when it lands on q exactly)
struct LayerContext {
    glm::vec3 measured{0.f}, above{0.f}, below{0.f};
    float visibility = 1.f;
    float light = 1.f;
    float own_weight = 1.f;
    TexelParams at_lookup;
};

class ContextBuilder {
public:
    ContextBuilder(const Material& m, const btf::SampleSource& source, int layer,
                   const EvalOptions& eval)
        : m_(m), source_(source), layer_(layer), eval_(eval), terms_(m.layers.size()) {}

    // A capture window's layers hold many more texels than any one sample sees (each sample
    // sees exactly the window's worth of each layer), so most (texel, sample) pairs of a block
    // fall outside the sample's image. In a non-tileable set the pixel of texel q is
    // q - round(h_n t(wo)): these per-sample offsets, computed once per block, reject such
    // pairs with two integer compares before any other work.
    struct BlockOffsets {
        bool active = false;
        std::vector<glm::ivec2> shift;  // per sample of the block
    };
    BlockOffsets block_offsets(const std::vector<RayGeometry>& geometry) const {
        BlockOffsets o;
        o.active = !source_.tileable;
        if (!o.active) return o;
        const float h = m_.layers[layer_].height;
        for (const RayGeometry& g : geometry) {
            const glm::vec2 s = h * g.view_shift;
            o.shift.push_back(
                {static_cast<int>(std::lround(s.x)), static_cast<int>(std::lround(s.y))});
        }
        return o;
    }
    glm::ivec2 texel_position(std::size_t texel) const {
        const TexelRect& e = m_.layers[layer_].extent;
        return {e.x + static_cast<int>(texel % static_cast<std::size_t>(e.width)),
                e.y + static_cast<int>(texel / static_cast<std::size_t>(e.width))};
    }
    // False when sample s of the block certainly does not see the texel at q (true: it may).
    bool may_see(const BlockOffsets& o, glm::ivec2 q, std::size_t s) const {
        if (!o.active) return true;
        const int px = q.x - o.shift[s].x, py = q.y - o.shift[s].y;
        return static_cast<unsigned>(px) < static_cast<unsigned>(source_.width) &&
               static_cast<unsigned>(py) < static_cast<unsigned>(source_.height);
    }

    // False when the sample cannot be used for this texel: a pixel outside a non-tileable
    // set, a masked pixel, or a visibility below `min_visibility` (never divided by: such
    // samples simply carry no weight). `need_below`: the layers below matter (a_n > 0).
    bool build(std::size_t texel, std::size_t sample, const RayGeometry& g, const float* image,
               bool need_below, float min_visibility, LayerContext& c) {
        const int n = layer_;
        const int w = source_.width, h = source_.height;
        // The texel's position in window coordinates (its layer may hold texels beyond it).
        const TexelRect& extent = m_.layers[n].extent;
        const int qx = extent.x + static_cast<int>(texel % static_cast<std::size_t>(extent.width));
        const int qy = extent.y + static_cast<int>(texel / static_cast<std::size_t>(extent.width));
        const glm::vec2 q{static_cast<float>(qx), static_cast<float>(qy)};
        const glm::vec2 shift = m_.layers[n].height * g.view_shift;
        // The whole pixel grid moves by the same rounded shift, so every texel is paired with
        // the pixel whose ray meets layer n nearest to it (own weight >= 1/4, and the largest
        // of the lookup's four).
        int px = qx - static_cast<int>(std::lround(shift.x));
        int py = qy - static_cast<int>(std::lround(shift.y));
        if (source_.tileable) {
            px = wrap_index(px, w);
            py = wrap_index(py, h);
        } else if (px < 0 || py < 0 || px >= w || py >= h) {
            return false;
        }
        const std::size_t i = static_cast<std::size_t>(py) * w + px;
        if (!source_.masks.empty() && !source_.masks[sample][i]) return false;
        c.measured = {image[i * 3], image[i * 3 + 1], image[i * 3 + 2]};
        const glm::vec2 p{static_cast<float>(px), static_cast<float>(py)};

        // Only layer n, those above it and, when they matter, those below it down to where
        // the view ray stops: the sums below read nothing else.
        // A ray that reaches layer n with a visibility below min_visibility is dropped before
        // the layers from n on are evaluated.
        evaluate_ray(m_, g, eval_, p, terms_, TermsNeeded{n, need_below, min_visibility});
        c.visibility = terms_[n].view_transmittance;
        if (c.visibility < min_visibility) return false;
        c.above = glm::vec3{0.f};
        for (int j = 0; j < n; ++j) {
            const LayerTerms& t = terms_[j];
            if (t.view_transmittance > 0.f) {
                if (!t.valid) return false;
                c.above += t.reflected * t.view_transmittance;
            }
        }
        c.light = terms_[n].light_reaching;
        // Where the ray meets layer n, and texel q's share of that bilinear lookup.
        const glm::vec2 at = terms_[n].position;
        glm::vec2 d = at - q;
        if (m_.tileable) {
            d.x -= float(m_.width) * std::round(d.x / float(m_.width));
            d.y -= float(m_.height) * std::round(d.y / float(m_.height));
        }
        c.own_weight =
            (1.f - std::fmin(1.f, std::abs(d.x))) * (1.f - std::fmin(1.f, std::abs(d.y)));
        if (c.own_weight <= 0.f) return false;
        c.at_lookup =
            sample_layer(m_.layers[n], m_.brdf, bilinear_footprint(extent, m_.tileable, at));
        c.below = glm::vec3{0.f};
        if (need_below) {
            float through = 1.f;  // prod_{n<j<m} a_j
            for (int j = n + 1; j < m_.layer_count() && through > 0.f; ++j) {
                const LayerTerms& t = terms_[j];
                if (!t.valid) return false;
                c.below += t.reflected * through;
                through *= t.view_attenuation;
            }
        }
        return true;
    }

private:
    const Material& m_;
    const btf::SampleSource& source_;
    int layer_;
    EvalOptions eval_;
    std::vector<LayerTerms> terms_;
};

}  // namespace lvst::fit::detail
