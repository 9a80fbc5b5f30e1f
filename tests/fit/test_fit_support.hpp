#pragma once
// Small known materials and their model renders, shared by the fitter's tests: the cleanest
// solver test is to fit a BTF made by the model itself and recover the parameters.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/sampling.hpp>

namespace lvst::fit::test {
using namespace lvst::btf;

// A smooth periodic noise in [0, 1] on a width x height torus (sum of a few random sinusoids
// with integer frequencies, so a tileable material stays seamless).
inline std::vector<float> periodic_noise(int w, int h, std::uint64_t seed, int terms = 4) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> v(static_cast<std::size_t>(w) * h, 0.f);
    for (int i = 0; i < terms; ++i) {
        const int fx = 1 + static_cast<int>(u(rng) * 3.f), fy = static_cast<int>(u(rng) * 3.f);
        const float ph = u(rng) * 6.2831853f, amp = 0.5f + u(rng);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                v[static_cast<std::size_t>(y) * w + x] +=
                    amp *
                    std::sin(6.2831853f * (float(fx * x) / float(w) + float(fy * y) / float(h)) +
                             ph);
    }
    float lo = v[0], hi = v[0];
    for (float x : v) lo = std::fmin(lo, x), hi = std::fmax(hi, x);
    for (float& x : v) x = (x - lo) / (hi - lo);
    return v;
}

// A tileable material with `heights.size()` layers: the upper layers are opaque blobs (a ~ 0,
// coloured) over transparent gaps (a ~ 1, black), the bottom layer a coloured texture; normals
// tilt gently. Lafortune layers get a moderate lobe.
inline Material known_material(int size, std::vector<float> heights, BrdfModel brdf,
                               std::uint64_t seed) {
    Material m = Material::create(size, size, brdf, heights, true);
    const std::size_t texels = m.texel_count();
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& layer = m.layers[n];
        const bool bottom = n == m.layer_count() - 1;
        const auto cover = periodic_noise(size, size, seed * 31 + n * 7 + 1);
        const auto r = periodic_noise(size, size, seed * 31 + n * 7 + 2);
        const auto g = periodic_noise(size, size, seed * 31 + n * 7 + 3);
        const auto nx = periodic_noise(size, size, seed * 31 + n * 7 + 4);
        const auto ny = periodic_noise(size, size, seed * 31 + n * 7 + 5);
        for (std::size_t t = 0; t < texels; ++t) {
            TexelParams p = texel_params(layer, brdf, t);
            float a = 0.f;
            if (!bottom) {
                // A soft step: mostly 0 or 1, with a short ramp between.
                const float s = std::clamp((cover[t] - 0.45f) * 6.f + 0.5f, 0.f, 1.f);
                a = s;
            }
            const float presence = 1.f - a;
            p.a = a;
            p.kd = glm::vec3{0.15f + 0.6f * r[t], 0.15f + 0.6f * g[t], 0.25f + 0.4f * r[t] * g[t]} *
                   (bottom ? 1.f : presence);
            p.nx = 0.3f * (nx[t] - 0.5f);
            p.ny = 0.3f * (ny[t] - 0.5f);
            p.ld = 0.f;
            if (brdf == BrdfModel::Lafortune) {
                p.ks = glm::vec3{0.15f + 0.1f * g[t]} * (bottom ? 1.f : presence);
                p.cx = -1.f;
                p.cy = -1.f;
                p.cz = 1.f;
                p.k = 3.f + 4.f * r[t];
            }
            set_texel_params(layer, brdf, t, p);
        }
    }
    return m;
}

// Light x view pairs from the UBO2003 directions (every `stride`-th of each).
inline std::vector<DirectionPair> ubo_pairs(int light_stride, int view_stride) {
    const auto dirs = ubo2003_directions();
    std::vector<DirectionPair> pairs;
    for (std::size_t v = 0; v < dirs.size(); v += static_cast<std::size_t>(view_stride))
        for (std::size_t l = 0; l < dirs.size(); l += static_cast<std::size_t>(light_stride))
            pairs.push_back(DirectionPair::from_degrees(dirs[l].first, dirs[l].second,
                                                        dirs[v].first, dirs[v].second));
    return pairs;
}

// Renders `m` for every pair with the runtime's model (shadows on) into a sample source.
inline SampleSource render_source(const Material& m, const std::vector<DirectionPair>& pairs) {
    std::vector<RgbImage> images;
    images.reserve(pairs.size());
    for (const DirectionPair& d : pairs) images.push_back(render_rectified(m, d, EvalOptions{}));
    return make_sample_source(std::move(images), pairs, m.tileable, {}, "model render");
}

}  // namespace lvst::fit::test
