// Rendering on curved meshes: tiling without seams, and fins adding silhouette coverage.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;

namespace {

constexpr int kSize = 128;

float luminance(const std::vector<float>& img, int x, int y) {
    const float* p = img.data() + (static_cast<std::size_t>(y) * kSize + x) * 4;
    return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
}

struct SeamRatios {
    double across_u = 0.0;  // mean gradient across the u = 0 border / mean interior gradient
    double across_v = 0.0;  // the same for the v = 1 border
};

// The cylinder of radius 1 around +Z seen orthographically from +X, 2.2 units across: screen x
// is world +Y, screen y world +Z. The mesh's own uv seam (u = 0 = 6 at phi = 0) falls between
// columns 63 and 64 and the tile border v = 1 (z = 0) between rows 63 and 64. Gradients are
// measured in the middle of the cylinder (|y| < 0.5, |z| < 0.9) where foreshortening is mild.
SeamRatios seam_ratios(const Material& m) {
    test::context();
    RendererOptions ro;
    ro.mode = DrawMode::Parallax;
    Renderer r(test::gl(), m, ro);
    r.set_mesh(make_cylinder({6.f, 2.f}, 96, 8));
    Light light;
    light.direction = glm::normalize(glm::vec3{1.f, 0.3f, 0.5f});
    const Camera cam =
        orthographic_camera({1.f, 0.f, 0.f}, {0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, 1.1f, 1.f, 4.f);
    const std::vector<float> img = test::render(r, cam, light, kSize, kSize);
    const int c0 = 35, c1 = 92, r0 = 11, r1 = 116, border = 63;
    double bu = 0, iu = 0, bv = 0, iv = 0;
    int nbu = 0, niu = 0, nbv = 0, niv = 0;
    for (int y = r0; y <= r1; ++y) {
        for (int x = c0; x <= c1; ++x) {
            const double gx = std::fabs(luminance(img, x + 1, y) - luminance(img, x, y));
            const double gy = std::fabs(luminance(img, x, y + 1) - luminance(img, x, y));
            (x == border ? bu : iu) += gx;
            (x == border ? nbu : niu) += 1;
            (y == border ? bv : iv) += gy;
            (y == border ? nbv : niv) += 1;
        }
    }
    return {(bu / nbu) / (iu / niu), (bv / nbv) / (iv / niv)};
}

}  // namespace

TEST_CASE("a tiled material shows no seam at the tile borders of a cylinder", "[gl][render]") {
    // The requirement: the gradient across a border within 1.25x of the interior's. The
    // material is smooth across its own borders, so any excess comes from the renderer
    // (wrap mode, texel centres, tangent frame at the mesh seam).
    const Material m = test::smooth_tileable_material(16, 16);
    const SeamRatios s = seam_ratios(m);
    INFO("across u border " << s.across_u << ", across v border " << s.across_v);
    CHECK(s.across_u <= 1.25);
    CHECK(s.across_v <= 1.25);

    // The measure does see a seam: the same material drawn without wrapping (clamped at its
    // borders) must fail it.
    Material clamped = m;
    clamped.tileable = false;
    const SeamRatios c = seam_ratios(clamped);
    INFO("clamped: across u " << c.across_u << ", across v " << c.across_v);
    CHECK(std::max(c.across_u, c.across_v) > 1.25);
}

TEST_CASE("fins add coverage outside the sphere's silhouette, and only with fins on",
          "[gl][render]") {
    test::context();
    constexpr int n = 96;
    const Material m =
        test::random_material(16, 16, BrdfModel::Diffuse, {3.f, 1.5f, 0.f}, true, 9u);
    const MeshData sphere = make_sphere({4.f, 2.f}, 64, 32);
    // Orthographic view from the side: every silhouette point is seen at grazing incidence.
    const Camera cam = orthographic_camera({1.f, 0.f, 0.2f}, {0.f, 0.f, 0.f},
                                           default_up({1.f, 0.f, 0.2f}), 1.5f, 1.f, 4.f);
    Light light;
    light.direction = glm::normalize(glm::vec3{1.f, 0.5f, 0.6f});
    RendererOptions ro;
    ro.mode = DrawMode::Diffuse;
    Renderer r(test::gl(), m, ro);
    r.set_mesh(sphere);
    const std::vector<float> base = test::render(r, cam, light, n, n);
    ro.mode = DrawMode::Parallax;
    r.set_options(ro);
    const std::vector<float> no_fins = test::render(r, cam, light, n, n);
    ro.fins = true;
    r.set_options(ro);
    const std::vector<float> fins = test::render(r, cam, light, n, n);

    // Outside = more than one pixel away from every pixel the bare sphere covers (alpha holds
    // transmittance: 0 on the sphere, 1 on the background).
    const auto covered = [&](const std::vector<float>& img, int x, int y, float min_coverage) {
        return 1.f - img[(static_cast<std::size_t>(y) * n + x) * 4 + 3] > min_coverage;
    };
    int base_pixels = 0, outside_fins = 0, outside_no_fins = 0;
    for (int y = 1; y + 1 < n; ++y) {
        for (int x = 1; x + 1 < n; ++x) {
            bool near_base = false;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) near_base |= covered(base, x + dx, y + dy, 0.5f);
            base_pixels += covered(base, x, y, 0.5f);
            if (near_base) continue;
            // 2% coverage: well above float noise, well below what a fin texel leaves.
            outside_fins += covered(fins, x, y, 0.02f);
            outside_no_fins += covered(no_fins, x, y, 0.02f);
        }
    }
    // The sphere (radius 1 in a 3-unit window) covers about pi (n/3)^2 pixels.
    const double expected_base = 3.14159 * (n / 3.0) * (n / 3.0);
    INFO("base " << base_pixels << " outside with fins " << outside_fins << " without "
                 << outside_no_fins);
    CHECK(std::fabs(base_pixels - expected_base) < 0.05 * expected_base);
    CHECK(outside_no_fins == 0);
    // The fins stand 3 texels (~0.23 units, ~7 pixels) above the surface; require at least a
    // one-pixel ring around the silhouette's circumference (2 pi 32 ~ 200 pixels).
    CHECK(outside_fins >= 200);
}

TEST_CASE("shells by alpha-to-coverage approximate the ordered blend", "[gl][render]") {
    // Alpha-to-coverage quantises each shell's opacity to the sample count, and the driver's
    // sample masks for similar alphas are the same samples on every shell (not independent),
    // so lower shells are under-represented: it matches the exact ordered blend only roughly.
    // Bound: mean absolute difference below 25% of the mean radiance with 4x MSAA (measured
    // 16% on llvmpipe); a broken path (nothing drawn, wrong premultiplication) is far above.
    test::context();
    const Material m =
        test::random_material(16, 16, BrdfModel::Diffuse, {2.f, 1.f, 0.f}, true, 13u);
    const DirectionPair d = DirectionPair::from_degrees(30.f, 40.f, 35.f, 250.f);
    Light light;
    light.direction = d.wi;
    RendererOptions ro;
    ro.mode = DrawMode::Shells;
    Renderer r(test::gl(), m, ro);
    r.set_mesh(make_plane());
    const Camera cam = rectified_camera(d.wo);
    const std::vector<float> blend = test::render(r, cam, light, 64, 64, 4);
    ro.shell_coverage = true;
    r.set_options(ro);
    const std::vector<float> coverage = test::render(r, cam, light, 64, 64, 4);
    double diff = 0.0, mean = 0.0;
    for (std::size_t i = 0; i < blend.size(); i += 4) {
        for (int c = 0; c < 3; ++c) {
            diff += std::fabs(blend[i + c] - coverage[i + c]);
            mean += blend[i + c];
        }
    }
    INFO("mean |difference| / mean radiance = " << diff / mean);
    CHECK(mean > 0.0);
    CHECK(diff / mean < 0.25);
}

TEST_CASE("shells drawn one layer per draw are the instanced draw's image", "[gl][render]") {
    // The same shading with the layer index a constant instead of a flat varying, drawn in the
    // same order (bottom first) and blended alike: the same image up to how the compiler
    // orders the operations. Bound: 1 code of 8-bit sRGB on every pixel.
    test::context();
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        INFO("brdf " << brdf_model_name(brdf));
        Material m = test::random_material(16, 16, brdf, {3.f, 2.f, 1.f, 0.f}, true, 19u);
        m.phase_weight = 0.3f;  // every part of the reading
        m.slope_variance = 0.16f;
        m.shadow_correlation = 8.f;
        RendererOptions ro;
        ro.mode = DrawMode::Shells;
        Renderer r(test::gl(), m, ro);
        r.set_mesh(make_sphere({2.f, 1.f}, 64, 32));
        Light light;
        light.direction = direction_from_degrees(50.f, 30.f);
        light.ambient = glm::vec3(0.1f);
        const Camera cam = orbit_camera(bounding_sphere(make_sphere()), 60.f, -90.f, 2.6f, 1.f);
        const std::vector<float> per_layer = test::render(r, cam, light, 96, 96);
        ro.shell_instancing = true;
        r.set_options(ro);
        const std::vector<float> instanced = test::render(r, cam, light, 96, 96);
        int worst = 0, lit = 0;
        for (std::size_t i = 0; i < per_layer.size(); i += 4) {
            for (int c = 0; c < 3; ++c) {
                const int a = linear_to_srgb8(per_layer[i + c]);
                worst = std::max(worst, std::abs(a - int(linear_to_srgb8(instanced[i + c]))));
                lit += a > 8;
            }
        }
        INFO("largest difference " << worst << " codes");
        CHECK(lit > 96 * 96 / 2);  // the sphere is drawn and lit
        CHECK(worst <= 1);
    }
}

namespace {

// One layered material with the same parameters in every texel and the reading of a fitted
// volume (particle phase, visible normals): what it shows on a sphere varies only with the
// directions, so any step in a profile across the sphere is the shading's.
Material uniform_volume() {
    const std::vector<float> heights{2.f, 1.f, 0.f};
    Material m = Material::create(8, 8, BrdfModel::Diffuse, heights, true);
    m.phase_weight = 0.5f;
    m.slope_variance = 0.2f;
    m.shadow_correlation = 4.f;
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& l = m.layers[n];
        const bool bottom = n + 1 == m.layer_count();
        for (std::size_t t = 0; t < l.texel_count(); ++t) {
            l.plane(Channel::KdR)[t] = l.plane(Channel::KdG)[t] = l.plane(Channel::KdB)[t] = 0.4f;
            l.plane(Channel::A)[t] = bottom ? 0.f : 0.6f;
            l.plane(Channel::Ld)[t] = 0.02f;
        }
    }
    return m;
}

// The luminance along the sphere's equator, seen orthographically from +X (screen x is world
// +Y) and lit from +Y: the terminator runs down the middle column. Rows bottom-up.
std::vector<float> equator_profile(const Material& m, DrawMode mode, int n) {
    test::context();
    RendererOptions ro;
    ro.mode = mode;
    Renderer r(test::gl(), m, ro);
    r.set_mesh(make_sphere({4.f, 2.f}, 128, 64));
    Light light;
    light.direction = {0.f, 1.f, 0.f};
    const Camera cam =
        orthographic_camera({1.f, 0.f, 0.f}, {0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, 1.1f, 1.f, 4.f);
    const std::vector<float> img = test::render(r, cam, light, n, n);
    std::vector<float> row(static_cast<std::size_t>(n));
    for (int x = 0; x < n; ++x) {
        const float* p = img.data() + (static_cast<std::size_t>(n / 2) * n + x) * 4;
        row[static_cast<std::size_t>(x)] = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
    }
    return row;
}

}  // namespace

TEST_CASE("a lit sphere shades across its terminator without a step in parallax and shells",
          "[gl][render]") {
    // The plain diffuse render falls to 0 at the terminator as N.L does. The layered model is
    // lit at grazing light as at its theta cap (parallax, shadows and slab exponents stop
    // growing there), so cutting the light at the local horizon left a straight edge. The
    // requirement: over the 12 pixels past the terminator (the sphere is 116 pixels across,
    // the theta cap's 5 degrees about 5 of them) the brightness rises monotonically and no
    // neighbouring pair carries more than a quarter of the rise; a cut carries nearly all of it.
    constexpr int n = 128;
    const Material m = uniform_volume();
    const int mid = n / 2;
    for (const DrawMode mode : {DrawMode::Parallax, DrawMode::Shells, DrawMode::Diffuse}) {
        const std::vector<float> row = equator_profile(m, mode, n);
        const int x0 = mid - 3, x1 = mid + 12;  // dark side (0) to well into the light
        const float rise = row[static_cast<std::size_t>(x1)] - row[static_cast<std::size_t>(x0)];
        float largest = 0.f, fall = 0.f;
        std::string profile;
        for (int x = x0; x < x1; ++x) {
            const float d = row[static_cast<std::size_t>(x + 1)] - row[static_cast<std::size_t>(x)];
            largest = std::max(largest, d);
            fall = std::max(fall, -d);
            profile += std::to_string(row[static_cast<std::size_t>(x)]) + " ";
        }
        INFO("mode " << static_cast<int>(mode) << ": profile " << profile << "rise " << rise
                     << ", largest step " << largest << ", largest fall " << fall);
        CHECK(rise > 0.05f);
        CHECK(largest <= 0.25f * rise);
        CHECK(fall <= 1e-3f * rise + 1e-5f);
    }
}
