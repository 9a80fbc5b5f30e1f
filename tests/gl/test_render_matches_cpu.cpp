// The GLSL library against the CPU model: a flat quad under OSMesa, seen through the
// shear-warp camera (an orthographic projection along wo onto the reference plane), must
// reproduce lvst::render_rectified pixel for pixel.
#include <catch2/catch.hpp>

#include <cstdlib>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;

namespace {

struct Match {
    double fraction_within = 0.0;  // pixels whose three 8-bit sRGB codes are within 2
    int max_code_error = 0;
};

Match compare_with_cpu(const Material& m, bool shadows, const DirectionPair& dirs,
                       TextureFormat format, DrawMode mode = DrawMode::Parallax,
                       bool cpu_shadows_differ = false) {
    test::context();
    RendererOptions ro;
    ro.mode = mode;
    ro.shadows = shadows;
    ro.format = format;
    Renderer r(m, ro);
    r.set_mesh(make_plane());
    Light light;
    light.direction = dirs.wi;
    const std::vector<float> gpu =
        test::render(r, rectified_camera(dirs.wo), light, m.width, m.height);

    EvalOptions eo;
    eo.shadows = cpu_shadows_differ ? !shadows : shadows;
    const RgbImage cpu = render_rectified(m, dirs, eo, 1);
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
    // Tolerance from the issue: within 2/255 (8-bit sRGB) on >= 99% of pixels. The remainder
    // covers the GPU's own bilinear weights and transcendental functions (exp/log of the lobe
    // near a sharp highlight), which differ from the CPU's in the last bits.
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
