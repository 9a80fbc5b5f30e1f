// The UBO2014 DFMF `.btf` reader: round trips of small synthetic files against values computed
// here from the factors, rejection of truncated and inconsistent files, and `lvst fit/eval/info`
// on a `.btf` end to end.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <lvst/btf/ubo2014.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>

#include "cli_support.hpp"
#include "ubo2014_writer.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using lvst::test::Ubo2014Spec;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "ubo2014" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

Ubo2014Spec small_spec(std::int32_t model, int scalar_size, bool rotations, bool cosine) {
    Ubo2014Spec s;
    s.views = {{0.f, 0.f}, {0.3f, 1.f}, {0.6f, 4.f}};
    s.lights = {{0.1f, 0.f}, {0.5f, 2.f}, {0.8f, -1.f}, {1.0f, 5.5f}};
    s.color_model = model;
    s.scalar_size = scalar_size;
    s.rotations = rotations;
    s.cosine = cosine;
    test::fill_random_factors(s, 17 + static_cast<std::uint64_t>(model * 7 + scalar_size));
    return s;
}

// RGB at (light l, view v, texel t), computed in double from the stored factors.
std::array<double, 3> expected_rgb(const Ubo2014Spec& s, std::size_t l, std::size_t v,
                                   std::size_t t) {
    const std::size_t row = v * s.lights.size() + l;
    std::array<double, 3> ch{};
    for (int c = 0; c < 3; ++c) {
        const auto k = static_cast<std::size_t>(s.ranks[c]);
        for (std::size_t i = 0; i < k; ++i)
            ch[c] += double(test::stored(s.u[c][row * k + i], s.scalar_size)) *
                     double(test::stored(s.sxv[c][t * k + i], s.scalar_size));
    }
    std::array<double, 3> rgb = ch;
    if (s.color_model == 11) {
        const double eps = 1e-5, y = std::exp(ch[0]) - eps;
        const double u = ch[1] * (y + eps), w = ch[2] * (y + eps);
        rgb = {y + 1.13983 * w, y - 0.39465 * u - 0.5806 * w, y + 2.03211 * u};
    }
    if (s.cosine)
        for (double& x : rgb) x /= std::cos(double(s.lights[l].first));
    return rgb;
}

std::string error_of(const fs::path& file) {
    try {
        (void)btf::Ubo2014File::open(file);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

using lvst::test_cli::lvst_run;
using lvst::test_cli::Run;

}  // namespace

TEST_CASE("UBO2014 files round-trip: colour models, scalar sizes, rotations, cosine flag",
          "[btf][ubo2014]") {
    const fs::path dir = scratch("roundtrip");
    int files = 0;
    for (std::int32_t model : {0, 11})
        for (int scalar : {2, 4, 8})
            for (bool rot : {false, true})
                for (bool cosine : {false, true}) {
                    const Ubo2014Spec s = small_spec(model, scalar, rot, cosine);
                    const fs::path file = dir / (std::to_string(files++) + ".btf");
                    test::write_ubo2014(file, s);
                    INFO("model " << model << " scalar " << scalar << " rot " << rot
                                  << " cosine " << cosine);
                    const btf::Ubo2014File f = btf::Ubo2014File::open(file);
                    REQUIRE(f.width() == s.width);
                    REQUIRE(f.height() == s.height);
                    REQUIRE(f.views() == 3);
                    REQUIRE(f.lights() == 4);
                    REQUIRE(f.sample_count() == 12);
                    REQUIRE(f.has_rotations() == rot);
                    REQUIRE(f.cosine_flag() == cosine);
                    REQUIRE(f.channels()[1].rank == 3);
                    REQUIRE(f.bytes() == (2 + 3 + 2) * (12 + 30) * sizeof(float));
                    for (std::size_t k = 0; k < f.sample_count(); ++k) {
                        const auto [l, v] = f.light_view(k);
                        REQUIRE(k == static_cast<std::size_t>(v) * 4 + l);
                        const RgbImage im = f.decode(k);
                        for (int y = 0; y < s.height; ++y)
                            for (int x = 0; x < s.width; ++x) {
                                const auto e = expected_rgb(s, l, v, std::size_t(y) * 6 + x);
                                for (int c = 0; c < 3; ++c)
                                    REQUIRE(im.pixel(x, y)[c] ==
                                            Approx(e[c]).epsilon(1e-5).margin(1e-6));
                            }
                    }
                }
}

TEST_CASE("UBO2014 directions map to the toolkit's degrees and frame", "[btf][ubo2014]") {
    const fs::path file = scratch("dirs") / "d.btf";
    const Ubo2014Spec s = small_spec(0, 4, false, false);
    test::write_ubo2014(file, s);
    const btf::Ubo2014File f = btf::Ubo2014File::open(file);
    const auto& lights = f.light_directions_deg();
    REQUIRE(lights[2].first == Approx(0.8 * 180 / 3.14159265358979).epsilon(1e-5));
    REQUIRE(lights[2].second == Approx(360.0 - 180 / 3.14159265358979).epsilon(1e-5));  // -1 rad
    REQUIRE(lights[3].second == Approx(5.5 * 180 / 3.14159265358979).epsilon(1e-5));
    const btf::SampleSource src = btf::make_sample_source(f);
    REQUIRE(src.size() == 12);
    REQUIRE(src.width == 6);
    REQUIRE(src.height == 5);
    for (std::size_t k = 0; k < src.size(); ++k) {
        const std::size_t l = k % 4, v = k / 4;
        const glm::vec3 wi{std::sin(s.lights[l].first) * std::cos(s.lights[l].second),
                           std::sin(s.lights[l].first) * std::sin(s.lights[l].second),
                           std::cos(s.lights[l].first)};
        const glm::vec3 wo{std::sin(s.views[v].first) * std::cos(s.views[v].second),
                           std::sin(s.views[v].first) * std::sin(s.views[v].second),
                           std::cos(s.views[v].first)};
        for (int i = 0; i < 3; ++i) {
            REQUIRE(src.directions[k].wi[i] == Approx(wi[i]).margin(1e-5));
            REQUIRE(src.directions[k].wo[i] == Approx(wo[i]).margin(1e-5));
        }
        REQUIRE(src.view_theta_deg[k] == Approx(s.views[v].first * 180 / 3.14159265358979)
                                             .epsilon(1e-5));
    }
}

TEST_CASE("UBO2014 sample source decodes the same from several threads", "[btf][ubo2014]") {
    const fs::path file = scratch("threads") / "t.btf";
    test::write_ubo2014(file, small_spec(11, 2, true, true));
    const btf::Ubo2014File f = btf::Ubo2014File::open(file);
    const btf::SampleSource src = btf::make_sample_source(f);
    std::vector<std::vector<float>> serial(src.size(), std::vector<float>(6 * 5 * 3));
    for (std::size_t k = 0; k < src.size(); ++k) src.decode(k, serial[k]);
    std::vector<std::vector<float>> par(src.size(), std::vector<float>(6 * 5 * 3));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            for (int rep = 0; rep < 20; ++rep)
                for (std::size_t k = static_cast<std::size_t>(t); k < src.size(); k += 4)
                    src.decode(k, par[k]);
        });
    for (auto& t : threads) t.join();
    REQUIRE(par == serial);
}

// The batched decode (the fitter's stream uses it) must give what the file holds, for any set of
// samples in any order, across the texel slices the product is computed in (4096 texels: the
// 80x60 image spans two). Tolerance: float sums of 5 products against a double reference, as in
// the round-trip test.
TEST_CASE("UBO2014 batched decoding gives every sample's values, in the order asked",
          "[btf][ubo2014]") {
    const fs::path dir = scratch("batch");
    for (std::int32_t model : {0, 11}) {
        Ubo2014Spec s = small_spec(model, 2, false, true);
        s.width = 80;
        s.height = 60;
        s.ranks = {5, 4, 3};
        test::fill_random_factors(s, 91 + static_cast<std::uint64_t>(model));
        std::string name = "b";  // appended, not concatenated: GCC 12's false -Wrestrict
        name += std::to_string(model);
        name += ".btf";
        const fs::path file = dir / name;
        test::write_ubo2014(file, s);
        const btf::Ubo2014File f = btf::Ubo2014File::open(file);
        const btf::SampleSource src = btf::make_sample_source(f);
        REQUIRE(src.decode_batch);
        const std::vector<std::size_t> ids = {11, 0, 5, 5, 7};  // unordered, one repeated
        const std::size_t image = s.cols() * 3;
        std::vector<float> batch(ids.size() * image);
        src.decode_many(ids, batch);
        for (std::size_t i = 0; i < ids.size(); ++i) {
            INFO("model " << model << " sample " << ids[i]);
            const std::size_t l = ids[i] % 4, v = ids[i] / 4;
            for (std::size_t t = 0; t < s.cols(); t += 37) {
                const auto e = expected_rgb(s, l, v, t);
                for (int c = 0; c < 3; ++c)
                    REQUIRE(batch[i * image + t * 3 + static_cast<std::size_t>(c)] ==
                            Approx(e[c]).epsilon(1e-5).margin(1e-6));
            }
            // And what decode() gives one sample at a time (other summation order: 1e-6).
            const RgbImage one = f.decode(ids[i]);
            for (std::size_t j = 0; j < image; ++j)
                REQUIRE(batch[i * image + j] == Approx(one.rgb[j]).epsilon(1e-6).margin(1e-7));
        }
        std::vector<float> none;
        REQUIRE_NOTHROW(src.decode_many({}, none));
        std::vector<float> short_destination(image);
        REQUIRE_THROWS_AS(src.decode_many(ids, short_destination), InputError);
        const std::vector<std::size_t> out_of_range = {12};
        std::vector<float> one_image(image);
        REQUIRE_THROWS_WITH(src.decode_many(out_of_range, one_image),
                            Catch::Contains("out of range") && Catch::Contains(file.string()));
    }
}

TEST_CASE("UBO2014 meta blocks of every version, with padding, are skipped by their size",
          "[btf][ubo2014]") {
    const fs::path dir = scratch("meta");
    for (std::uint32_t version : {1u, 2u, 3u, 4u}) {
        Ubo2014Spec s = small_spec(0, 4, false, false);
        s.meta_version = version;
        s.meta_padding = 13;
        const fs::path file = dir / (std::to_string(version) + ".btf");
        test::write_ubo2014(file, s);
        const btf::Ubo2014File f = btf::Ubo2014File::open(file);
        REQUIRE(f.meta_version() == version);
        REQUIRE(f.measurement_setup() == "test setup");
        const auto e = expected_rgb(s, 1, 2, 7);
        REQUIRE(f.decode(2 * 4 + 1).rgb[7 * 3] == Approx(e[0]).epsilon(1e-5));
    }
}

TEST_CASE("UBO2014 truncated files are rejected naming the file", "[btf][ubo2014]") {
    const fs::path dir = scratch("truncated");
    const Ubo2014Spec s = small_spec(11, 2, true, true);
    const std::vector<unsigned char> full = test::ubo2014_bytes(s);
    const fs::path file = dir / "cut.btf";
    std::vector<std::size_t> cuts = {0, 4, 9, 10, 14, 100, 300, 330, 360, 400, 420};
    for (std::size_t f = 1; f < 10; ++f) cuts.push_back(full.size() * f / 10);
    cuts.push_back(full.size() - 1);
    for (std::size_t cut : cuts) {
        REQUIRE(cut < full.size());
        test::write_bytes(file, {full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)});
        INFO("cut at " << cut << " of " << full.size());
        const std::string msg = error_of(file);
        REQUIRE(msg.find(file.string()) == 0);
    }
    test::write_bytes(file, full);
    REQUIRE(error_of(file).empty());
}

TEST_CASE("UBO2014 inconsistent or unsupported files are rejected with a clear message",
          "[btf][ubo2014]") {
    const fs::path dir = scratch("inconsistent");
    struct Case {
        std::string name, expect;
        std::function<void(Ubo2014Spec&)> edit;
    };
    const std::vector<Case> cases = {
        {"rows", "rows", [](Ubo2014Spec& s) { s.rows_override = 11; }},
        {"cols", "columns", [](Ubo2014Spec& s) { s.cols_override = 31; }},
        {"huge_rows", "rows", [](Ubo2014Spec& s) { s.rows_override = 0xffffffff; }},
        {"scalar", "unknown scalar size 3", [](Ubo2014Spec& s) { s.scalar_size = 3; }},
        {"lights", "view 1 has 5 lights",
         [](Ubo2014Spec& s) { s.second_view_lights_override = 5; }},
        {"model", "colour model 5", [](Ubo2014Spec& s) { s.color_model = 5; }},
        {"theta", "outside [0, 90)", [](Ubo2014Spec& s) { s.lights[1].first = 1.7f; }},
        {"nan", "non-finite", [](Ubo2014Spec& s) { s.sxv[2][3] = std::nanf(""); }},
    };
    for (const Case& c : cases) {
        Ubo2014Spec s = small_spec(0, 4, false, false);
        c.edit(s);
        const fs::path file = dir / (c.name + ".btf");
        test::write_ubo2014(file, s);
        INFO(c.name);
        const std::string msg = error_of(file);
        INFO(msg);
        REQUIRE(msg.find(file.string()) == 0);
        REQUIRE(msg.find(c.expect) != std::string::npos);
    }
    // Other signatures, and a meta block size past the end of the file.
    const fs::path other = dir / "other.btf";
    test::write_bytes(other, {'!', 'F', 'M', 'F', '0', '6', 'F', 'C', 'R', 0, 0, 0, 0});
    REQUIRE(error_of(other).find("not supported") != std::string::npos);
    std::vector<unsigned char> b = test::ubo2014_bytes(small_spec(0, 4, false, false));
    b[9] = 0xff, b[10] = 0xff, b[11] = 0xff, b[12] = 0x7f;
    test::write_bytes(other, b);
    REQUIRE(error_of(other).find("meta block") != std::string::npos);
    REQUIRE(error_of(dir / "missing.btf").find("missing.btf") != std::string::npos);
}

TEST_CASE("UBO2014 factors whose products overflow are refused naming the sample, and fit "
          "leaves the existing output as it was",
          "[btf][ubo2014][cli][bad-input]") {
    const fs::path dir = scratch("overflow");
    Ubo2014Spec s = small_spec(0, 4, false, false);
    const fs::path good = dir / "good.btf";
    test::write_ubo2014(good, s);
    // Each factor fits a float; their products (1e40) do not.
    for (float& x : s.u[1]) x = 1e20f;
    for (float& x : s.sxv[1]) x = 1e20f;
    const fs::path bad = dir / "overflow.btf";
    test::write_ubo2014(bad, s);
    const btf::Ubo2014File f = btf::Ubo2014File::open(bad);
    try {
        (void)f.decode(0);
        FAIL("decoded");
    } catch (const InputError& e) {
        const std::string what = e.what();
        CHECK(what.find(bad.string()) == 0);
        CHECK(what.find("sample 0 decodes to inf") != std::string::npos);
        CHECK(what.find("overflow") != std::string::npos);
    }
    const fs::path model = dir / "M.lvst";
    REQUIRE(lvst_run("-q fit \"" + good.string() + "\" -o \"" + model.string() +
                         "\" --layers 1 --heights 0:1",
                     dir / "good.log")
                .status == 0);
    const auto slurp = [](const fs::path& file) {
        std::ifstream in(file, std::ios::binary);
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    };
    const std::string before = slurp(model / "material.json");
    // Wrote "rmse": null over the existing output with exit 0.
    const Run r = lvst_run("-q fit \"" + bad.string() + "\" -o \"" + model.string() +
                               "\" --layers 1 --heights 0:1",
                           dir / "bad.log");
    INFO(r.output);
    CHECK(r.status != 0);
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(r.output.find("overflow.btf: sample") != std::string::npos);
    CHECK(slurp(model / "material.json") == before);
}

TEST_CASE("lvst fit, eval and info read a .btf end to end", "[btf][ubo2014][cli][slow]") {
    const fs::path dir = scratch("cli");
    Ubo2014Spec s = small_spec(0, 2, true, false);
    s.width = 12;
    s.height = 10;
    test::fill_random_factors(s, 5);
    const fs::path file = dir / "small.btf";
    test::write_ubo2014(file, s);
    const fs::path model = dir / "M.lvst";
    const Run fit = lvst_run("-q fit \"" + file.string() + "\" -o \"" + model.string() +
                                 "\" --layers 1",
                             dir / "fit.log");
    INFO(fit.output);
    REQUIRE(fit.status == 0);
    REQUIRE(fs::exists(model / "material.json"));
    const Run eval =
        lvst_run("-q eval \"" + model.string() + "\" \"" + file.string() + "\"", dir / "eval.log");
    INFO(eval.output);
    REQUIRE(eval.status == 0);
    const Run info = lvst_run("info \"" + file.string() + "\"", dir / "info.log");
    INFO(info.output);
    REQUIRE(info.status == 0);
    REQUIRE(info.output.find("12 x 10 texels") != std::string::npos);
    REQUIRE(info.output.find("12 (3 views x 4 lights)") != std::string::npos);
    // render-btf takes the file's directions: one linear EXR per sample, named as UBO2003
    // does, with a manifest; the material evaluated on its own renders is exact up to the
    // half floats of EXR (11-bit mantissa: > 45 dB on values of order 1).
    const fs::path renders = dir / "renders";
    const Run render = lvst_run("-q render-btf \"" + model.string() + "\" --like \"" +
                                    file.string() + "\" -o \"" + renders.string() + "\"",
                                dir / "render.log");
    INFO(render.output);
    REQUIRE(render.status == 0);
    const btf::BtfDataset rendered = btf::open_dataset(renders);
    REQUIRE(rendered.samples.size() == 12);
    REQUIRE(rendered.color_space == btf::ColorSpace::Linear);
    const btf::Ubo2014File opened = btf::Ubo2014File::open(file);
    for (std::size_t k = 0; k < rendered.samples.size(); ++k) {
        const btf::BtfSample& r = rendered.samples[k];
        REQUIRE(r.file.extension() == ".exr");
        const auto [light, view] = opened.light_view(k);
        CHECK(std::abs(r.light_theta - opened.light_directions_deg()[light].first) < 1e-3f);
        CHECK(std::abs(r.view_phi - opened.view_directions_deg()[view].second) < 1e-3f);
    }
    const fs::path self_json = dir / "self.json";
    REQUIRE(lvst_run("-q eval \"" + model.string() + "\" \"" + renders.string() + "\" --json \"" +
                         self_json.string() + "\"",
                     dir / "self.log")
                .status == 0);
    CHECK(test_cli::read_json(self_json).at("overall").at("psnr_srgb").get<double>() > 45.0);
    // The baselines trained on the .btf itself, evaluated on another set.
    const Run baselines = lvst_run("-q eval \"" + model.string() + "\" \"" + renders.string() +
                                       "\" --baselines --train \"" + file.string() + "\"",
                                   dir / "baselines.log");
    INFO(baselines.output);
    REQUIRE(baselines.status == 0);
    CHECK(baselines.output.find("kNN") != std::string::npos);
    // A broken file is one line naming it and a non-zero exit.
    const fs::path bad = dir / "bad.btf";
    test::write_bytes(bad, {'!', 'D', 'F', 'M', 'F'});
    const Run bad_fit =
        lvst_run("-q fit \"" + bad.string() + "\" -o \"" + (dir / "B.lvst").string() + "\"",
                 dir / "bad.log");
    REQUIRE(bad_fit.status != 0);
    REQUIRE(bad_fit.output.find("bad.btf") != std::string::npos);
}
