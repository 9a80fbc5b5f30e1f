// Generated data sets: direction samplings, the UBO2003 layout with manifest read back by
// open_dataset, rendering from a known LVST, and the `lvst gen` command line.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "cli_support.hpp"

namespace {

using namespace lvst;
using namespace lvst::btf;
using namespace lvst::groundtruth;
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "groundtruth" / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir;
}

int run(const std::string& args) { return lvst::test_cli::lvst_quiet(args); }

int srgb_code_difference(const RgbImage& a, const RgbImage& b) {
    int worst = 0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i)
        worst = std::max(worst, std::abs(int(linear_to_srgb8(a.rgb[i])) - int(linear_to_srgb8(b.rgb[i]))));
    return worst;
}

}  // namespace

TEST_CASE("direction lists: ubo2003, subsets, grazing, explicit lists", "[groundtruth][dataset]") {
    CHECK(parse_direction_list("ubo2003", "--views").size() == 81);
    const auto nine = parse_direction_list("9", "--views");
    REQUIRE(nine.size() == 9);
    CHECK(std::set<std::pair<float, float>>(nine.begin(), nine.end()).size() == 9);
    CHECK(nine.front() == std::pair<float, float>{0.f, 0.f});
    const auto graze = parse_direction_list("grazing", "--views");
    CHECK(graze.size() == 36);
    for (const auto& d : graze) CHECK((d.first >= 76.f && d.first <= 80.f));
    const auto list = parse_direction_list("10,20;30.5,40", "--lights");
    REQUIRE(list.size() == 2);
    CHECK(list[1] == std::pair<float, float>{30.5f, 40.f});
    CHECK(filter_theta(parse_direction_list("ubo2003", "--views"), 45.f).size() == 37);
    CHECK_THROWS_AS(parse_direction_list("95,0", "--views"), InputError);
    CHECK_THROWS_AS(parse_direction_list("0", "--views"), InputError);
    CHECK_THROWS_AS(parse_direction_list("10,20;10,20", "--views"), InputError);
    CHECK_THROWS_AS(parse_direction_list("ubo", "--views"), InputError);
}

TEST_CASE("a generated data set reads back with open_dataset, images as traced", "[groundtruth][dataset]") {
    const fs::path out = scratch("pebbles");
    SceneOptions so;
    so.width = 12;
    so.height = 10;
    const GroundTruthScene scene = make_groundtruth_scene(GroundTruthPreset::Pebbles, so);
    TraceOptions trace;
    GenerateOptions g;
    g.views = parse_direction_list("0,0;45,90;75,300", "--views");
    g.lights = parse_direction_list("4", "--lights");
    g.threads = 2;
    const BtfDataset written = generate_groundtruth_dataset(scene, trace, g, out);
    CHECK(written.samples.size() == 12);

    const BtfDataset set = open_dataset(out);
    CHECK(set.width == 12);
    CHECK(set.height == 10);
    CHECK(set.tileable);
    REQUIRE(set.samples.size() == 12);
    for (std::size_t k = 0; k < set.samples.size(); ++k) {
        const BtfSample& s = set.samples[k];
        // The UBO2003 layout: one folder per view.
        CHECK(s.file.parent_path().filename().string().rfind("tv", 0) == 0);
        const RgbImage traced = render_groundtruth(scene, s.directions(), trace);
        // PNG stores 8-bit sRGB: the decoded image is the traced one rounded to a code.
        CHECK(srgb_code_difference(load_sample_linear(set, k), traced) == 0);
    }
    // No temporary folders are left next to the set.
    for (const auto& e : fs::directory_iterator(out.parent_path()))
        CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
}

TEST_CASE("gen --from renders the known LVST with the model", "[groundtruth][dataset]") {
    const fs::path mat = scratch("known.lvst");
    const float heights[] = {1.f, -1.f};
    Material m = Material::create(8, 8, BrdfModel::Diffuse, heights, true);
    for (std::size_t i = 0; i < m.texel_count(); ++i) {
        m.layers[0].plane(Channel::A)[i] = (i % 3 == 0) ? 0.9f : 0.2f;
        m.layers[0].plane(Channel::KdR)[i] = 0.1f + 0.01f * float(i % 50);
        m.layers[1].plane(Channel::KdG)[i] = 0.8f - 0.01f * float(i % 40);
    }
    quantize_to_half(m);
    write_material(m, mat);
    const fs::path out = scratch("from_model");
    REQUIRE(run("gen --from \"" + mat.string() + "\" -o \"" + out.string() +
                "\" --views 5 --lights 6 --format exr") == 0);
    const BtfDataset set = open_dataset(out);
    REQUIRE(set.samples.size() == 30);
    CHECK(set.color_space == ColorSpace::Linear);
    CHECK(set.tileable);
    for (std::size_t k = 0; k < set.samples.size(); ++k) {
        const RgbImage model = render_rectified(m, set.samples[k].directions(), EvalOptions{});
        const RgbImage read = load_sample_linear(set, k);
        float worst = 0.f;
        for (std::size_t i = 0; i < read.rgb.size(); ++i)
            worst = std::max(worst, std::abs(read.rgb[i] - model.rgb[i]) / std::max(1.f, model.rgb[i]));
        // Half floats: 2^-11 relative rounding.
        CHECK(worst <= 1.f / 2048.f);
    }
}

TEST_CASE("lvst gen writes a set, lists presets and refuses bad input", "[groundtruth][dataset][slow]") {
    const fs::path out = scratch("cli_weave");
    REQUIRE(run("gen weave -o \"" + out.string() + "\" --size 16 --views 2 --lights 3 --spp 1") == 0);
    CHECK(open_dataset(out).samples.size() == 6);
    // Regenerating over an existing data set replaces it.
    REQUIRE(run("gen weave -o \"" + out.string() + "\" --size 16 --views 3 --lights 3 --spp 1") == 0);
    CHECK(open_dataset(out).samples.size() == 9);
    CHECK(run("gen --list > /dev/null") == 0);

    CHECK(run("gen velvet -o \"" + out.string() + "\"") != 0);
    CHECK(run("gen carpet -o \"" + out.string() + "\" --spp 3") != 0);
    CHECK(run("gen carpet -o \"" + out.string() + "\" --views 95,0") != 0);
    CHECK(open_dataset(out).samples.size() == 9);  // untouched by the failed runs

    // A folder that is not a data set is never replaced.
    const fs::path other = scratch("not_a_dataset");
    fs::create_directories(other);
    std::ofstream(other / "notes.txt") << "keep me\n";
    CHECK(run("gen plane -o \"" + other.string() + "\" --size 8 --views 1 --lights 1") != 0);
    CHECK(fs::exists(other / "notes.txt"));
    CHECK_FALSE(fs::exists(other / "btf.json"));
}
