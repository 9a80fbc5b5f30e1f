// The ground-truth tracer and the LVST model agree on the scenes the model represents exactly:
// one textured plane at a height, and two planes with holes. This holds the two independent
// definitions of rectification, parallax, shadowing and shading together.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

namespace {

using namespace lvst;
using namespace lvst::btf;
using namespace lvst::groundtruth;

constexpr int kSize = 16;

std::vector<float> random_grid(std::uint32_t seed, float lo, float hi) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(lo, hi);
    std::vector<float> t(std::size_t(kSize) * kSize * 3);
    for (float& v : t) v = u(rng);
    return t;
}

void set_kd(Layer& layer, const std::vector<float>& rgb) {
    for (std::size_t i = 0; i < std::size_t(kSize) * kSize; ++i) {
        layer.plane(Channel::KdR)[i] = rgb[i * 3 + 0];
        layer.plane(Channel::KdG)[i] = rgb[i * 3 + 1];
        layer.plane(Channel::KdB)[i] = rgb[i * 3 + 2];
    }
}

int code_difference(const float* a, const float* b) {
    int worst = 0;
    for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(int(linear_to_srgb8(a[c])) - int(linear_to_srgb8(b[c]))));
    return worst;
}

// The exact pixel-centre ray: the model evaluates one ray per pixel, so the tracer must too.
TraceOptions exact_rays() {
    TraceOptions t;
    t.spp = 1;
    t.ambient = 0.f;
    return t;
}

}  // namespace

TEST_CASE("plane at height h matches the one-layer model for all 6561 UBO2003 pairs",
          "[groundtruth][agreement]") {
    const float h = 2.37f;  // not an integer: parallax lands between texels
    const auto kd = random_grid(11, 0.02f, 0.95f);
    const bool specular = GENERATE(false, true);
    const glm::vec3 ks = specular ? glm::vec3{0.4f, 0.3f, 0.2f} : glm::vec3{0.f};
    const float exponent = 18.f;
    const GroundTruthScene scene = make_textured_plane(kSize, kSize, h, kd, ks, exponent);

    const float heights[] = {h};
    Material m = Material::create(kSize, kSize, specular ? BrdfModel::Lafortune : BrdfModel::Diffuse,
                                  heights, true);
    set_kd(m.layers[0], kd);
    if (specular) {
        // The tracer's Phong lobe about the mirror direction is Lafortune C = (-1, -1, 1).
        std::fill_n(m.layers[0].plane(Channel::KsR).data(), m.texel_count(), ks.x);
        std::fill_n(m.layers[0].plane(Channel::KsG).data(), m.texel_count(), ks.y);
        std::fill_n(m.layers[0].plane(Channel::KsB).data(), m.texel_count(), ks.z);
        std::fill_n(m.layers[0].plane(Channel::Cx).data(), m.texel_count(), -1.f);
        std::fill_n(m.layers[0].plane(Channel::Cy).data(), m.texel_count(), -1.f);
        std::fill_n(m.layers[0].plane(Channel::Cz).data(), m.texel_count(), 1.f);
        std::fill_n(m.layers[0].plane(Channel::K).data(), m.texel_count(), exponent);
    }

    const auto dirs = ubo2003_directions();
    std::vector<glm::vec3> lights;
    for (const auto& [t, p] : dirs) lights.push_back(direction_from_degrees(t, p));
    std::size_t pairs = 0, pixels_over = 0;
    int worst = 0;
    for (const auto& [vt, vp] : dirs) {
        const glm::vec3 wo = direction_from_degrees(vt, vp);
        const auto traced = render_groundtruth_view(scene, wo, lights, exact_rays(), 2);
        for (std::size_t l = 0; l < lights.size(); ++l) {
            const RgbImage model = render_rectified(m, {lights[l], wo}, EvalOptions{});
            for (int y = 0; y < kSize; ++y)
                for (int x = 0; x < kSize; ++x) {
                    const int d = code_difference(traced[l].pixel(x, y), model.pixel(x, y));
                    worst = std::max(worst, d);
                    pixels_over += d > 1 ? 1 : 0;
                }
            ++pairs;
        }
    }
    INFO("specular " << specular << ": worst difference " << worst << " sRGB codes");
    CHECK(pairs == 6561);
    // Tolerance 1/255 on 8-bit sRGB: the two computations round differently in float, which
    // may flip a code at a rounding boundary, never more.
    CHECK(pixels_over == 0);
    CHECK(worst <= 1);
}

TEST_CASE("two planes with holes match the two-layer model outside the hole edges",
          "[groundtruth][agreement]") {
    const float top = 1.5f, bottom = -1.75f;
    const auto kd_top = random_grid(21, 0.3f, 0.9f);
    const auto kd_bottom = random_grid(22, 0.05f, 0.8f);
    // Holes: 4x4 texel squares every 8 texels.
    std::vector<std::uint8_t> hole(std::size_t(kSize) * kSize, 0);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) hole[std::size_t(y) * kSize + x] = (x % 8 < 4 && y % 8 < 4);
    const GroundTruthScene scene = make_holed_planes(kSize, kSize, top, kd_top, hole, bottom, kd_bottom);

    const float heights[] = {top, bottom};
    Material m = Material::create(kSize, kSize, BrdfModel::Diffuse, heights, true);
    // In the model a transparent texel still reflects its Kd (Lo = sum Ll_n prod a_m), so a
    // hole is a = 1 with Kd = 0.
    std::vector<float> kd_top_model = kd_top;
    for (std::size_t i = 0; i < hole.size(); ++i)
        if (hole[i]) kd_top_model[i * 3] = kd_top_model[i * 3 + 1] = kd_top_model[i * 3 + 2] = 0.f;
    set_kd(m.layers[0], kd_top_model);
    set_kd(m.layers[1], kd_bottom);
    for (std::size_t i = 0; i < m.texel_count(); ++i) m.layers[0].plane(Channel::A)[i] = hole[i] ? 1.f : 0.f;

    const auto dirs = ubo2003_directions();
    std::vector<glm::vec3> lights;
    for (const auto& [t, p] : dirs) lights.push_back(direction_from_degrees(t, p));
    std::size_t compared = 0, excluded = 0, over = 0, through_lit = 0, through_shadowed = 0;
    int worst = 0;
    std::vector<LayerTerms> terms(2);
    for (const auto& [vt, vp] : dirs) {
        const glm::vec3 wo = direction_from_degrees(vt, vp);
        const auto traced = render_groundtruth_view(scene, wo, lights, exact_rays(), 2);
        for (std::size_t l = 0; l < lights.size(); ++l) {
            const DirectionPair pair{lights[l], wo};
            const RayGeometry g = make_ray_geometry(pair, EvalOptions{});
            for (int y = 0; y < kSize; ++y)
                for (int x = 0; x < kSize; ++x) {
                    const RayResult r = evaluate_ray(m, g, EvalOptions{}, {float(x), float(y)}, terms);
                    // Exclusion rule: the model's bilinear attenuation is fractional where its
                    // footprint straddles a hole edge, while the tracer's hole (nearest texel)
                    // is sharp. Skip a pixel when the attenuation seen by the view ray is
                    // fractional, or when the view goes through a hole and the light path to the
                    // bottom layer crosses the top layer at a fractional attenuation.
                    auto fractional = [](float a) { return a > 1e-5f && a < 1.f - 1e-5f; };
                    const float a_view = terms[0].attenuation;
                    const bool through = a_view >= 1.f - 1e-5f;
                    if (fractional(a_view) || (through && fractional(terms[1].light_reaching))) {
                        ++excluded;
                        continue;
                    }
                    if (through && terms[1].light_reaching > 0.5f) ++through_lit;
                    if (through && terms[1].light_reaching < 0.5f) ++through_shadowed;
                    const float model[3] = {r.radiance.x, r.radiance.y, r.radiance.z};
                    const int d = code_difference(traced[l].pixel(x, y), model);
                    worst = std::max(worst, d);
                    over += d > 1 ? 1 : 0;
                    ++compared;
                }
        }
    }
    INFO("compared " << compared << ", excluded " << excluded << ", worst " << worst);
    // The comparison must cover most pixels and both sides of the shadow test.
    CHECK(compared > excluded);
    CHECK(through_lit > 10000);
    CHECK(through_shadowed > 10000);
    // Tolerance 1/255 on 8-bit sRGB (float rounding may flip a code at a rounding boundary).
    CHECK(over == 0);
    CHECK(worst <= 1);
}
