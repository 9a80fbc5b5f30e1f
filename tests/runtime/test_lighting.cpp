// Several lights and the SH environment of the CPU model (docs/model.md, Lights and
// environment): the SH closed form against analytic convolutions, the constant environment
// against the ambient it generalises, and the sum over lights.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <lvst/runtime/environment.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/lighting.hpp>
#include <lvst/runtime/material.hpp>

using namespace lvst;

namespace {

// A three-layer stack with random parameters (seeded): attenuation, normals, Ld where asked.
Material stack(BrdfModel brdf, bool with_ld, unsigned seed) {
    Material m = Material::create(12, 10, brdf, std::vector<float>{2.f, 1.f, 0.f}, true);
    std::mt19937 rng(seed);
    auto u = [&](float lo, float hi) { return lo + (hi - lo) * float(rng() >> 8) / float(1u << 24); };
    for (int n = 0; n < m.layer_count(); ++n)
        for (std::size_t t = 0; t < m.layers[n].texel_count(); ++t) {
            Layer& l = m.layers[n];
            for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB}) l.plane(c)[t] = u(0.05f, 0.6f);
            l.plane(Channel::A)[t] = n + 1 == m.layer_count() ? 0.f : u(0.1f, 1.f);
            l.plane(Channel::Ld)[t] = with_ld ? u(0.05f, 0.2f) : 0.f;
            l.plane(Channel::Nx)[t] = u(-0.35f, 0.35f);
            l.plane(Channel::Ny)[t] = u(-0.35f, 0.35f);
            if (brdf == BrdfModel::Lafortune) {
                for (Channel c : {Channel::KsR, Channel::KsG, Channel::KsB}) l.plane(c)[t] = u(0.f, 0.4f);
                l.plane(Channel::K)[t] = u(2.f, 20.f);
            }
        }
    return m;
}

float max_difference(const RgbImage& a, const RgbImage& b) {
    float d = 0.f;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) d = std::max(d, std::fabs(a.rgb[i] - b.rgb[i]));
    return d;
}

RgbImage sum(const RgbImage& a, const RgbImage& b, float scale_b = 1.f) {
    RgbImage s = a;
    for (std::size_t i = 0; i < s.rgb.size(); ++i) s.rgb[i] += scale_b * b.rgb[i];
    return s;
}

const glm::vec3 kNormals[] = {{0.f, 0.f, 1.f}, {1.f, 0.f, 0.f}, {0.f, -1.f, 0.f},
                              {0.f, 0.f, -1.f}, {0.48f, -0.6f, 0.64f}, {-0.36f, 0.48f, -0.8f}};

}  // namespace

TEST_CASE("a constant SH environment gives its radiance at every normal", "[lighting][sh]") {
    // float rounding of L00 = L sqrt(4 pi) times Y00 = 1 / sqrt(4 pi): a few ulps.
    const glm::vec3 l(0.3f, 1.5f, 7.f);
    const ShEnvironment env = sh_constant(l);
    for (const glm::vec3& n : kNormals) {
        const glm::vec3 e = sh_irradiance(env, n);
        for (int c = 0; c < 3; ++c) CHECK(e[c] == Approx(l[c]).epsilon(1e-6));
    }
}

TEST_CASE("the SH irradiance of a known radiance is its analytic convolution with the cosine",
          "[lighting][sh]") {
    // L(w) = a + b z + c z^2 lies in bands 0..2: L00 = (a + c/3) / Y00, L10 = b / k1,
    // L20 = c / (3 k20) (z^2 = 1/3 + Y20 / (3 k20)); the order-2 closed form is then exact:
    // (1/pi) int L max(0, n.w) dw = a + (2/3) b n.z + (c/4) (1 + n.z^2).
    const float a = 0.4f, b = 0.7f, c = -0.3f;
    ShEnvironment env;
    env.coefficients[0] = glm::vec3((a + c / 3.f) / 0.282094792f);
    env.coefficients[2] = glm::vec3(b / 0.488602512f);
    env.coefficients[6] = glm::vec3(c / (3.f * 0.315391565f));
    for (const glm::vec3& n : kNormals) {
        const float expected = a + (2.f / 3.f) * b * n.z + 0.25f * c * (1.f + n.z * n.z);
        INFO("n (" << n.x << "," << n.y << "," << n.z << ")");
        CHECK(sh_irradiance(env, n).g == Approx(expected).margin(1e-6));
    }
    // A band-2 term off the axis: L = x y. (1/pi) int x y max(0, n.w) dw = n.x n.y / 4.
    ShEnvironment xy;
    xy.coefficients[4] = glm::vec3(1.f / 1.092548431f);
    for (const glm::vec3& n : kNormals)
        CHECK(sh_irradiance(xy, n).r == Approx(0.25f * n.x * n.y).margin(1e-6));
    // The projection finds those coefficients (midpoint rule on 64 x 128 cells: error below
    // 1e-3 of the coefficients' scale).
    const ShEnvironment projected =
        sh_project([&](glm::vec3 w) { return glm::vec3(a + b * w.z + c * w.z * w.z, w.x * w.y, 0.f); });
    for (int k = 0; k < 9; ++k) {
        INFO("coefficient " << k);
        CHECK(projected.coefficients[k].r == Approx(env.coefficients[k].r).margin(1e-3));
        CHECK(projected.coefficients[k].g == Approx(xy.coefficients[k].r).margin(1e-3));
        CHECK(projected.coefficients[k].b == Approx(0.f).margin(1e-6));
    }
}

TEST_CASE("a constant environment renders as the constant ambient it generalises", "[lighting][sh]") {
    // The same sum in two expressions: float rounding only (1e-5 of radiances near 1).
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        Material m = stack(brdf, true, 5u);
        m.slope_variance = 0.2f;
        const auto dirs = DirectionPair::from_degrees(35.f, 20.f, 50.f, 200.f);
        EvalOptions ambient;
        ambient.ambient = glm::vec3(0.3f, 0.2f, 0.5f);
        EvalOptions environment;
        environment.environment = sh_constant(ambient.ambient);
        const RgbImage a = render_rectified(m, dirs, ambient);
        CHECK(max_difference(a, render_rectified(m, dirs, environment)) < 1e-5f);
        // Control: the ambient is part of the image (so matching it means something).
        CHECK(max_difference(a, render_rectified(m, dirs, {})) > 0.05f);
        // Control: a sky is not that constant (so the environment path is not the ambient's).
        EvalOptions sky;
        sky.environment = sh_sky({0.2f, 0.3f, 0.6f}, {0.5f, 0.5f, 0.5f}, {0.1f, 0.08f, 0.05f});
        CHECK(max_difference(render_rectified(m, dirs, sky), a) > 0.02f);
    }
}

TEST_CASE("one white directional light through render_rectified_lit is render_rectified",
          "[lighting]") {
    const Material m = stack(BrdfModel::Lafortune, true, 7u);
    const auto dirs = DirectionPair::from_degrees(40.f, 300.f, 25.f, 45.f);
    EvalOptions eo;
    eo.incident_radiance = 1.7f;
    eo.ambient = glm::vec3(0.3f);
    Lighting l;
    l.lights = {LightSource{LightKind::Directional, dirs.wi, glm::vec3(1.7f)}};
    l.ambient = glm::vec3(0.3f);
    // Terms summed in another order: float rounding only.
    CHECK(max_difference(render_rectified(m, dirs, eo), render_rectified_lit(m, dirs.wo, l)) <
          1e-5f);
}

TEST_CASE("two lights render as the sum of each alone, with Ld counted once", "[lighting]") {
    const glm::vec3 wo = direction_from_degrees(50.f, 200.f);
    const LightSource key{LightKind::Directional, direction_from_degrees(35.f, 20.f), {1.f, 0.9f, 0.8f}};
    // A point light 12 texels up over the middle of the sample: its direction and radiance
    // change across the image.
    const LightSource point{LightKind::Point, {6.f, 4.f, 12.f}, glm::vec3(150.f)};
    Lighting both, key_only, point_only, point_dark;
    both.lights = {key, point};
    key_only.lights = {key};
    point_only.lights = {point};
    point_dark.lights = {LightSource{LightKind::Point, point.vector, glm::vec3(0.f)}};
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        INFO("brdf " << brdf_model_name(brdf));
        // Without Ld the model is linear in the lights: the sum, to float rounding.
        const Material plain = stack(brdf, false, 11u);
        const RgbImage two = render_rectified_lit(plain, wo, both);
        CHECK(max_difference(two, sum(render_rectified_lit(plain, wo, key_only),
                                      render_rectified_lit(plain, wo, point_only))) < 1e-5f);
        // Each light does light it (the sum is not of zeros).
        CHECK(max_difference(two, render_rectified_lit(plain, wo, key_only)) > 0.05f);
        // With Ld, the first light alone carries it: both = key + point - point's Ld (a
        // point light of radiance 0 renders exactly its Ld).
        const Material ld = stack(brdf, true, 11u);
        const RgbImage two_ld = render_rectified_lit(ld, wo, both);
        const RgbImage singles = sum(render_rectified_lit(ld, wo, key_only),
                                     render_rectified_lit(ld, wo, point_only));
        CHECK(max_difference(two_ld, sum(singles, render_rectified_lit(ld, wo, point_dark), -1.f)) <
              1e-5f);
        CHECK(max_difference(two_ld, singles) > 0.01f);
    }
}

TEST_CASE("lighting_problem names what a renderer cannot take", "[lighting]") {
    Lighting ok;
    CHECK(lighting_problem(ok).empty());
    Lighting many;
    many.lights.assign(kMaxLights + 1, LightSource{});
    CHECK(lighting_problem(many).find("at most") != std::string::npos);
    Lighting nan;
    nan.lights[0].radiance.g = std::numeric_limits<float>::quiet_NaN();
    CHECK(lighting_problem(nan).find("light 0") != std::string::npos);
    Lighting negative;
    negative.lights.push_back(LightSource{LightKind::Point, {0.f, 0.f, 1.f}, {1.f, -1.f, 1.f}});
    CHECK(lighting_problem(negative).find("light 1: negative") != std::string::npos);
    Lighting zero;
    zero.lights[0].vector = glm::vec3(0.f);
    CHECK(lighting_problem(zero).find("zero direction") != std::string::npos);
    Lighting ambient;
    ambient.ambient.r = -0.1f;
    CHECK(!lighting_problem(ambient).empty());
}

// A latitude-longitude map is the environment it samples: the projection integrates the basis
// over each pixel's cell exactly and finds the same coefficients as sh_project() of the function
// the map was drawn from, with row 0 up (+Z) and the azimuth from +X toward +Y.
TEST_CASE("a latitude-longitude map projects to the SH of the radiance it samples",
          "[lighting][sh]") {
    // Radiance with every band: a constant, a tilt toward +X and +Z, an xy lobe; drawn at each
    // pixel's centre direction.
    const auto radiance = [](glm::vec3 w) {
        return glm::vec3(1.f + 0.5f * w.x + 0.3f * w.z, 0.4f + w.x * w.y, 0.2f + 0.2f * w.z * w.z);
    };
    const int h = 64, w = 128;
    RgbImage map(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double t0 = std::numbers::pi * y / h, t1 = std::numbers::pi * (y + 1) / h;
            const double z = 0.5 * (std::cos(t0) + std::cos(t1));
            const double r = std::sqrt(1.0 - z * z);
            const double phi = 2.0 * std::numbers::pi * (x + 0.5) / w;
            const glm::vec3 l =
                radiance(glm::vec3(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
            for (int c = 0; c < 3; ++c) map.pixel(x, y)[c] = l[c];
        }
    const ShEnvironment from_map = sh_project_latlong(map);
    const ShEnvironment reference = sh_project(radiance, 256);
    // 64 x 128 cells, each holding the radiance at its centre: 2e-3 of the constant's 3.5.
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c) {
            INFO("coefficient " << k << " channel " << c);
            CHECK(from_map.coefficients[k][c] == Approx(reference.coefficients[k][c]).margin(2e-3));
        }
    // The orientation: light from +X (the map's column at phi = 0, its middle row) raises L11
    // (x), light from above (row 0) L10 (z), and neither L1-1 (y).
    RgbImage east(w, h), up(w, h);
    for (int y = h / 2 - 2; y < h / 2 + 2; ++y)
        for (int x : {0, w - 1}) east.pixel(x, y)[0] = 1.f;
    for (int x = 0; x < w; ++x) up.pixel(x, 0)[0] = 1.f;
    const ShEnvironment e = sh_project_latlong(east), u = sh_project_latlong(up);
    CHECK(e.coefficients[3].r > 0.f);
    CHECK(std::abs(e.coefficients[1].r) < 1e-6f);
    CHECK(std::abs(e.coefficients[2].r) < 1e-6f);
    CHECK(u.coefficients[2].r > 0.f);
    CHECK(std::abs(u.coefficients[3].r) < 1e-6f);
    // A constant map is sh_constant: L00 alone (float summation of 8192 cells).
    RgbImage grey(w, h);
    std::fill(grey.rgb.begin(), grey.rgb.end(), 0.7f);
    const ShEnvironment constant = sh_project_latlong(grey);
    CHECK(constant.coefficients[0].g == Approx(sh_constant(glm::vec3(0.7f)).coefficients[0].g));
    for (int k = 1; k < 9; ++k) CHECK(std::abs(constant.coefficients[k].g) < 1e-5f);
}
