#pragma once
// Internal to lvst::fit (fitter.cpp): what one sample says about one texel of the layer being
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
//   measured   Lo at the rectified pixel p the texel is looked at from (see FitLookup)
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
                   const EvalOptions& eval, FitLookup lookup)
        : m_(m),
          source_(source),
          layer_(layer),
          eval_(eval),
          lookup_(lookup),
          terms_(m.layers.size()) {}

    // A capture window's layers hold many more texels than any one sample sees (each sample
    // sees exactly the window's worth of each layer), so most (texel, sample) pairs of a block
    // fall outside the sample's image. With the nearest-pixel pairing of a non-tileable set the
    // pixel of texel q is q - round(h_n t(wo)): these per-sample offsets, computed once per
    // block, reject such pairs with two integer compares before any other work.
    struct BlockOffsets {
        bool active = false;
        std::vector<glm::ivec2> shift;  // per sample of the block
    };
    BlockOffsets block_offsets(const std::vector<RayGeometry>& geometry) const {
        BlockOffsets o;
        o.active = lookup_ == FitLookup::NearestPixel && !source_.tileable;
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

    // False when the sample cannot be used for this texel: a footprint outside a non-tileable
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
        glm::vec2 p;
        if (lookup_ == FitLookup::NearestPixel) {
            // The whole pixel grid moves by the same rounded shift, so every texel is paired
            // with the pixel whose ray meets layer n nearest to it (own weight >= 1/4, and
            // the largest of the lookup's four).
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
            p = {static_cast<float>(px), static_cast<float>(py)};
        } else {
            p = q - shift;
            const BilinearFootprint f = bilinear_footprint(w, h, source_.tileable, p);
            if (!f.valid) return false;
            if (!source_.masks.empty()) {
                const ValidityMask& mask = source_.masks[sample];
                const bool x1 = f.fx > 0.f, y1 = f.fy > 0.f;  // the +1 neighbours carry weight
                if (!mask[f.i00] || (x1 && !mask[f.i10]) || (y1 && !mask[f.i01]) ||
                    (x1 && y1 && !mask[f.i11]))
                    return false;
            }
            c.measured = lookup_ == FitLookup::CatmullRom ? sample_catmull_rom(image, p)
                                                          : sample_bilinear(image, f);
        }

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
    // The same nested lerps as the runtime's sample_plane(), on interleaved RGB.
    static glm::vec3 sample_bilinear(const float* image, const BilinearFootprint& f) {
        glm::vec3 v;
        for (int ch = 0; ch < 3; ++ch) {
            const float v00 = image[f.i00 * 3 + ch], v10 = image[f.i10 * 3 + ch];
            const float v01 = image[f.i01 * 3 + ch], v11 = image[f.i11 * 3 + ch];
            const float top = v00 + f.fx * (v10 - v00);
            const float bottom = v01 + f.fx * (v11 - v01);
            v[ch] = top + f.fy * (bottom - top);
        }
        return v;
    }

    // Catmull-Rom (cubic convolution, a = -1/2) reconstruction of the measured image at p.
    // Each pixel of a sample is itself a ray through the (bilinearly sampled) layers, so a
    // bilinear lookup of the image between pixels blurs by up to a [1/4 1/2 1/4] tent at half
    // pixel shifts; the cubic keeps the fitted texture sharp. Taps beyond a non-tileable
    // border are clamped (the footprint's validity is decided by the inner 2x2, as in
    // docs/model.md, Sampling).
    glm::vec3 sample_catmull_rom(const float* image, glm::vec2 p) const {
        const int w = source_.width, h = source_.height;
        const float fx0 = std::floor(p.x), fy0 = std::floor(p.y);
        const float tx = p.x - fx0, ty = p.y - fy0;
        auto weights = [](float t, float out[4]) {
            const float t2 = t * t, t3 = t2 * t;
            out[0] = 0.5f * (-t3 + 2.f * t2 - t);
            out[1] = 0.5f * (3.f * t3 - 5.f * t2 + 2.f);
            out[2] = 0.5f * (-3.f * t3 + 4.f * t2 + t);
            out[3] = 0.5f * (t3 - t2);
        };
        float wx[4], wy[4];
        weights(tx, wx);
        weights(ty, wy);
        int xs[4], ys[4];
        for (int i = 0; i < 4; ++i) {
            const int x = static_cast<int>(fx0) - 1 + i, y = static_cast<int>(fy0) - 1 + i;
            xs[i] = source_.tileable ? wrap_index(x, w) : std::clamp(x, 0, w - 1);
            ys[i] = source_.tileable ? wrap_index(y, h) : std::clamp(y, 0, h - 1);
        }
        glm::vec3 v{0.f};
        for (int j = 0; j < 4; ++j) {
            glm::vec3 row{0.f};
            const std::size_t base = static_cast<std::size_t>(ys[j]) * w;
            for (int i = 0; i < 4; ++i) {
                const float* px = image + (base + xs[i]) * 3;
                row += wx[i] * glm::vec3{px[0], px[1], px[2]};
            }
            v += wy[j] * row;
        }
        return v;
    }

    const Material& m_;
    const btf::SampleSource& source_;
    int layer_;
    EvalOptions eval_;
    FitLookup lookup_;
    std::vector<LayerTerms> terms_;
};

}  // namespace lvst::fit::detail
