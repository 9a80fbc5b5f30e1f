// Several lights and the SH environment in the GLSL library against the CPU model: a flat quad
// under OSMesa seen through the shear-warp camera must reproduce lvst::render_rectified_lit,
// with the tolerance of test_render_matches_cpu.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/environment.hpp>
#include <lvst/runtime/lighting.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;

namespace {

// A square material, so that the plane's world units ([-1, 1]^2 over the window) are the
// same along x and y: texel position p is world (p + 0.5) * 2 / kSize - 1, height h is world
// h * 2 / kSize.
constexpr int kSize = 20;
constexpr float kWorldPerTexel = 2.f / kSize;

// The CPU's lighting (tangent frame in texels) of world lighting on the plane: directions are
// the same, a point light's position maps to texels and its intensity scales with the square
// of the units (Li = I / d^2).
Lighting to_texels(const Lighting& world) {
    Lighting t = world;
    for (LightSource& s : t.lights)
        if (s.kind == LightKind::Point) {
            s.vector = glm::vec3((s.vector.x + 1.f) / kWorldPerTexel - 0.5f,
                                 (s.vector.y + 1.f) / kWorldPerTexel - 0.5f,
                                 s.vector.z / kWorldPerTexel);
            s.radiance /= kWorldPerTexel * kWorldPerTexel;
        }
    return t;
}

struct Match {
    double fraction_within = 0.0;  // pixels whose three 8-bit sRGB codes are within 2
    int max_code_error = 0;
};

Match compare(const std::vector<float>& gpu, const RgbImage& cpu) {
    Match r;
    std::size_t good = 0;
    for (std::size_t i = 0; i < cpu.pixel_count(); ++i) {
        int worst = 0;
        for (int k = 0; k < 3; ++k)
            worst = std::max(worst, std::abs(int(linear_to_srgb8(gpu[i * 4 + k])) -
                                             int(linear_to_srgb8(cpu.rgb[i * 3 + k]))));
        good += worst <= 2;
        r.max_code_error = std::max(r.max_code_error, worst);
    }
    r.fraction_within = double(good) / double(cpu.pixel_count());
    return r;
}

std::vector<float> gpu_render(const Material& m, const Lighting& world, glm::vec3 wo,
                              DrawMode mode) {
    test::context();
    RendererOptions ro;
    ro.mode = mode;
    ro.surface_height = 0.f;  // render_rectified_lit measures heights from the reference plane
    Renderer r(test::gl(), m, ro);
    r.set_mesh(make_plane());
    Framebuffer fb(test::gl(), m.width, m.height, 0);
    fb.bind();
    glClearColor(0.f, 0.f, 0.f, 1.f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    r.draw(rectified_camera(wo), world);
    return fb.read_rgba(false);
}

Match compare_lit(const Material& m, const Lighting& world, glm::vec3 wo,
                  DrawMode mode = DrawMode::Parallax) {
    return compare(gpu_render(m, world, wo, mode), render_rectified_lit(m, wo, to_texels(world)));
}

// Four lights of the three kinds a draw can mix: the key light, a coloured directional light
// from the other side and two point lights above the quad (every pixel sees them within
// 50 degrees of the normal, inside the theta cap, so the GLSL horizon fade is 1).
Lighting four_lights() {
    Lighting l;
    l.lights = {
        {LightKind::Directional, direction_from_degrees(35.f, 20.f), {1.f, 0.95f, 0.9f}},
        {LightKind::Directional, direction_from_degrees(55.f, 210.f), {0.2f, 0.3f, 0.6f}},
        {LightKind::Point, {0.3f, -0.2f, 1.5f}, {1.2f, 0.8f, 0.4f}},
        {LightKind::Point, {-0.5f, 0.4f, 1.2f}, {0.3f, 0.6f, 0.3f}},
    };
    l.ambient = glm::vec3(0.05f);
    return l;
}

const glm::vec3 kViews[] = {{0.f, 0.f, 1.f}, direction_from_degrees(50.f, 200.f),
                            direction_from_degrees(25.f, 45.f), direction_from_degrees(65.f, 270.f)};

}  // namespace

TEST_CASE("four lights, point lights among them, match render_rectified_lit", "[gl][render][lights]") {
    // Tolerance of test_render_matches_cpu.cpp: within 2/255 (8-bit sRGB) on >= 99% of pixels.
    const Lighting lights = four_lights();
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        Material m = test::random_material(kSize, kSize, brdf, {2.5f, 1.2f, 0.f}, true, 53u);
        m.shadow_correlation = brdf == BrdfModel::Lafortune ? 4.f : 0.f;
        for (const glm::vec3& wo : kViews) {
            const Match r = compare_lit(m, lights, wo);
            INFO("brdf " << brdf_model_name(brdf) << " wo (" << wo.x << "," << wo.y << "," << wo.z
                         << ") within " << r.fraction_within << " max error " << r.max_code_error);
            CHECK(r.fraction_within >= 0.99);
        }
        const Match shells = compare_lit(m, lights, kViews[0], DrawMode::Shells);
        INFO("shells within " << shells.fraction_within << " max error " << shells.max_code_error);
        CHECK(shells.fraction_within >= 0.99);
    }
    // Control: the GPU's render of the key light alone misses the CPU's of all four.
    const Material m = test::random_material(kSize, kSize, BrdfModel::Diffuse, {2.5f, 1.2f, 0.f},
                                             true, 53u);
    Lighting key = lights;
    key.lights.resize(1);
    const Match control = compare(gpu_render(m, key, kViews[1], DrawMode::Parallax),
                                  render_rectified_lit(m, kViews[1], to_texels(lights)));
    CHECK(control.fraction_within < 0.5);
}

TEST_CASE("one light through the Lighting draw renders as the one-light draw", "[gl][render][lights]") {
    // The same programs (LVST_MAX_LIGHTS 1, LVST_AMBIENT 1) and the same block values: equal
    // floats, not a tolerance.
    const Material m = test::random_material(kSize, kSize, BrdfModel::Lafortune, {2.5f, 1.2f, 0.f},
                                             true, 59u);
    const glm::vec3 wo = kViews[1];
    Lighting l;
    l.lights = {{LightKind::Directional, direction_from_degrees(35.f, 20.f), glm::vec3(1.3f)}};
    l.ambient = glm::vec3(0.3f);
    test::context();
    RendererOptions ro;
    ro.surface_height = 0.f;
    Renderer r(test::gl(), m, ro);
    r.set_mesh(make_plane());
    Light one;
    one.direction = l.lights[0].vector;
    one.radiance = l.lights[0].radiance;
    one.ambient = l.ambient;
    const std::vector<float> a = test::render(r, rectified_camera(wo), one, kSize, kSize);
    CHECK(a == gpu_render(m, l, wo, DrawMode::Parallax));
}

TEST_CASE("an SH environment matches render_rectified_lit", "[gl][render][lights][sh]") {
    // Same tolerance. A sky (blue from above, grey at the horizon, dark ground) with the key
    // light; the environment is read at each layer's normal through the layers straight above.
    Lighting l;
    l.lights = {{LightKind::Directional, direction_from_degrees(40.f, 300.f), glm::vec3(0.8f)}};
    l.environment = sh_sky({0.25f, 0.35f, 0.7f}, {0.5f, 0.5f, 0.45f}, {0.1f, 0.08f, 0.05f});
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        Material m = test::random_material(kSize, kSize, brdf, {2.5f, 1.2f, 0.f}, false, 61u);
        m.slope_variance = brdf == BrdfModel::Lafortune ? 0.2f : 0.f;
        for (const glm::vec3& wo : {kViews[0], kViews[2], kViews[3]}) {
            const Match r = compare_lit(m, l, wo);
            INFO("brdf " << brdf_model_name(brdf) << " within " << r.fraction_within
                         << " max error " << r.max_code_error);
            CHECK(r.fraction_within >= 0.99);
        }
        const Match shells = compare_lit(m, l, kViews[0], DrawMode::Shells);
        INFO("shells within " << shells.fraction_within << " max error " << shells.max_code_error);
        CHECK(shells.fraction_within >= 0.99);
    }
    // Control: the GPU with the sky's mean as a constant ambient misses the CPU's sky, so the
    // match above needs the normal-dependent terms.
    const Material m = test::random_material(kSize, kSize, BrdfModel::Diffuse, {2.5f, 1.2f, 0.f},
                                             false, 61u);
    Lighting flat = l;
    flat.environment = sh_constant(l.environment->coefficients[0] * 0.282094792f);
    const Match control = compare(gpu_render(m, flat, kViews[2], DrawMode::Parallax),
                                  render_rectified_lit(m, kViews[2], l));
    INFO("control within " << control.fraction_within);
    CHECK(control.fraction_within < 0.5);
}
