#pragma once
// Shared by the GL tests: one OSMesa context per test process, small procedural materials and
// an offscreen render helper.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <lvst/gl_tools/gl_loader.hpp>
#include <lvst/gl_tools/offscreen_context.hpp>
#include <lvst/runtime/gl/framebuffer.hpp>
#include <lvst/runtime/gl/renderer.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::gl::test {

// The whole content of a text file (C stdio: GCC 12 reports false null dereferences in
// istreambuf_iterator under -Wnull-dereference).
inline std::string read_text_file(const std::filesystem::path& file) {
    std::string text;
    if (std::FILE* f = std::fopen(file.string().c_str(), "rb")) {
        char buf[4096];
        std::size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
        std::fclose(f);
    }
    return text;
}

inline OffscreenContext& context() {
    static OffscreenContext ctx;
    ctx.make_current();
    return ctx;
}

// The context's functions for the renderer (loaded once).
inline const GlApi& gl() {
    static const GlApi api = context().gl_api();
    context();
    return api;
}

// Random per-texel parameters within physically sensible ranges (seeded, deterministic), in
// every texel a layer holds: its window, or `extents` (one per layer, beyond the window for a
// material that is not tileable).
inline Material random_material(int w, int h, BrdfModel brdf, std::vector<float> heights,
                                bool tileable, unsigned seed,
                                const std::vector<TexelRect>& extents = {}) {
    Material m = Material::create(w, h, brdf, heights, tileable, extents);
    std::mt19937 rng(seed);
    auto u = [&](float lo, float hi) {
        return lo + (hi - lo) * (float(rng() >> 8) / float(1u << 24));
    };
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& l = m.layers[n];
        const bool bottom = n == m.layer_count() - 1;
        for (std::size_t t = 0; t < l.texel_count(); ++t) {
            l.plane(Channel::KdR)[t] = u(0.05f, 0.6f);
            l.plane(Channel::KdG)[t] = u(0.05f, 0.6f);
            l.plane(Channel::KdB)[t] = u(0.05f, 0.6f);
            l.plane(Channel::A)[t] = bottom ? 0.f : u(0.1f, 1.f);
            l.plane(Channel::Ld)[t] = u(0.f, 0.1f);
            l.plane(Channel::Nx)[t] = u(-0.35f, 0.35f);
            l.plane(Channel::Ny)[t] = u(-0.35f, 0.35f);
            if (brdf == BrdfModel::Lafortune) {
                l.plane(Channel::KsR)[t] = u(0.f, 0.4f);
                l.plane(Channel::KsG)[t] = u(0.f, 0.4f);
                l.plane(Channel::KsB)[t] = u(0.f, 0.4f);
                l.plane(Channel::Cx)[t] = u(-1.2f, -0.6f);
                l.plane(Channel::Cy)[t] = u(-1.2f, -0.6f);
                l.plane(Channel::Cz)[t] = u(0.6f, 1.2f);
                l.plane(Channel::K)[t] = u(2.f, 30.f);
            }
        }
    }
    return m;
}

// A tileable material whose parameters are sums of sinusoids with whole periods per tile, so
// that it is smooth everywhere, including across tile borders.
inline Material smooth_tileable_material(int w, int h) {
    const std::vector<float> heights{2.f, 1.f, 0.f};
    Material m = Material::create(w, h, BrdfModel::Diffuse, heights, true);
    constexpr float k2pi = 2.f * std::numbers::pi_v<float>;
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& l = m.layers[n];
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const std::size_t t = static_cast<std::size_t>(y) * w + x;
                const float u = float(x) / float(w), v = float(y) / float(h);
                const float s1 = std::sin(k2pi * (2.f * u + 1.f * v) + float(n));
                const float s2 = std::sin(k2pi * (1.f * u - 2.f * v) + 2.f * float(n));
                l.plane(Channel::KdR)[t] = 0.35f + 0.15f * s1;
                l.plane(Channel::KdG)[t] = 0.30f + 0.12f * s2;
                l.plane(Channel::KdB)[t] = 0.25f + 0.1f * (s1 * s2);
                if (n + 1 < m.layer_count()) l.plane(Channel::A)[t] = 0.55f + 0.35f * s2;
                l.plane(Channel::Nx)[t] = 0.2f * s1;
                l.plane(Channel::Ny)[t] = 0.2f * s2;
            }
        }
    }
    return m;
}

// Renders into a fresh W x H target cleared to (0, 0, 0, transmittance 1); rows bottom-up.
inline std::vector<float> render(Renderer& r, const Camera& camera, const Light& light, int w,
                                 int h, int samples = 0) {
    Framebuffer fb(gl(), w, h, samples);
    fb.bind();
    glClearColor(0.f, 0.f, 0.f, 1.f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    r.draw(camera, light);
    return fb.read_rgba(false);
}

}  // namespace lvst::gl::test
