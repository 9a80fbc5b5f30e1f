// The analytic Jacobian of the layer radiance (Appendix A) against central finite differences
// of the runtime's layer_radiance(), for both BRDF models.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <lvst/fit/fit_gradient.hpp>
#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/direction.hpp>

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

// Checks every Jacobian entry at many random parameter / direction points. Returns the number
// of points where the radiance was non-zero (so the test cannot pass by testing nothing).
int check_model(BrdfModel model) {
    std::mt19937 rng(model == BrdfModel::Lafortune ? 7u : 3u);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    const int np = param_count(model);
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
            const glm::vec3 fp = layer_radiance(model, pp, wi, wo, light);
            const glm::vec3 fm = layer_radiance(model, pm, wi, wo, light);
            for (int c = 0; c < 3; ++c) {
                const double fd = (double(fp[c]) - double(fm[c])) / (2.0 * h);
                // 1% relative plus 2e-3 absolute: the truncation error of a central
                // difference of a lobe with k up to 12 at h = 1e-3, plus float rounding.
                INFO("model " << int(model) << " trial " << trial << " param " << j << " ch " << c);
                REQUIRE(jac[c][j] == Approx(fd).epsilon(0.01).margin(2e-3));
            }
        }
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
