// Level of detail: the coverage-preserving mip levels and the collapsed layer of
// lvst/runtime/gl/layer_mips.hpp (no GL), and the GLSL library's LVST_LOD draws of a minified
// material against a supersampled render of the full evaluation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/gl/layer_mips.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;

namespace {

// The w x h box mean of a (w f) x (h f) image of `channels` floats per pixel (OpenCV's area
// resampling is exactly that for a whole factor).
std::vector<float> box_mean(std::vector<float> image, int w, int h, int f, int channels) {
    const cv::Mat source(h * f, w * f, CV_32FC(channels), image.data());
    cv::Mat small;
    cv::resize(source, small, cv::Size(w, h), 0.0, 0.0, cv::INTER_AREA);
    const float* p = small.ptr<float>();
    return std::vector<float>(p, p + std::size_t(w) * std::size_t(h) * std::size_t(channels));
}
std::vector<float> box_mean_rgb(const std::vector<float>& rgb, int w, int h, int f) {
    return box_mean(rgb, w, h, f, 3);
}

float max_abs_difference(const std::vector<float>& a, const std::vector<float>& b) {
    REQUIRE(a.size() == b.size());
    float worst = 0.f;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
    return worst;
}

std::vector<float> box_mean_rgba(const std::vector<float>& rgba, int w, int h, int f) {
    return box_mean(rgba, w, h, f, 4);
}

// RMS difference in 8-bit sRGB codes over the pixels the opaque mesh covers entirely in both
// (alpha 0), and how many there are.
std::pair<double, std::size_t> interior_rms(const std::vector<float>& a,
                                            const std::vector<float>& b) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i + 3 < a.size(); i += 4) {
        if (a[i + 3] > 1e-3f || b[i + 3] > 1e-3f) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = double(linear_to_srgb8(a[i + c])) - double(linear_to_srgb8(b[i + c]));
            sum += d * d;
        }
        ++n;
    }
    return {n ? std::sqrt(sum / double(3 * n)) : 0.0, n};
}

}  // namespace

TEST_CASE(
    "every mip level of the layers composites, seen from above, to the mean of the "
    "texels under it",
    "[gl][lod]") {
    // Per-texel random parameters: the hardest case for filtering, every texel different.
    const Material m = test::random_material(32, 32, BrdfModel::Diffuse, {2.f, 1.f, 0.f}, true, 7);
    const std::vector<LayerSliceLevel> levels = layer_lod_levels(m, true);
    REQUIRE(levels.size() == 6);  // 32, 16, 8, 4, 2, 1
    const int spl = slices_per_layer(m.brdf);
    const std::vector<float> top0 = top_view_albedo(levels[0], 0, 3, spl);
    for (std::size_t l = 1; l < levels.size(); ++l) {
        const int f = 1 << l;
        REQUIRE(levels[l].width == 32 / f);
        REQUIRE(levels[l].slice_count() == 4 * spl);  // three layers and the collapsed one
        const std::vector<float> expected = box_mean_rgb(top0, 32 / f, 32 / f, f);
        INFO("level " << l);
        // Exact up to float sums of up to 1024 terms and the 1e-6 weight floor that keeps
        // hidden footprints defined: 1e-4 of albedos below 1.8.
        CHECK(max_abs_difference(top_view_albedo(levels[l], 0, 3, spl), expected) < 1e-4f);
        // The collapsed layer is the same composite, as one layer.
        CHECK(max_abs_difference(top_view_albedo(levels[l], 3, 1, spl), expected) < 1e-4f);
    }
    CHECK(max_abs_difference(top_view_albedo(levels[0], 3, 1, spl), top0) < 1e-5f);

    // The control: averaging every channel on its own (what glGenerateMipmap does) breaks the
    // property by far more than the tolerance above.
    LayerSliceLevel naive{16, 16, {}};
    naive.rgba.assign(levels[1].rgba.size() / 4 * 3, 0.f);  // three layers, no collapsed one
    for (int s = 0; s < 3 * spl; ++s)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                for (int c = 0; c < 4; ++c)
                    naive.slice(s)[(std::size_t(y / 2) * 16 + std::size_t(x / 2)) * 4 + c] +=
                        0.25f * levels[0].slice(s)[(std::size_t(y) * 32 + std::size_t(x)) * 4 + c];
    CHECK(max_abs_difference(top_view_albedo(naive, 0, 3, spl), box_mean_rgb(top0, 16, 16, 2)) >
          0.01f);
}

TEST_CASE("the collapsed layer carries the light its stack lets through to what it shows",
          "[gl][lod]") {
    // Top layer: half transparent everywhere, black; bottom layer: grey. Seen from above the
    // bottom shows through T = 0.5, and a light from above or at an angle reaches it through
    // the same 0.5 (a uniform layer shadows alike from every direction).
    const std::vector<float> heights{1.f, 0.f};
    Material m = Material::create(8, 8, BrdfModel::Diffuse, heights, true);
    for (std::size_t t = 0; t < m.layers[0].texel_count(); ++t) {
        m.layers[0].plane(Channel::A)[t] = 0.5f;
        for (const Channel c : {Channel::KdR, Channel::KdG, Channel::KdB}) {
            m.layers[0].plane(c)[t] = 0.f;
            m.layers[1].plane(c)[t] = 0.4f;
        }
    }
    const std::vector<LayerSliceLevel> levels = layer_lod_levels(m, true);
    const float* collapsed0 = levels[0].slice(2 * 2);
    const float* collapsed1 = levels[0].slice(2 * 2 + 1);
    for (std::size_t t = 0; t < levels[0].texel_count(); ++t) {
        CHECK(collapsed0[t * 4] == Approx(0.2f).margin(1e-6));      // 0.5 * 0.4
        CHECK(collapsed1[t * 4 + 3] == Approx(0.5f).margin(1e-4));  // from above
        CHECK(collapsed0[t * 4 + 3] == Approx(0.5f).margin(1e-4));  // oblique
    }

    // An opaque top layer hides everything below: the collapsed layer is the top layer, lit
    // fully.
    for (std::size_t t = 0; t < m.layers[0].texel_count(); ++t) {
        m.layers[0].plane(Channel::A)[t] = 0.f;
        m.layers[0].plane(Channel::KdR)[t] = 0.3f;
    }
    const std::vector<LayerSliceLevel> opaque = layer_lod_levels(m, true);
    for (std::size_t t = 0; t < opaque[0].texel_count(); ++t) {
        CHECK(opaque[0].slice(4)[t * 4] == Approx(0.3f).margin(1e-6));
        CHECK(opaque[0].slice(4)[t * 4 + 1] == Approx(0.f).margin(1e-6));
        CHECK(opaque[0].slice(5)[t * 4 + 3] == Approx(1.f).margin(1e-4));
    }
}

TEST_CASE(
    "a minified material draws closer to the supersampled full evaluation with level "
    "of detail than without, and a magnified one as before",
    "[gl][lod]") {
    test::context();
    const Material m = test::random_material(32, 32, BrdfModel::Diffuse, {2.f, 1.f, 0.f}, true, 11);
    Light light;
    light.direction = direction_from_degrees(40.f, 200.f);
    constexpr int kSize = 64, kSuper = 8;

    for (const DrawMode mode : {DrawMode::Parallax, DrawMode::Shells}) {
        INFO((mode == DrawMode::Parallax ? "parallax" : "shells"));
        RendererOptions full;
        full.mode = mode;
        full.level_of_detail = false;
        RendererOptions mips_only = full;
        mips_only.level_of_detail = true;  // the default: the mip levels alone
        RendererOptions lod = mips_only;
        lod.collapse_pixels = 1.f;  // and the collapsed layer

        // 16 x 16 tiles of 32 texels on a plane seen at 50 degrees, framed in 64 x 64 pixels:
        // 8 or more texels per pixel.
        Renderer r(test::gl(), m, full);
        r.set_mesh(make_plane({16.f, 16.f}));
        const Camera far = orbit_camera(bounding_sphere(make_plane()), 50.f, 30.f, 0.f, 1.f);
        const std::vector<float> reference = box_mean_rgba(
            test::render(r, far, light, kSize * kSuper, kSize * kSuper), kSize, kSize, kSuper);
        const std::vector<float> plain = test::render(r, far, light, kSize, kSize);
        r.set_options(lod);
        const std::vector<float> with_lod = test::render(r, far, light, kSize, kSize);
        r.set_options(mips_only);
        const std::vector<float> with_mips = test::render(r, far, light, kSize, kSize);

        const auto [e_plain, covered] = interior_rms(plain, reference);
        const double e_lod = interior_rms(with_lod, reference).first;
        const double e_mips = interior_rms(with_mips, reference).first;
        INFO("RMS codes against the supersampled render: full " << e_plain << ", LOD " << e_lod
                                                                << ", mips only " << e_mips);
        REQUIRE(covered > kSize * kSize / 4);
        // Without mips each pixel reads one random texel of the 64 under it: the aliasing is
        // the spread of the texels (here 10+ codes). The filtered levels must remove most of
        // it: half the error at most, the collapsed layer included.
        CHECK(e_lod < 0.5 * e_plain);
        CHECK(e_mips < 0.5 * e_plain);
        // The collapsed layer does take over here (measured 2.5 and 6.2 codes RMS from the mips
        // alone, parallax and shells),
        // so the bound above covers it and not the mips twice.
        CHECK(interior_rms(with_lod, with_mips).first > 0.5);

        // Magnified (a quarter texel per pixel): level 0 and every layer, as without LOD.
        r.set_mesh(make_plane());
        const Camera near = orbit_camera(bounding_sphere(make_plane()), 50.f, 30.f, 0.f, 1.f);
        r.set_options(full);
        const std::vector<float> near_full = test::render(r, near, light, 128, 128);
        for (const RendererOptions& o : {mips_only, lod}) {
            INFO("collapse_pixels " << o.collapse_pixels);
            r.set_options(o);
            const std::vector<float> near_lod = test::render(r, near, light, 128, 128);
            // One code: the same lookups, evaluated by a program compiled with other switches.
            CHECK(interior_rms(near_lod, near_full).first < 0.5);
            int worst = 0;
            for (std::size_t i = 0; i < near_lod.size(); ++i)
                worst = std::max(worst, std::abs(int(linear_to_srgb8(near_lod[i])) -
                                                 int(linear_to_srgb8(near_full[i]))));
            CHECK(worst <= 1);
        }
    }
}

TEST_CASE(
    "level of detail stores a third more for the levels, and the collapsed layer only "
    "where it is asked for",
    "[gl][lod]") {
    test::context();
    const Material m =
        test::random_material(64, 64, BrdfModel::Diffuse, {3.f, 2.f, 1.f, 0.f}, true, 3);
    const MaterialTextures plain(test::gl(), m, TextureFormat::Half, nullptr, LayerLevels::Base);
    const MaterialTextures mips(test::gl(), m, TextureFormat::Half, nullptr, LayerLevels::Mips);
    const MaterialTextures collapsed(test::gl(), m, TextureFormat::Half, nullptr,
                                     LayerLevels::MipsAndCollapsed);
    // 4 layers x 2 slices x 64 x 64 texels x 8 bytes (RGBA16F).
    CHECK(plain.layer_levels() == 1);
    CHECK(plain.layer_bytes() == 4u * 2u * 4096u * 8u);
    // The levels 64, 32, ..., 1: 5461 texels per slice instead of 4096.
    CHECK(mips.layer_levels() == 7);
    CHECK(mips.layer_bytes() == 4u * 2u * 5461u * 8u);
    // And one more layer.
    CHECK(collapsed.layer_levels() == 7);
    CHECK(collapsed.layer_bytes() == 5u * 2u * 5461u * 8u);
    // The renderer holds the collapsed layer only with collapse_pixels > 0.
    RendererOptions o;
    o.format = TextureFormat::Half;
    REQUIRE(o.level_of_detail);
    REQUIRE(o.collapse_pixels == 0.f);
    Renderer r(test::gl(), m, o);
    CHECK(r.layer_bytes() == mips.layer_bytes());
    o.collapse_pixels = 1.f;
    r.set_options(o);
    CHECK(r.layer_bytes() == collapsed.layer_bytes());
}
