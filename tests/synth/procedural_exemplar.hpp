#pragma once
// Procedural multi-layer exemplars for the synthesis tests and benchmark: structure that a
// synthesizer can break (fibres, discs, bricks), on every layer, in every channel, and either
// periodic over the exemplar (tileable) or not.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include <lvst/runtime/material.hpp>

namespace lvst::synth::testing {

struct ExemplarSpec {
    int width = 32;
    int height = 32;
    int layers = 3;
    bool tileable = false;
    BrdfModel brdf = BrdfModel::Lafortune;
    std::uint32_t seed = 7;
};

// A smooth random field: a sum of cosines. With `periodic`, every frequency is a whole number of
// cycles over the exemplar, so the field wraps; otherwise frequencies are deliberately not.
class CosineField {
public:
    CosineField(int w, int h, bool periodic, std::mt19937& rng, int terms = 6) : w_(w), h_(h) {
        std::uniform_real_distribution<float> u(0.f, 1.f);
        for (int i = 0; i < terms; ++i) {
            float fx = 1.f + std::floor(u(rng) * 4.f), fy = std::floor(u(rng) * 4.f);
            if (!periodic) fx += 0.37f + 0.3f * u(rng), fy += 0.29f + 0.3f * u(rng);
            terms_.push_back({fx, fy, u(rng) * 6.2831853f, 1.f / (1.f + float(i))});
        }
    }
    float operator()(float x, float y) const {
        float s = 0.f, n = 0.f;
        for (const auto& t : terms_) {
            s += t.amp * std::cos(6.2831853f * (t.fx * x / float(w_) + t.fy * y / float(h_)) + t.phase);
            n += t.amp;
        }
        return s / n;  // in [-1, 1]
    }

private:
    struct Term {
        float fx, fy, phase, amp;
    };
    int w_, h_;
    std::vector<Term> terms_;
};

inline Material make_exemplar(const ExemplarSpec& spec) {
    std::mt19937 rng(spec.seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> heights;
    for (int l = 0; l < spec.layers; ++l)
        heights.push_back(2.f - 4.f * float(l) / float(std::max(1, spec.layers - 1)));
    Material m = Material::create(spec.width, spec.height, spec.brdf, heights, spec.tileable);
    const int w = spec.width, h = spec.height;
    // Toroidal or plain distance, so that discs wrap exactly when the exemplar tiles.
    auto delta = [&](float a, float b, int n) {
        float d = std::abs(a - b);
        return spec.tileable ? std::min(d, float(n) - d) : d;
    };
    for (int l = 0; l < spec.layers; ++l) {
        Layer& layer = m.layers[static_cast<std::size_t>(l)];
        const bool bottom = l == spec.layers - 1;
        CosineField f1(w, h, spec.tileable, rng), f2(w, h, spec.tileable, rng);
        const int kind = bottom ? 3 : l % 3;  // 0 fibres, 1 discs, 2 smooth cloud, 3 bricks
        struct Disc {
            float x, y, r, c;
        };
        std::vector<Disc> discs;
        for (int i = 0; i < w * h / 90; ++i)
            discs.push_back({u(rng) * float(w), u(rng) * float(h), 2.f + 3.f * u(rng), u(rng)});
        const float tint[3] = {0.4f + 0.5f * u(rng), 0.4f + 0.5f * u(rng), 0.4f + 0.5f * u(rng)};
        // Fibre frequency: whole cycles over the exemplar when it tiles.
        const float cycles = spec.tileable ? 4.f : 4.43f;
        std::vector<float> pattern_plane(m.texel_count());
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t t = static_cast<std::size_t>(y) * w + x;
                const float n1 = f1(float(x), float(y)), n2 = f2(float(x), float(y));
                float pattern = 0.f, shade = 0.5f + 0.5f * n2;
                if (kind == 0) {
                    const float phase = 6.2831853f * cycles * float(y) / float(h) + 2.5f * n1;
                    pattern = std::clamp(0.5f + 1.5f * std::sin(phase), 0.f, 1.f);
                } else if (kind == 1) {
                    for (const Disc& d : discs) {
                        const float dx = delta(float(x), d.x, w), dy = delta(float(y), d.y, h);
                        const float r = std::sqrt(dx * dx + dy * dy);
                        if (r < d.r) {
                            pattern = std::max(pattern, std::clamp((d.r - r) * 1.5f, 0.f, 1.f));
                            shade = d.c;
                        }
                    }
                } else if (kind == 2) {
                    pattern = std::clamp(0.5f + 0.8f * n1, 0.f, 1.f);
                } else {
                    // Brick sizes deliberately unrelated to typical patch steps.
                    const int bw = std::max(4, w * 2 / 9), bh = std::max(2, h / 9);
                    const int row = y / bh, col = (x + (row % 2) * bw / 2) / bw;
                    const bool mortar = y % bh == 0 || (x + (row % 2) * bw / 2) % bw == 0;
                    pattern = mortar ? 0.f : 1.f;
                    shade = 0.5f + 0.4f * std::sin(float(col * 7 + row * 13));
                    shade = std::clamp(shade + 0.15f * n2, 0.f, 1.f);
                }
                layer.plane(Channel::KdR)[t] = std::clamp(tint[0] * (0.2f + 0.8f * pattern * shade), 0.f, 1.f);
                layer.plane(Channel::KdG)[t] = std::clamp(tint[1] * (0.3f + 0.6f * pattern) * (0.5f + 0.5f * shade), 0.f, 1.f);
                layer.plane(Channel::KdB)[t] = std::clamp(tint[2] * (0.25f + 0.5f * shade + 0.25f * pattern), 0.f, 1.f);
                layer.plane(Channel::A)[t] = bottom ? 0.f : std::clamp(1.f - 0.9f * pattern, 0.f, 1.f);
                layer.plane(Channel::Ld)[t] = 0.05f * pattern;
                pattern_plane[t] = pattern;
                if (spec.brdf == BrdfModel::Lafortune) {
                    layer.plane(Channel::KsR)[t] = 0.2f * pattern;
                    layer.plane(Channel::KsG)[t] = 0.2f * pattern;
                    layer.plane(Channel::KsB)[t] = 0.15f * pattern + 0.05f;
                    layer.plane(Channel::Cx)[t] = -1.f;
                    layer.plane(Channel::Cy)[t] = -1.f;
                    layer.plane(Channel::Cz)[t] = 1.f;
                    layer.plane(Channel::K)[t] = 5.f + 20.f * pattern;
                }
            }
        // Normals of the layer's geometry: the pattern read as a height field, so that they
        // change where a and Kd change, as they do in a fitted material.
        auto at = [&](int x, int y) {
            x = spec.tileable ? (x + w) % w : std::clamp(x, 0, w - 1);
            y = spec.tileable ? (y + h) % h : std::clamp(y, 0, h - 1);
            return pattern_plane[static_cast<std::size_t>(y) * w + x];
        };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t t = static_cast<std::size_t>(y) * w + x;
                const float gx = 0.5f * (at(x + 1, y) - at(x - 1, y));
                const float gy = 0.5f * (at(x, y + 1) - at(x, y - 1));
                layer.plane(Channel::Nx)[t] = std::clamp(-0.5f * gx, -0.6f, 0.6f);
                layer.plane(Channel::Ny)[t] = std::clamp(-0.5f * gy, -0.6f, 0.6f);
            }
    }
    quantize_to_half(m);
    return m;
}

}  // namespace lvst::synth::testing
