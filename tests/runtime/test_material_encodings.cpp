// Quantised plane encodings of the material folder (docs/format.md, Plane encodings) and
// `lvst export`: what an engine loads as 8- or 16-bit PNGs reads back within half a grid step of
// every channel's range, keeps the extremes exact, is stable under a second export, and a
// damaged export is one clear error naming the file.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/error.hpp>

#include "fit/cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::test_cli;

namespace {

// A capture-window material (layers beyond the window) with every channel varied; the top
// layer has fully transparent texels, the bottom is opaque, exponents span 1-3000.
Material varied_material(BrdfModel brdf) {
    const float heights[] = {2.f, 1.f, 0.f};
    const TexelRect extents[] = {{-3, -2, 15, 12}, {-1, -1, 11, 10}, {0, 0, 9, 8}};
    Material m = Material::create(9, 8, brdf, heights, false, extents);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        for (int c = 0; c < m.channels(); ++c) {
            const auto ch = static_cast<Channel>(c);
            for (float& v : layer.plane(ch)) {
                const float x = u(rng);
                v = ch == Channel::Nx || ch == Channel::Ny ? 0.6f * (x - 0.5f)
                    : ch == Channel::K                    ? std::exp(8.f * x)
                    : ch == Channel::Cz                   ? 0.1f + 0.9f * x
                    : ch == Channel::Cx || ch == Channel::Cy ? -x
                                                              : 1.5f * x;
            }
        }
        auto a = layer.plane(Channel::A);
        for (std::size_t t = 0; t < a.size(); ++t)
            a[t] = l + 1 == m.layers.size() ? 0.f : (t % 5 == 0 ? 1.f : std::min(a[t], 1.f));
    }
    m.surface_height = 0.5f;
    m.fit.source = "unit test";
    return m;
}

struct Range {
    float lo, hi;
};
Range range_of(std::span<const float> p) {
    const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
    return {*lo, *hi};
}

}  // namespace

TEST_CASE("quantised PNG planes read back within half a step of each channel's range",
          "[io][export]") {
    const fs::path dir = scratch_dir("encodings", "roundtrip");
    for (BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune})
        for (PlaneEncoding e : {PlaneEncoding::Png8, PlaneEncoding::Png16}) {
            INFO(brdf_model_name(brdf) << " " << plane_encoding_name(e));
            const Material m = varied_material(brdf);
            const fs::path folder = dir / (std::string(plane_encoding_name(e)) + ".lvst");
            write_material(m, folder, e);
            PlaneEncoding read_as = PlaneEncoding::ExrHalf;
            const Material back = read_material(folder, &read_as);
            REQUIRE(read_as == e);
            REQUIRE(back.layer_count() == m.layer_count());
            REQUIRE(back.surface_height == m.surface_height);
            REQUIRE(back.fit.source == "unit test");
            const double steps = e == PlaneEncoding::Png8 ? 255.0 : 65535.0;
            for (std::size_t l = 0; l < m.layers.size(); ++l) {
                REQUIRE(back.layers[l].height == m.layers[l].height);
                REQUIRE(back.layers[l].extent == m.layers[l].extent);
                for (int c = 0; c < m.channels(); ++c) {
                    const auto ch = static_cast<Channel>(c);
                    const auto a = m.layers[l].plane(ch), b = back.layers[l].plane(ch);
                    const Range r = range_of(a);
                    REQUIRE(range_of(b).lo == r.lo);  // the extremes are grid points
                    REQUIRE(range_of(b).hi == r.hi);
                    for (std::size_t t = 0; t < a.size(); ++t) {
                        INFO("layer " << l << " " << channel_name(ch) << " texel " << t);
                        if (ch == Channel::K) {
                            // Log grid: half a step in log, i.e. a relative error; float
                            // rounding of exp/log adds ~1e-6.
                            const double step = (std::log(r.hi) - std::log(r.lo)) / steps;
                            REQUIRE(std::abs(std::log(b[t]) - std::log(a[t])) <=
                                    0.5 * step + 1e-5);
                        } else {
                            // Half a step of the channel's own range, plus float rounding.
                            REQUIRE(std::abs(b[t] - a[t]) <=
                                    0.5 * (r.hi - r.lo) / steps + 1e-6 * (1 + std::abs(a[t])));
                        }
                    }
                }
                // Transparent and opaque stay exact.
                const auto a0 = m.layers[l].plane(Channel::A), a1 = back.layers[l].plane(Channel::A);
                for (std::size_t t = 0; t < a0.size(); ++t)
                    if (a0[t] == 0.f || a0[t] == 1.f) REQUIRE(a1[t] == a0[t]);
            }
            // Storage: three channels per image, 1 or 2 bytes each.
            const std::size_t images = static_cast<std::size_t>((m.channels() + 2) / 3);
            REQUIRE(material_parameter_bytes(m, e) ==
                    m.stored_texels() * images * 3 * (e == PlaneEncoding::Png8 ? 1u : 2u));
        }
}

TEST_CASE("a second export of an exported material gives the same values", "[io][export]") {
    // Values on the grid re-encode to the same codes: an engine pipeline that re-exports loses
    // nothing more.
    const fs::path dir = scratch_dir("encodings", "idempotent");
    for (PlaneEncoding e : {PlaneEncoding::Png8, PlaneEncoding::Png16}) {
        write_material(varied_material(BrdfModel::Lafortune), dir / "a.lvst", e);
        const Material once = read_material(dir / "a.lvst");
        write_material(once, dir / "b.lvst", e);
        const Material twice = read_material(dir / "b.lvst");
        for (std::size_t l = 0; l < once.layers.size(); ++l)
            REQUIRE(once.layers[l].planes == twice.layers[l].planes);
    }
}

TEST_CASE("a damaged PNG export is one error naming the file", "[io][export]") {
    const fs::path dir = scratch_dir("encodings", "damaged");
    const Material m = varied_material(BrdfModel::Diffuse);
    const auto fresh = [&](const std::string& name) {
        const fs::path f = dir / name;
        write_material(m, f, PlaneEncoding::Png8);
        return f;
    };
    const auto error_of = [](const fs::path& folder) -> std::string {
        try {
            (void)read_material(folder);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    const auto edit_json = [](const fs::path& folder, auto&& edit) {
        nlohmann::json j;
        std::ifstream(folder / "material.json") >> j;
        edit(j);
        std::ofstream(folder / "material.json") << j.dump(2);
    };

    const fs::path missing = fresh("missing.lvst");
    fs::remove(missing / "layer_01_1.png");
    CHECK_THAT(error_of(missing), Catch::Contains("layer_01_1.png") &&
                                      Catch::Contains("cannot open layer image"));

    const fs::path resized = fresh("resized.lvst");
    {
        OIIO::ImageSpec spec(4, 4, 3, OIIO::TypeDesc::UINT8);
        std::vector<unsigned char> px(4 * 4 * 3, 7);
        auto out = OIIO::ImageOutput::create((resized / "layer_00_0.png").string());
        REQUIRE(out->open((resized / "layer_00_0.png").string(), spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
        REQUIRE(out->close());
    }
    CHECK_THAT(error_of(resized),
               Catch::Contains("layer_00_0.png") && Catch::Contains("the layer's extent needs"));

    const fs::path deeper = fresh("deeper.lvst");
    edit_json(deeper, [](nlohmann::json& j) { j["encoding"] = "png16"; });
    CHECK_THAT(error_of(deeper), Catch::Contains("8-bit values, material.json says 16"));

    const fs::path ranges = fresh("ranges.lvst");
    edit_json(ranges, [](nlohmann::json& j) { j["layers"][0]["ranges"][2] = {1.0, 0.0}; });
    CHECK_THAT(error_of(ranges), Catch::Contains("material.json") &&
                                     Catch::Contains("is not a finite [min, max]"));

    const fs::path unknown = fresh("unknown.lvst");
    edit_json(unknown, [](nlohmann::json& j) { j["encoding"] = "jpeg"; });
    CHECK_THAT(error_of(unknown), Catch::Contains("field 'encoding' must be"));

    const fs::path extent = fresh("extent.lvst");
    edit_json(extent, [](nlohmann::json& j) { j["layers"][1].erase("extent"); });
    CHECK_THAT(error_of(extent), Catch::Contains("'extent' must be [x, y, width, height]"));

    // A layer image cut by one byte (the end of its IEND chunk) decoded without a word.
    const fs::path cut = fresh("cut.lvst");
    fs::resize_file(cut / "layer_00_1.png", fs::file_size(cut / "layer_00_1.png") - 1);
    CHECK_THAT(error_of(cut),
               Catch::Contains("layer_00_1.png") && Catch::Contains("truncated or corrupt PNG"));

    // A normal's range beyond [-1, 1] was clamped onto the unit disc without a word.
    const fs::path normals = fresh("normals.lvst");
    edit_json(normals, [](nlohmann::json& j) {
        REQUIRE(j["channels"][static_cast<int>(Channel::Nx)] == "N.x");
        j["layers"][0]["ranges"][static_cast<int>(Channel::Nx)] = {-3.0, 3.0};
    });
    CHECK_THAT(error_of(normals), Catch::Contains("material.json") &&
                                      Catch::Contains("range for N.x is [-3, 3]") &&
                                      Catch::Contains("lie in [-1, 1]"));
}

TEST_CASE("lvst export writes each format, prints what it costs and refuses bad requests",
          "[io][export][cli][slow]") {
    const fs::path dir = scratch_dir("encodings", "cli");
    write_material(varied_material(BrdfModel::Lafortune), dir / "m.lvst");
    for (const char* format : {"png8", "png16", "exr-half"}) {
        INFO(format);
        const fs::path out = dir / (std::string(format) + ".lvst");
        const Run r = lvst_run("export " + quoted(dir / "m.lvst") + " -o " + quoted(out) +
                                   " --format " + format + " --samples 32",
                               dir / (std::string(format) + ".log"));
        INFO(r.output);
        REQUIRE(r.status == 0);
        CHECK(r.output.find("largest parameter error: Kd.R") != std::string::npos);
        CHECK(r.output.find("renders against the material's:") != std::string::npos);
        PlaneEncoding e = PlaneEncoding::ExrHalf;
        (void)read_material(out, &e);
        CHECK(plane_encoding_name(e) == format);
    }
    const Run bad = lvst_run("export " + quoted(dir / "m.lvst") + " -o " +
                                 quoted(dir / "x.lvst") + " --format jpg",
                             dir / "bad.log");
    CHECK(bad.status != 0);
    CHECK(bad.output.find("--format 'jpg': expected png8, png16, exr-half, ktx2, gltf or glb") !=
          std::string::npos);
    const Run self = lvst_run("export " + quoted(dir / "m.lvst") + " -o " +
                                  quoted(dir / "m.lvst") + " --format png8",
                              dir / "self.log");
    CHECK(self.status != 0);
    CHECK(self.output.find("not overwriting an input") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "x.lvst"));
}
