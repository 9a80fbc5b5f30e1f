// Layers beyond the window (docs/model.md): a capture window's layers hold the texels oblique
// rays meet outside the window, the model looks them up there, and the .lvst format stores them
// in an EXR data window larger than the display window.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>

#include <OpenImageIO/imageio.h>

#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/sampling.hpp>

using namespace lvst;
namespace fs = std::filesystem;

namespace {

// Three diffuse layers over an 8x6 window; the top layer holds 5 texels more on the left and 3
// above, the middle one 2 more on each side, the bottom the window. Kd.R encodes the texel's
// window position so lookups can be checked: Kd.R = 0.01 (x + 10) + 0.0001 (y + 10).
Material extended_material() {
    const std::vector<float> heights{4.f, 2.f, 0.f};
    const std::vector<TexelRect> extents{{-5, -3, 13, 9}, {-2, -2, 12, 10}, {0, 0, 8, 6}};
    Material m = Material::create(8, 6, BrdfModel::Diffuse, heights, false, extents);
    for (Layer& layer : m.layers) {
        const TexelRect& e = layer.extent;
        for (int y = e.y; y < e.y_end(); ++y)
            for (int x = e.x; x < e.x_end(); ++x) {
                const std::size_t t = e.index(x, y);
                layer.plane(Channel::KdR)[t] = 0.01f * float(x + 10) + 0.0001f * float(y + 10);
                layer.plane(Channel::KdG)[t] = 0.25f;
                layer.plane(Channel::KdB)[t] = 0.5f;
            }
    }
    // Top layer opaque, so a ray sees only its lookup.
    auto a = m.layers[0].plane(Channel::A);
    std::fill(a.begin(), a.end(), 0.f);
    return m;
}

fs::path scratch(const std::string& name) {
    const fs::path dir = fs::path(LVST_TEST_TMP) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

}  // namespace

TEST_CASE("a lookup beyond the window reads the texel the layer holds there", "[extents]") {
    const Material m = extended_material();
    validate(m, "test");
    CHECK(m.extends_beyond_window());
    CHECK(m.stored_texels() == 13u * 9 + 12u * 10 + 8u * 6);
    // View from theta 45 towards -x: t(wo) = (-1, 0), so the top layer (h 4) is met 4 texels
    // to the left of the pixel. Pixel (0, 2) therefore reads top-layer texel (-4, 2).
    const DirectionPair dirs{direction_from_degrees(0.f, 0.f), direction_from_degrees(45.f, 180.f)};
    EvalOptions options;
    options.shadows = false;
    const RayGeometry g = make_ray_geometry(dirs, options);
    const RayResult r = evaluate_ray(m, g, options, {0.f, 2.f});
    CHECK(r.valid);
    // Diffuse layer at normal light: radiance = Kd (cos = 1). Tolerance: float rounding of the
    // parallax shift (4 * tan 45 is 4 within 1e-6, the lerp weight error scales the 0.01 step).
    CHECK(r.radiance.r == Approx(0.01f * 6.f + 0.0001f * 12.f).margin(1e-5));
}

TEST_CASE("a lookup beyond what a layer holds clamps to its edge and is reported", "[extents]") {
    const Material m = extended_material();
    // Theta 60 towards -x: the top layer is met 4 tan 60 = 6.93 texels left; pixel (0, 2)
    // needs texel -6.93, beyond the top layer's first column (-5).
    const DirectionPair dirs{direction_from_degrees(0.f, 0.f), direction_from_degrees(60.f, 180.f)};
    EvalOptions options;
    options.shadows = false;
    const RayGeometry g = make_ray_geometry(dirs, options);
    const RayResult r = evaluate_ray(m, g, options, {0.f, 2.f});
    CHECK_FALSE(r.valid);
    CHECK(r.radiance.r == Approx(0.01f * 5.f + 0.0001f * 12.f).margin(1e-5));  // column -5
}

TEST_CASE("an extended material round-trips through the .lvst format bit-exactly", "[extents]") {
    Material m = extended_material();
    quantize_to_half(m);
    const fs::path dir = scratch("extents") / "m.lvst";
    write_material(m, dir);
    const Material back = read_material(dir);
    REQUIRE(back.layers.size() == m.layers.size());
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        CHECK(back.layers[l].extent == m.layers[l].extent);
        CHECK(back.layers[l].planes == m.layers[l].planes);
    }
    // Standard tools see the capture's window as the display window and the layer's extent
    // as the data window (starting at negative coordinates).
    auto in = OIIO::ImageInput::open((dir / "layer_00.exr").string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    CHECK(spec.full_width == 8);
    CHECK(spec.full_height == 6);
    CHECK(spec.x == -5);
    CHECK(spec.y == -3);
    CHECK(spec.width == 13);
    CHECK(spec.height == 9);
}

TEST_CASE("cropping to the window keeps exactly the window's texels", "[extents]") {
    const Material m = extended_material();
    const Material c = crop_to_window(m);
    validate(c, "cropped");
    CHECK_FALSE(c.extends_beyond_window());
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x)
                CHECK(c.layers[l].plane(Channel::KdR)[c.window().index(x, y)] ==
                      m.layers[l].plane(Channel::KdR)[m.layers[l].extent.index(x, y)]);
}

TEST_CASE("extents that miss the window or extend a tileable material are rejected",
          "[extents]") {
    const std::vector<float> heights{1.f, 0.f};
    const std::vector<TexelRect> grown{{-2, -2, 12, 10}, {0, 0, 8, 6}};
    CHECK_THROWS_AS(Material::create(8, 6, BrdfModel::Diffuse, heights, true, grown), InputError);
    const std::vector<TexelRect> short_of_window{{1, 0, 7, 6}, {0, 0, 8, 6}};
    CHECK_THROWS_AS(Material::create(8, 6, BrdfModel::Diffuse, heights, false, short_of_window),
                    InputError);
    Material m = extended_material();
    m.layers[1].planes[static_cast<int>(Channel::KdR)].pop_back();
    CHECK_THROWS_AS(validate(m, "test"), InputError);
}
