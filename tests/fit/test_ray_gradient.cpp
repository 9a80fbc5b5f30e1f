// The reverse-mode derivatives of lvst/fit/ray_gradient.hpp against the runtime's one evaluation:
// record_ray() gives evaluate_ray()'s radiance, and backpropagate_ray() every derivative that
// central finite differences of evaluate_ray() give (the layers' heights included), in every
// reading of the model (discrete and slab transmittance, correlated shadows, particle phase,
// visible normals), both BRDFs, tiles and capture windows whose layers extend beyond the window.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <lvst/fit/fitter.hpp>
#include <lvst/fit/ray_gradient.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

using namespace lvst;
using namespace lvst::fit;

namespace {

struct Reading {
    BrdfModel brdf = BrdfModel::Diffuse;
    Transmittance transmittance = Transmittance::Discrete;
    float correlation = 0.f, phase = 0.f, slope_variance = 0.f;
    bool tileable = false;
};

// A 6x6 material of four layers with random parameters, kept away from the bounds where the
// model has kinks (a in [0.15, 0.85], normals within 0.45 of +Z).
Material random_material(const Reading& r, std::mt19937& rng) {
    const std::vector<float> heights{3.f, 2.f, 1.f, 0.f};
    std::vector<TexelRect> extents;
    if (!r.tileable)
        for (float h : heights) {
            const int grow = static_cast<int>(std::ceil(h * 2.5f)) + 1;
            extents.push_back({-grow, -grow, 6 + 2 * grow, 6 + 2 * grow});
        }
    Material m = Material::create(6, 6, r.brdf, heights, r.tileable, extents);
    m.transmittance = r.transmittance;
    m.shadow_correlation = r.correlation;
    m.phase_weight = r.phase;
    m.slope_variance = r.slope_variance;
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& layer = m.layers[n];
        for (std::size_t t = 0; t < layer.texel_count(); ++t) {
            TexelParams p;
            p.kd = {0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng)};
            p.a = n + 1 == m.layer_count() ? 0.f : 0.15f + 0.7f * u(rng);
            p.ld = 0.3f * u(rng);
            p.nx = 0.6f * (u(rng) - 0.5f);
            p.ny = 0.6f * (u(rng) - 0.5f);
            p.ks = {0.2f + 0.5f * u(rng), 0.2f + 0.5f * u(rng), 0.2f + 0.5f * u(rng)};
            p.cx = -0.5f - 0.4f * u(rng);
            p.cy = -0.5f - 0.4f * u(rng);
            p.cz = 0.5f + 0.4f * u(rng);
            p.k = 2.f + 6.f * u(rng);
            set_texel_params(layer, m.brdf, t, p);
        }
    }
    return m;
}

// Checks the radiance and every derivative of the loss w . Lo over random rays of a random
// material in reading r. Returns how many non-zero derivatives were compared with a finite
// difference (kinks skipped), so that a case cannot pass by comparing only zeros.
int check_reading(const Reading& r, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    const EvalOptions eval;  // shadows on, Li = 1, no ambient: a BTF sample
    int compared = 0;
    for (int trial = 0; trial < 12; ++trial) {
        Material m = random_material(r, rng);
        const ParameterLayout layout(m);
        const DirectionPair dirs{direction_from_degrees(65.f * u(rng), 360.f * u(rng)),
                                 direction_from_degrees(65.f * u(rng), 360.f * u(rng))};
        const RayGeometry g = make_ray_geometry(dirs, eval);
        const glm::vec2 p{5.f * u(rng), 5.f * u(rng)};
        const glm::vec3 w{0.3f + u(rng), 0.3f + u(rng), 0.3f + u(rng)};

        RayTape tape;
        const glm::vec3 recorded =
            record_ray(m, g, eval, p, tape, /*reading=*/true, /*heights=*/true);
        const glm::vec3 reference = evaluate_ray(m, g, eval, p).radiance;
        for (int c = 0; c < 3; ++c) {
            // The same terms in another association: float rounding only.
            INFO("trial " << trial << " channel " << c);
            REQUIRE(recorded[c] == Approx(reference[c]).epsilon(1e-5).margin(1e-6));
        }
        std::vector<float> gradient(layout.size(), 0.f);
        backpropagate_ray(m, tape, w, layout, gradient.data());

        std::vector<float> flat(layout.size());
        gather_parameters(m, layout, flat);
        auto loss = [&](std::size_t i, float value) {
            std::vector<float> moved = flat;
            moved[i] = value;
            Material shifted = m;
            scatter_parameters(moved, layout, shifted);
            const glm::vec3 lo = evaluate_ray(shifted, g, eval, p).radiance;
            return double(glm::dot(w, lo));
        };
        for (std::size_t i = 0; i < layout.size(); ++i) {
            const bool read = gradient[i] != 0.f;
            // The reading's constants and the layers' heights: one value each, every one compared.
            const bool constant = i >= layout.planes_size();
            if (constant && i == layout.offset(ReadingConstant::ShadowCorrelation) &&
                m.shadow_correlation == 0.f)
                continue;  // 0 is the independent lookups, not a limit of correlated ones
            const bool height = i >= layout.height_offset(0);
            if (constant && !height && flat[i] == 0.f) {
                // At the bound (no phase, no slope variance): a forward difference, whose
                // truncation error over h = 1e-3 stays within 3% plus 2e-3.
                const float h = 1e-3f;
                const double fd = (loss(i, h) - loss(i, 0.f)) / h;
                INFO("trial " << trial << " constant or height " << i - layout.planes_size());
                REQUIRE(double(gradient[i]) == Approx(fd).epsilon(0.03).margin(2e-3));
                compared += read;
                continue;
            }
            // Parameters the ray does not read must stay at exactly 0; of the others a random
            // fifth is compared (every one would cost minutes over all readings), and every
            // constant of the reading.
            if (!constant && !read && u(rng) > 0.05f) continue;
            if (!constant && read && u(rng) > 0.2f) continue;
            const float h = 2e-3f;
            const double f0 = loss(i, flat[i]);
            const double fp = loss(i, flat[i] + h), fm = loss(i, flat[i] - h);
            const double forward = (fp - f0) / h, backward = (f0 - fm) / h;
            // A kink of the model between the two sides (N.wi = 0, a lobe's base at 0, the
            // correlation's cut-off, a footprint crossing a texel edge) makes the one-sided
            // differences disagree: nothing to compare there.
            if (std::abs(forward - backward) > 0.05 * (std::abs(forward) + std::abs(backward)) + 2e-3)
                continue;
            const double fd = 0.5 * (forward + backward);
            INFO("trial " << trial << " parameter " << i << " of " << layout.size());
            // 2% relative plus 2e-3 absolute: float rounding of the losses (~1e-7 / h = 5e-5) and
            // the curvature of lobes with k <= 8 over h = 2e-3.
            REQUIRE(double(gradient[i]) == Approx(fd).epsilon(0.02).margin(2e-3));
            compared += read;
        }
    }
    return compared;
}

}  // namespace

TEST_CASE("the recorded ray equals evaluate_ray and its gradient equals finite differences, "
          "paper's reading",
          "[fit][gradient]") {
    Reading r;
    CHECK(check_reading(r, 1) > 150);
    r.tileable = true;
    CHECK(check_reading(r, 2) > 150);
    r.brdf = BrdfModel::Lafortune;
    CHECK(check_reading(r, 3) > 150);
}

TEST_CASE("the recorded ray's gradient equals finite differences in the fitted reading and "
          "for slabs",
          "[fit][gradient]") {
    Reading r;
    r.correlation = 4.f;
    r.phase = 0.4f;
    r.slope_variance = 0.2f;
    CHECK(check_reading(r, 4) > 150);
    r.brdf = BrdfModel::Lafortune;
    CHECK(check_reading(r, 5) > 150);
    Reading slab;
    slab.transmittance = Transmittance::Slab;
    CHECK(check_reading(slab, 6) > 150);
}

TEST_CASE("a ray through an opaque texel still carries the gradient that would open it",
          "[fit][gradient]") {
    // The top layer opaque where the ray meets it: Lo is the top layer's own reflection, but
    // d Lo / d a_top = T B_2 (what the layers below send) is not 0. A backward pass that stopped
    // at the opaque point would leave such a texel at a = 0 for good.
    std::mt19937 rng(9);
    Reading r;
    r.tileable = true;
    Material m = random_material(r, rng);
    auto a = m.layers[0].plane(Channel::A);
    std::fill(a.begin(), a.end(), 0.f);
    const ParameterLayout layout(m);
    const EvalOptions eval;
    const RayGeometry g = make_ray_geometry(DirectionPair::from_degrees(30.f, 0.f, 0.f, 0.f), eval);
    RayTape tape;
    record_ray(m, g, eval, {2.f, 2.f}, tape);
    CHECK(tape.layers.size() >= 2);  // went on below the opaque point
    std::vector<float> gradient(layout.size(), 0.f);
    backpropagate_ray(m, tape, glm::vec3{1.f}, layout, gradient.data());
    const std::size_t texel = m.layers[0].extent.index(2, 2);
    Material opened = m;
    opened.layers[0].plane(Channel::A)[texel] = 1e-3f;
    const double fd = (glm::dot(glm::vec3{1.f}, evaluate_ray(opened, g, eval, {2.f, 2.f}).radiance) -
                       glm::dot(glm::vec3{1.f}, evaluate_ray(m, g, eval, {2.f, 2.f}).radiance)) /
                      1e-3;
    REQUIRE(fd > 0.01);
    // One-sided difference at the bound: 1% plus float rounding over a 1e-3 step.
    CHECK(double(gradient[layout.offset(0, Channel::A) + texel]) == Approx(fd).epsilon(0.01).margin(1e-3));
}
