// The analytic Jacobian of the layer radiance (Appendix A) against central finite differences
// of the runtime's layer_radiance(), for both BRDF models.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <lvst/fit/fit_gradient.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/sampling.hpp>

using namespace lvst;
using namespace lvst::fit;

namespace {

TexelParams random_params(std::mt19937& rng, BrdfModel model) {
    std::uniform_real_distribution<float> u(0.f, 1.f);
    TexelParams p;
    p.kd = {0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng)};
    p.nx = 0.6f * (u(rng) - 0.5f);
    p.ny = 0.6f * (u(rng) - 0.5f);
    p.ld = 0.2f * u(rng);
    if (model == BrdfModel::Lafortune) {
        p.ks = {0.2f + 0.5f * u(rng), 0.2f + 0.5f * u(rng), 0.2f + 0.5f * u(rng)};
        p.cx = -0.6f - 0.6f * u(rng);
        p.cy = -0.6f - 0.6f * u(rng);
        p.cz = 0.6f + 0.6f * u(rng);
        p.k = 2.f + 10.f * u(rng);
    }
    return p;
}

// Every entry of `jac` (d radiance / d theta at p) against central differences of `radiance`.
template <class Radiance>
void check_against_differences(BrdfModel model, const TexelParams& p,
                               const std::array<std::array<float, kMaxParamCount>, 3>& jac,
                               int trial, Radiance&& radiance) {
    const int np = param_count(model);
    float theta[kMaxParamCount];
    pack_params(model, p, theta);
    for (int j = 0; j < np; ++j) {
        // Central differences in double-checked steps: h small enough for the curvature of a
        // k <= 12 lobe, large enough that float rounding (~1e-7 / h) stays below 1e-4.
        const float h = j == 11 ? 1e-2f : 1e-3f;
        float plus[kMaxParamCount], minus[kMaxParamCount];
        std::copy(theta, theta + np, plus);
        std::copy(theta, theta + np, minus);
        plus[j] += h;
        minus[j] -= h;
        TexelParams pp = p, pm = p;
        unpack_params(model, plus, pp);
        unpack_params(model, minus, pm);
        const glm::vec3 fp = radiance(pp);
        const glm::vec3 fm = radiance(pm);
        for (int c = 0; c < 3; ++c) {
            const double fd = (double(fp[c]) - double(fm[c])) / (2.0 * h);
            // 1% relative plus 2e-3 absolute: the truncation error of a central
            // difference of a lobe with k up to 12 at h = 1e-3, plus float rounding.
            INFO("model " << int(model) << " trial " << trial << " param " << j << " ch " << c);
            REQUIRE(jac[c][j] == Approx(fd).epsilon(0.01).margin(2e-3));
        }
    }
}

// Checks every Jacobian entry at many random parameter / direction points. Returns the number
// of points where the radiance was non-zero (so the test cannot pass by testing nothing).
int check_model(BrdfModel model) {
    std::mt19937 rng(model == BrdfModel::Lafortune ? 7u : 3u);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    int lit = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const TexelParams p = random_params(rng, model);
        const glm::vec3 wi = direction_from_degrees(70.f * u(rng), 360.f * u(rng));
        glm::vec3 wo = direction_from_degrees(70.f * u(rng), 360.f * u(rng));
        // Half of the trials look near the mirror direction, where the lobe is large.
        if (trial % 2 == 0) {
            const glm::vec3 n = p.normal();
            wo = glm::normalize(2.f * glm::dot(n, wi) * n - wi +
                                0.15f * glm::vec3(u(rng), u(rng), 0.f));
            if (wo.z < 0.2f) continue;
        }
        const float light = 0.3f + 0.7f * u(rng);
        std::array<std::array<float, kMaxParamCount>, 3> jac;
        const glm::vec3 value = layer_radiance_jacobian(model, p, wi, wo, light, jac);
        const glm::vec3 reference = layer_radiance(model, p, wi, wo, light);
        REQUIRE(value == reference);                     // the value is the runtime's, bit for bit
        if (glm::dot(p.normal(), wi) < 0.05f) continue;  // next to the N.wi = 0 kink
        ++lit;
        check_against_differences(model, p, jac, trial, [&](const TexelParams& q) {
            return layer_radiance(model, q, wi, wo, light);
        });
    }
    return lit;
}


// A material-wide reading's Jacobian (layer_reflected_jacobian()) against finite differences
// of layer_reflected() at 300 random points. `read(m, trial, uniform)` sets the trial's
// reading of the material, drawing from `uniform()` in [0, 1) as it needs; lights up to 70
// degrees, views up to `max_view_deg`. Points where the light grazes the normal that shades
// them (`shaded_normal(m, p, g)`: the N.wi = 0 kink) are skipped. Returns the number checked.
template <class Read, class ShadedNormal>
int check_reading(BrdfModel model, unsigned seed, float max_view_deg, Read&& read,
                  ShadedNormal&& shaded_normal) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    Material m;
    m.brdf = model;
    int lit = 0;
    for (int trial = 0; trial < 300; ++trial) {
        read(m, trial, [&] { return u(rng); });
        const TexelParams p = random_params(rng, model);
        const auto dirs = DirectionPair::from_degrees(70.f * u(rng), 360.f * u(rng),
                                                      max_view_deg * u(rng), 360.f * u(rng));
        const RayGeometry g = make_ray_geometry(dirs, {});
        REQUIRE(g.phase >= 0.f);
        REQUIRE(g.phase <= 1.f);
        const float light = 0.3f + 0.7f * u(rng);
        std::array<std::array<float, kMaxParamCount>, 3> jac;
        const glm::vec3 value = layer_reflected_jacobian(m, p, g, light, jac);
        REQUIRE(value == layer_reflected(m, p, g, light));  // the runtime's value, bit for bit
        if (std::abs(glm::dot(shaded_normal(m, p, g), dirs.wi)) < 0.05f) continue;
        ++lit;
        INFO("phase weight " << m.phase_weight << ", slope variance " << m.slope_variance);
        check_against_differences(model, p, jac, trial, [&](const TexelParams& q) {
            return layer_reflected(m, q, g, light);
        });
    }
    return lit;
}
}  // namespace

TEST_CASE("diffuse layer radiance Jacobian matches finite differences", "[fit][gradient]") {
    CHECK(check_model(BrdfModel::Diffuse) > 100);
}

TEST_CASE("lafortune layer radiance Jacobian matches finite differences", "[fit][gradient]") {
    CHECK(check_model(BrdfModel::Lafortune) > 100);
}

TEST_CASE("jacobian is zero where the light is below the normal's horizon", "[fit][gradient]") {
    TexelParams p;
    p.kd = glm::vec3{0.5f};
    p.nx = 0.3f;
    const glm::vec3 wi = direction_from_degrees(85.f, 180.f);  // behind the tilted normal
    std::array<std::array<float, kMaxParamCount>, 3> jac;
    const glm::vec3 v = layer_radiance_jacobian(BrdfModel::Diffuse, p, wi, {0, 0, 1}, 1.f, jac);
    CHECK(v == glm::vec3{0.f});
    for (int c = 0; c < 3; ++c)
        for (int j = 0; j < kDiffuseParamCount; ++j) CHECK(jac[c][j] == 0.f);
}

TEST_CASE("clamp_params keeps the normal inside the bounds", "[fit][gradient]") {
    float theta[kMaxParamCount] = {-1.f, 0.5f, 9.f, 3.f, 4.f,  0.1f,
                                   0.1f, 0.1f, 0.f, 0.f, -1.f, 0.f};
    clamp_params(BrdfModel::Lafortune, theta);
    CHECK(theta[0] == 0.f);
    CHECK(theta[2] == Approx(ParamBounds{}.max_albedo));
    CHECK(std::sqrt(theta[3] * theta[3] + theta[4] * theta[4]) == Approx(0.9f));
    CHECK(theta[3] / theta[4] == Approx(0.75f));  // direction kept
    CHECK(theta[10] > 0.f);
    CHECK(theta[11] >= 1.f);
}

// ---- The attenuation's share of the residual, T_n (Ll_n + a_eff(a) Lo_n+1), for both readings.
// The fitter forms T_n, Lo_n+1 and a at the lookup from evaluate_ray's LayerTerms and takes
// d r / d a_q = T_n w_q a_eff'(a) Lo_n+1 for the texel q of the lookup (own weight w_q). Here
// that derivative is checked against central differences of evaluate_ray itself, with a of
// texel q moved in the material (shadows off, as in the fitter's unshadowed solves: the
// shadows a layer casts on those below are not part of its own residual).
namespace {

Material random_stack(std::mt19937& rng, Transmittance reading) {
    std::uniform_real_distribution<float> u(0.f, 1.f);
    const std::vector<float> heights{2.5f, 1.2f, 0.f};
    Material m = Material::create(12, 12, BrdfModel::Diffuse, heights, true);
    m.transmittance = reading;
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        for (std::size_t t = 0; t < layer.texel_count(); ++t) {
            for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB})
                layer.plane(c)[t] = 0.1f + 0.8f * u(rng);
            layer.plane(Channel::Nx)[t] = 0.4f * (u(rng) - 0.5f);
            layer.plane(Channel::Ny)[t] = 0.4f * (u(rng) - 0.5f);
            layer.plane(Channel::A)[t] = l + 1 == m.layers.size() ? 0.f : 0.1f + 0.85f * u(rng);
        }
    }
    return m;
}

int check_attenuation_derivative(Transmittance reading) {
    std::mt19937 rng(reading == Transmittance::Slab ? 17u : 13u);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    EvalOptions eval;
    eval.shadows = false;
    int checked = 0;
    for (int trial = 0; trial < 200; ++trial) {
        Material m = random_stack(rng, reading);
        // Up to the 85 degree cap (slab exponents up to ~11) and beyond it.
        const auto dirs = DirectionPair::from_degrees(60.f * u(rng), 360.f * u(rng),
                                                      88.f * u(rng), 360.f * u(rng));
        const RayGeometry g = make_ray_geometry(dirs, eval);
        const glm::vec2 p{12.f * u(rng), 12.f * u(rng)};
        const int n = trial % 2;  // an upper layer (the bottom one is opaque by definition)
        std::vector<LayerTerms> terms(m.layers.size());
        evaluate_ray(m, g, eval, p, terms);
        // Lo_n+1, composited with the layers' view transmittances as the fitter does.
        glm::vec3 below{0.f};
        float through = 1.f;
        for (std::size_t j = n + 1; j < terms.size(); ++j) {
            below += terms[j].reflected * through;
            through *= terms[j].view_attenuation;
        }
        // The texel nearest the lookup and its bilinear weight there.
        const glm::vec2 q = terms[n].position;
        const int qx = static_cast<int>(std::lround(q.x)), qy = static_cast<int>(std::lround(q.y));
        const float wq = (1.f - std::abs(q.x - float(qx))) * (1.f - std::abs(q.y - float(qy)));
        const std::size_t t = static_cast<std::size_t>(wrap_index(qy, 12)) * 12 + wrap_index(qx, 12);
        const float a_lookup = terms[n].attenuation;
        const float da = reading == Transmittance::Slab
                             ? slab_transmittance_derivative(a_lookup, g.view_exponent)
                             : 1.f;
        REQUIRE(terms[n].view_attenuation ==
                (reading == Transmittance::Slab ? slab_transmittance(a_lookup, g.view_exponent)
                                                : a_lookup));
        const glm::vec3 analytic = terms[n].view_transmittance * wq * da * below;
        // Central differences in double of the render, a of texel q moved by +-h.
        const float h = 1e-3f;
        const float a0 = m.layers[n].plane(Channel::A)[t];
        m.layers[n].plane(Channel::A)[t] = a0 + h;
        const glm::vec3 fp = evaluate_ray(m, g, eval, p).radiance;
        m.layers[n].plane(Channel::A)[t] = a0 - h;
        const glm::vec3 fm = evaluate_ray(m, g, eval, p).radiance;
        m.layers[n].plane(Channel::A)[t] = a0;
        for (int c = 0; c < 3; ++c) {
            const double fd = (double(fp[c]) - double(fm[c])) / (2.0 * h);
            INFO("reading " << int(reading) << " trial " << trial << " layer " << n << " exponent "
                            << g.view_exponent << " a " << a_lookup << " ch " << c);
            // Float rounding of the render (~1e-7 / h) and the curvature of a^s at h = 1e-3.
            REQUIRE(analytic[c] == Approx(fd).epsilon(0.01).margin(3e-4));
        }
        checked += analytic.x != 0.f;
    }
    return checked;
}

}  // namespace

TEST_CASE("the attenuation derivative of the discrete reading matches finite differences",
          "[fit][gradient]") {
    CHECK(check_attenuation_derivative(Transmittance::Discrete) > 100);
}

TEST_CASE("the attenuation derivative of the slab reading matches finite differences",
          "[fit][gradient]") {
    CHECK(check_attenuation_derivative(Transmittance::Slab) > 100);
}

TEST_CASE("the slab derivative is floored only where asked", "[fit][gradient]") {
    CHECK(slab_transmittance_derivative(0.f, 2.f) == 0.f);
    CHECK(slab_transmittance_derivative(0.f, 1.f) == 1.f);
    CHECK(slab_transmittance_derivative(0.f, 2.f, 0.02f) == Approx(0.04f));
    CHECK(slab_transmittance_derivative(0.5f, 3.f, 0.02f) == Approx(0.75f));
    CHECK(slab_transmittance(0.5f, 1.f) == 0.5f);
    CHECK(slab_transmittance(0.f, 3.f) == 0.f);
}

TEST_CASE("the particle phase Jacobian matches finite differences", "[fit][gradient]") {
    for (BrdfModel model : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const int lit = check_reading(
            model, model == BrdfModel::Lafortune ? 29u : 23u, 70.f,
            [](Material& m, int trial, auto&& uniform) {
                m.phase_weight = trial % 3 == 0 ? 1.f : uniform();  // the phase term is linear
            },
            [](const Material&, const TexelParams& p, const RayGeometry&) { return p.normal(); });
        CHECK(lit > 100);
    }
}

TEST_CASE("the visible-normal Jacobian matches finite differences", "[fit][gradient]") {
    // The radiance is shaded with the leaned normal N'(N) (visible_normal()): the chain rule
    // through d N'.xy / d N.xy. Views up to 85 degrees, where the lean is largest.
    for (BrdfModel model : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const int lit = check_reading(
            model, model == BrdfModel::Lafortune ? 41u : 37u, 85.f,
            [](Material& m, int trial, auto&& uniform) {
                m.slope_variance = kMaxFittedSlopeVariance * uniform();
                m.phase_weight = trial % 4 == 0 ? 0.5f : 0.f;
            },
            [](const Material& m, const TexelParams& p, const RayGeometry& g) {
                return visible_normal(p, visible_slope_lean(m.slope_variance, g.view_shift))
                    .normal();
            });
        CHECK(lit > 100);
    }
}
