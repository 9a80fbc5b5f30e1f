// The GLSL library against the CPU model: a flat quad under OSMesa, seen through the
// shear-warp camera (an orthographic projection along wo onto the reference plane), must
// reproduce lvst::render_rectified pixel for pixel.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;
namespace fs = std::filesystem;

namespace {

struct Match {
    double fraction_within = 0.0;  // pixels whose three 8-bit sRGB codes are within 2
    int max_code_error = 0;
};

// The GPU's render of `gpu_material` against the CPU's of `m` (the same material except in
// the controls that check the comparison can fail).
Match compare_with_cpu(const Material& m, bool shadows, const DirectionPair& dirs,
                       TextureFormat format, DrawMode mode = DrawMode::Parallax,
                       bool cpu_shadows_differ = false, const Material* gpu_material = nullptr,
                       glm::vec3 ambient = glm::vec3(0.f)) {
    test::context();
    RendererOptions ro;
    ro.mode = mode;
    ro.shadows = shadows;
    ro.format = format;
    // render_rectified measures heights from the reference plane: put the quad there.
    ro.surface_height = 0.f;
    Renderer r(test::gl(), gpu_material ? *gpu_material : m, ro);
    r.set_mesh(make_plane());
    Light light;
    light.direction = dirs.wi;
    light.ambient = ambient;
    const std::vector<float> gpu =
        test::render(r, rectified_camera(dirs.wo), light, m.width, m.height);

    EvalOptions eo;
    eo.shadows = cpu_shadows_differ ? !shadows : shadows;
    eo.ambient = ambient;
    const RgbImage cpu = render_rectified(m, dirs, eo);
    Match result;
    std::size_t good = 0;
    for (int y = 0; y < m.height; ++y) {
        for (int x = 0; x < m.width; ++x) {
            // Framebuffer row y (bottom-up) is the ray through texel position (x, y).
            const float* g = gpu.data() + (static_cast<std::size_t>(y) * m.width + x) * 4;
            const float* c = cpu.pixel(x, y);
            int worst = 0;
            for (int k = 0; k < 3; ++k) {
                worst = std::max(worst,
                                 std::abs(int(linear_to_srgb8(g[k])) - int(linear_to_srgb8(c[k]))));
            }
            good += worst <= 2;
            result.max_code_error = std::max(result.max_code_error, worst);
        }
    }
    result.fraction_within = double(good) / double(m.texel_count());
    return result;
}

// Light and view pairs (theta, phi in degrees) from overhead to 65 degrees, chosen so that
// every layer's lookup moves by several texels and the shadows fall on other texels, and one
// view at 88 degrees, beyond the 85-degree cap on |t(wo)|.
const DirectionPair kPairs[] = {
    DirectionPair::from_degrees(0.f, 0.f, 0.f, 0.f),
    DirectionPair::from_degrees(35.f, 20.f, 50.f, 200.f),
    DirectionPair::from_degrees(60.f, 300.f, 25.f, 45.f),
    DirectionPair::from_degrees(15.f, 135.f, 65.f, 270.f),
    DirectionPair::from_degrees(40.f, 10.f, 88.f, 30.f),
};

}  // namespace

TEST_CASE("parallax layers on a flat quad match render_rectified", "[gl][render]") {
    // Tolerance: the GPU matches the CPU within 2/255 (8-bit sRGB) on >= 99% of pixels. The
    // remainder covers the GPU's own bilinear weights and transcendental functions (exp/log of
    // the lobe near a sharp highlight), which differ from the CPU's in the last bits.
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        for (const bool shadows : {true, false}) {
            const bool tileable = shadows;  // both wrap modes get exercised
            const Material m = test::random_material(24, 20, brdf, {2.5f, 1.2f, 0.f}, tileable,
                                                     shadows ? 7u : 11u);
            for (const DirectionPair& d : kPairs) {
                const Match r = compare_with_cpu(m, shadows, d, TextureFormat::Float);
                INFO("brdf " << brdf_model_name(brdf) << " shadows " << shadows << " wi (" << d.wi.x
                             << "," << d.wi.y << "," << d.wi.z << ") wo (" << d.wo.x << ","
                             << d.wo.y << "," << d.wo.z << ") within " << r.fraction_within
                             << " max error " << r.max_code_error);
                CHECK(r.fraction_within >= 0.99);
            }
        }
    }
}

TEST_CASE("every layer of a deep stack is composited and shadowed as on the CPU",
          "[gl][render]") {
    // The parallax shader composites layer by layer with constant indices (one call per layer
    // up to LVST_LAYER_COUNT), the shells with a loop: 9 layers, both draws, with the fitted
    // reading's correlated shadows; same tolerance as above.
    const std::vector<float> heights{4.f, 3.5f, 3.f, 2.5f, 2.f, 1.5f, 1.f, 0.5f, 0.f};
    Material m = test::random_material(24, 20, BrdfModel::Diffuse, heights, true, 41u);
    m.shadow_correlation = 4.f;
    // The shells skip texels that are all but transparent (a >= LVST_SHELL_ALPHA_CUTOFF,
    // 0.998) and with them those texels' reflection; over 8 layers of uniform random a, a
    // few pixels would hit it, so the test keeps a below.
    for (Layer& l : m.layers)
        for (float& a : l.plane(Channel::A)) a = std::min(a, 0.99f);
    for (const DirectionPair& d : kPairs) {
        const Match r = compare_with_cpu(m, true, d, TextureFormat::Float);
        INFO("wo (" << d.wo.x << "," << d.wo.y << "," << d.wo.z << ") within " << r.fraction_within
                    << " max error " << r.max_code_error);
        CHECK(r.fraction_within >= 0.99);
    }
    const Match shells =
        compare_with_cpu(m, true, kPairs[0], TextureFormat::Float, DrawMode::Shells);
    INFO("shells within " << shells.fraction_within << " max error " << shells.max_code_error);
    CHECK(shells.fraction_within >= 0.99);
    // Control: the bottom layer's light really passes through the eight above it; without
    // shadows the GPU's image does not match the CPU's.
    const Match control = compare_with_cpu(m, false, kPairs[1], TextureFormat::Float,
                                           DrawMode::Parallax, true);
    CHECK(control.fraction_within < 0.9);
}

TEST_CASE("ambient light through the layers above matches render_rectified", "[gl][render]") {
    // Same tolerance as above. Ambient 0.3 is what `lvst render` uses by default.
    const glm::vec3 ambient(0.3f);
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const Material m = test::random_material(24, 20, brdf, {2.5f, 1.2f, 0.f}, false, 17u);
        for (const DirectionPair& d : kPairs) {
            const Match r = compare_with_cpu(m, true, d, TextureFormat::Float, DrawMode::Parallax,
                                             false, nullptr, ambient);
            INFO("brdf " << brdf_model_name(brdf) << " within " << r.fraction_within);
            CHECK(r.fraction_within >= 0.99);
        }
        const Match shells = compare_with_cpu(m, true, kPairs[0], TextureFormat::Float,
                                              DrawMode::Shells, false, nullptr, ambient);
        CHECK(shells.fraction_within >= 0.99);
        // Control: the ambient term changes the image (so matching it means something):
        // on the CPU, a quarter of the pixels or more move by more than 2 codes.
        EvalOptions with;
        with.ambient = ambient;
        const RgbImage a = render_rectified(m, kPairs[1], with);
        const RgbImage b = render_rectified(m, kPairs[1], {});
        std::size_t moved = 0;
        for (std::size_t i = 0; i < a.rgb.size(); i += 3)
            moved += std::abs(int(linear_to_srgb8(a.rgb[i])) - int(linear_to_srgb8(b.rgb[i]))) > 2;
        CHECK(moved * 4 >= a.pixel_count());
    }
}

TEST_CASE("slab transmittance, correlated shadows, the particle phase and visible normals match "
          "render_rectified",
          "[gl][render]") {
    // Same tolerance as above; each reading alone and all four together.
    struct Reading {
        Transmittance transmittance;
        float correlation;
        float phase;
        float slope_variance;
    };
    const Reading readings[] = {{Transmittance::Slab, 0.f, 0.f, 0.f},
                                {Transmittance::Discrete, 4.f, 0.f, 0.f},
                                {Transmittance::Discrete, 0.f, 1.f, 0.f},
                                {Transmittance::Discrete, 0.f, 0.f, 0.3f},
                                {Transmittance::Slab, 8.f, 0.5f, 0.15f}};
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        for (const Reading& reading : readings) {
            Material m = test::random_material(24, 20, brdf, {2.5f, 1.2f, 0.f}, true, 29u);
            m.transmittance = reading.transmittance;
            m.shadow_correlation = reading.correlation;
            m.phase_weight = reading.phase;
            m.slope_variance = reading.slope_variance;
            INFO("brdf " << brdf_model_name(brdf) << " slab "
                         << (reading.transmittance == Transmittance::Slab) << " correlation "
                         << reading.correlation << " phase " << reading.phase
                         << " slope variance " << reading.slope_variance);
            for (const DirectionPair& d : kPairs) {
                const Match r = compare_with_cpu(m, true, d, TextureFormat::Float);
                CHECK(r.fraction_within >= 0.99);
            }
            const Match shells = compare_with_cpu(m, true, kPairs[0], TextureFormat::Float,
                                                  DrawMode::Shells);
            CHECK(shells.fraction_within >= 0.99);
            // Control: the GPU drawing the paper's reading of the same planes does not match.
            Material discrete = m;
            discrete.transmittance = Transmittance::Discrete;
            discrete.shadow_correlation = 0.f;
            discrete.phase_weight = 0.f;
            discrete.slope_variance = 0.f;
            const Match control = compare_with_cpu(m, true, kPairs[1], TextureFormat::Float,
                                                   DrawMode::Parallax, false, &discrete);
            CHECK(control.fraction_within < 0.9);
        }
    }
}

TEST_CASE("half-float texture arrays match the CPU model on a half-quantised material",
          "[gl][render]") {
    // .lvst files store half floats, so RGBA16F loses nothing once the material is quantised
    // the same way; same tolerance as above.
    Material m = test::random_material(16, 16, BrdfModel::Lafortune, {1.5f, 0.f}, true, 3u);
    quantize_to_half(m);
    const Match r = compare_with_cpu(m, true, kPairs[1], TextureFormat::Half);
    INFO("within " << r.fraction_within << " max error " << r.max_code_error);
    CHECK(r.fraction_within >= 0.99);
}

TEST_CASE("shells at normal view composite like the parallax layers", "[gl][render]") {
    // At wo = +Z every layer is seen at the same texel, so the shell copies stack exactly and
    // the blender's Ll_n + a_n * below must give the model's sum. Same tolerance as above.
    const Material m = test::random_material(16, 16, BrdfModel::Diffuse, {2.f, 1.f, 0.f}, true, 5u);
    const DirectionPair d = DirectionPair::from_degrees(40.f, 60.f, 0.f, 0.f);
    const Match r = compare_with_cpu(m, true, d, TextureFormat::Float, DrawMode::Shells);
    INFO("within " << r.fraction_within << " max error " << r.max_code_error);
    CHECK(r.fraction_within >= 0.99);
}

TEST_CASE("the quad comparison tells shadowed from unshadowed renders apart", "[gl][render]") {
    // Guards the test above against passing vacuously: with the GPU's shadows off and the
    // CPU's on, most pixels of a strongly attenuating material must differ by more than 2/255.
    const Material m =
        test::random_material(24, 20, BrdfModel::Diffuse, {2.5f, 1.2f, 0.f}, true, 7u);
    const Match r =
        compare_with_cpu(m, false, kPairs[1], TextureFormat::Float, DrawMode::Parallax, true);
    INFO("within " << r.fraction_within);
    CHECK(r.fraction_within < 0.5);
}

namespace {

// A capture window (not tileable) whose layers hold different amounts beyond it: the top layer
// (h = 3) 6 columns before the window and 4 after, 5 rows before and 6 after; the middle one
// (h = 1.5) 3 columns on each side and 3 rows after, none before; the bottom one (h = 0) only
// the window. Random parameters everywhere, so texels beyond the window differ from the
// window's edge.
Material extended_material(BrdfModel brdf, unsigned seed) {
    constexpr int w = 24, h = 20;
    const std::vector<TexelRect> extents{
        {-6, -5, w + 10, h + 11}, {-3, 0, w + 6, h + 3}, {0, 0, w, h}};
    return test::random_material(w, h, brdf, {3.f, 1.5f, 0.f}, false, seed, extents);
}

// Pixels whose CPU lookups all stay inside what the layers hold (render_rectified's mask).
std::size_t valid_pixels(const Material& m, const DirectionPair& d) {
    ValidityMask mask;
    render_rectified(m, d, EvalOptions{}, {}, &mask);
    return static_cast<std::size_t>(std::count(mask.begin(), mask.end(), std::uint8_t{1}));
}

// Oblique pairs whose view and shadow lookups leave the window by up to 4 texels on every
// side between them but stay inside every layer's extent (checked below with the CPU's mask).
const DirectionPair kInsideExtents[] = {
    DirectionPair::from_degrees(30.f, 90.f, 45.f, 60.f),
    DirectionPair::from_degrees(40.f, 45.f, 50.f, 120.f),
    DirectionPair::from_degrees(35.f, 150.f, 55.f, 160.f),
};
// Views so oblique that lookups go beyond the extents: t(wo) = (-1.3, -3.5) (past the top and
// middle layers' first rows) and (0.9, 2.6) (past their last rows), so both sides clamp.
const DirectionPair kBeyondExtents[] = {
    DirectionPair::from_degrees(20.f, 0.f, 75.f, 250.f),
    DirectionPair::from_degrees(30.f, 200.f, 70.f, 70.f),
};

}  // namespace

TEST_CASE("layers held beyond the window match render_rectified where lookups leave the window",
          "[gl][render][extents]") {
    // Same tolerance as the tileable case: 2/255 on >= 99% of pixels (measured: all pixels,
    // largest difference 1 code). The layers' extents differ, so this needs each layer at its
    // own offset in the shared texture array and the shaders' lvst_extent mapping.
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const Material m = extended_material(brdf, brdf == BrdfModel::Diffuse ? 31u : 37u);
        const Material window = crop_to_window(m);
        for (const DirectionPair& d : kInsideExtents) {
            INFO("brdf " << brdf_model_name(brdf) << " wi (" << d.wi.x << "," << d.wi.y << ","
                         << d.wi.z << ") wo (" << d.wo.x << "," << d.wo.y << "," << d.wo.z << ")");
            // The pair is what it claims: inside the extents, outside the window.
            REQUIRE(valid_pixels(m, d) == m.texel_count());
            REQUIRE(valid_pixels(window, d) < m.texel_count() * 9 / 10);  // >= a tenth leave
            for (const bool shadows : {true, false}) {
                const Match r = compare_with_cpu(m, shadows, d, TextureFormat::Float);
                INFO("shadows " << shadows << " within " << r.fraction_within << " max error "
                                << r.max_code_error);
                CHECK(r.fraction_within >= 0.99);
            }
        }
    }
}

TEST_CASE("lookups beyond every layer's extent clamp to that layer's edge on GPU and CPU alike",
          "[gl][render][extents]") {
    // The GPU clamps to the union of the extents (CLAMP_TO_EDGE) and the edge padding of each
    // layer's slices turns that into a clamp to the layer's own extent, as the CPU does.
    // Same tolerance as above.
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const Material m = extended_material(brdf, 41u);
        for (const DirectionPair& d : kBeyondExtents) {
            INFO("brdf " << brdf_model_name(brdf) << " wo (" << d.wo.x << "," << d.wo.y << ","
                         << d.wo.z << ")");
            // The clamp is exercised: at least a tenth of the pixels look beyond the extents.
            REQUIRE(valid_pixels(m, d) < m.texel_count() * 9 / 10);
            const Match r = compare_with_cpu(m, true, d, TextureFormat::Float);
            INFO("within " << r.fraction_within << " max error " << r.max_code_error);
            CHECK(r.fraction_within >= 0.99);
        }
    }
}

TEST_CASE("half-float textures of an extended material match the CPU on its quantised copy",
          "[gl][render][extents]") {
    // RGBA16F holds exactly what .lvst files store (data windows beyond the display window
    // included). Same tolerance as above.
    Material m = extended_material(BrdfModel::Lafortune, 43u);
    quantize_to_half(m);
    const Match r = compare_with_cpu(m, true, kInsideExtents[1], TextureFormat::Half);
    INFO("within " << r.fraction_within << " max error " << r.max_code_error);
    CHECK(r.fraction_within >= 0.99);
}

TEST_CASE("the extended-material comparison sees the texels beyond the window",
          "[gl][render][extents]") {
    // Guards the tests above against passing vacuously: the GPU drawing the material cut to
    // its window (so its lookups clamp at the window's edge) must miss the CPU's render of the
    // full material on many pixels.
    const Material m = extended_material(BrdfModel::Diffuse, 31u);
    const Material window = crop_to_window(m);
    const Match r = compare_with_cpu(m, true, kInsideExtents[2], TextureFormat::Float,
                                     DrawMode::Parallax, false, &window);
    INFO("within " << r.fraction_within);
    CHECK(r.fraction_within < 0.8);
}

TEST_CASE("exported PNG materials render on the GPU like the CPU renders the original",
          "[gl][render][export]") {
    // What `lvst export` writes, loaded as an engine would (read_material, then the renderer's
    // float textures), against the CPU's render of the material it was exported from. png16
    // grids (1/65535 of each channel's range) are finer than half floats: the tolerance of the
    // comparisons above. png8 grids (1/255 of the range; here every channel spans its whole
    // range from texel to texel) move some pixels by a code more: measured 99.6-100% within 2
    // codes; the bound leaves room for the GPU's own rounding.
    const fs::path dir = fs::path(LVST_TEST_TMP) / "gl_export";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Material m =
        test::random_material(24, 20, BrdfModel::Lafortune, {2.5f, 1.2f, 0.f}, false, 7u);
    for (PlaneEncoding e : {PlaneEncoding::Png16, PlaneEncoding::Png8}) {
        const fs::path folder = dir / (std::string(plane_encoding_name(e)) + ".lvst");
        write_material(m, folder, e);
        const Material exported = read_material(folder);
        for (const DirectionPair& d : kPairs) {
            const Match r = compare_with_cpu(m, true, d, TextureFormat::Float, DrawMode::Parallax,
                                             false, &exported);
            INFO(plane_encoding_name(e) << " within " << r.fraction_within << " max error "
                                        << r.max_code_error);
            CHECK(r.fraction_within >= (e == PlaneEncoding::Png16 ? 0.99 : 0.98));
        }
    }
}
