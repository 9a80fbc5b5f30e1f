// Captures like real ones: windows onto a larger, non-periodic sample against tiles, the deep
// presets (pile, stalks), the recorded truth of the visible heights, and random:N directions.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>

#include "cli_support.hpp"

namespace {

using namespace lvst;
using namespace lvst::btf;
using namespace lvst::groundtruth;
namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "groundtruth_capture" / name;
    fs::remove_all(dir);
    fs::create_directories(dir.parent_path());
    return dir;
}

int run(const std::string& args) { return lvst::test_cli::lvst_quiet(args); }

nlohmann::json manifest(const fs::path& set) {
    std::ifstream in(set / "btf.json");
    return nlohmann::json::parse(in);
}

SceneOptions window(int w, int h, float max_theta = 75.f) {
    SceneOptions o;
    o.width = w;
    o.height = h;
    o.seed = 5;
    o.capture = CaptureMode::Window;
    o.max_theta_deg = max_theta;
    return o;
}

// Mean absolute difference of column xa of `a` and column xb of `b`.
float column_difference(const RgbImage& a, int xa, const RgbImage& b, int xb) {
    double sum = 0.0;
    for (int y = 0; y < a.height; ++y)
        for (int c = 0; c < 3; ++c) sum += std::abs(a.pixel(xa, y)[c] - b.pixel(xb, y)[c]);
    return float(sum / (3.0 * a.height));
}

}  // namespace

TEST_CASE("a window's rays see the larger sample beyond its border; a tile's see it wrapped",
          "[groundtruth][capture]") {
    // A textured plane at z = 2 seen at theta 45, phi 0 is the top view shifted by exactly
    // 2 tan(45) = 2 texels along +x (light straight above, no ambient: pixel = albedo).
    const int w = 24;
    TraceOptions t;
    t.spp = 1;
    t.ambient = 0.f;
    const glm::vec3 up{0.f, 0.f, 1.f};
    const glm::vec3 oblique = direction_from_degrees(45.f, 0.f);
    for (CaptureMode mode : {CaptureMode::Tile, CaptureMode::Window}) {
        SceneOptions o = window(w, w);
        o.capture = mode;
        const GroundTruthScene scene = make_groundtruth_scene(GroundTruthPreset::Plane, o);
        const RgbImage top = render_groundtruth(scene, {up, up}, t);
        const RgbImage side = render_groundtruth(scene, {up, oblique}, t);
        INFO("capture " << capture_mode_name(mode));
        // Inside the window both modes show the same shift (float rounding of the hit position
        // on a texture with gradients < 1 per texel: well below 1e-5).
        for (int x = 0; x + 2 < w; ++x) CHECK(column_difference(side, x, top, x + 2) < 1e-5f);
        for (int x = w - 2; x < w; ++x) {
            const float wrapped = column_difference(side, x, top, x + 2 - w);
            if (mode == CaptureMode::Tile) {
                CHECK(wrapped < 1e-5f);  // the tile repeats: the border sees its opposite side
            } else {
                // The window's border sees texels of the sample outside it, independent random
                // albedos in [0.05, 0.9]: their mean difference from the wrapped ones is ~0.28;
                // 0.05 is far below that and far above rounding.
                CHECK(wrapped > 0.05f);
            }
        }
    }
}

TEST_CASE("a window's sample does not repeat within what its rays reach",
          "[groundtruth][capture]") {
    const GroundTruthScene scene = make_groundtruth_scene(GroundTruthPreset::Pile, window(32, 32));
    CHECK(scene.capture() == CaptureMode::Window);
    CHECK(scene.width() == 32);
    CHECK(scene.reach_theta() == 75.f);
    // The period leaves a margin of at least top * tan(75) on each side of the window.
    const float reach = scene.top() * std::tan(75.f * kDegToRad);
    CHECK(float(scene.period_width()) >= 32.f + 2.f * reach);
    CHECK(float(scene.period_height()) >= 32.f + 2.f * reach);
    TraceOptions t;
    t.spp = 1;
    const auto hits = trace_camera_hits(scene, direction_from_degrees(60.f, 0.f), t, 2);
    float max_x = -1e9f;
    for (const glm::vec3& h : hits) {
        REQUIRE(std::isfinite(h.x));  // the base plane stops every ray
        max_x = std::max(max_x, h.x);
        // A camera ray meets height z at its pixel + z tan(60) along +x.
        CHECK(h.x <= 31.f + h.z * std::tan(60.f * kDegToRad) + 1e-3f);
    }
    // The right border's rays hit fibres well beyond the window (real geometry, not the
    // window's left side wrapped): the pile is 8 texels tall, so tips reach ~13 texels out.
    CHECK(max_x > 31.f + 5.f);
}

TEST_CASE("windows: the grid finds the same hits and shadows as brute force",
          "[groundtruth][capture]") {
    TraceOptions grid;
    grid.spp = 4;
    TraceOptions brute = grid;
    brute.accelerate = false;
    for (GroundTruthPreset p :
         {GroundTruthPreset::Carpet, GroundTruthPreset::Pile, GroundTruthPreset::Stalks}) {
        // A non-square window, so that the origin and period in x and y are both exercised.
        const GroundTruthScene scene = make_groundtruth_scene(p, window(20, 12, 80.f));
        for (const DirectionPair& pair :
             {DirectionPair::from_degrees(0, 0, 0, 0), DirectionPair::from_degrees(75, 30, 60, 200),
              DirectionPair::from_degrees(45, 270, 80, 100)}) {
            const RgbImage a = render_groundtruth(scene, pair, grid, 2);
            const RgbImage b = render_groundtruth(scene, pair, brute, 2);
            float worst = 0.f;
            for (std::size_t i = 0; i < a.rgb.size(); ++i)
                worst = std::max(worst, std::abs(a.rgb[i] - b.rgb[i]));
            INFO("preset " << int(p));
            // The same intersection code on the same rays, ties to the lower index: equal up to
            // the rounding of sums.
            CHECK(worst <= 1e-6f);
        }
    }
}

TEST_CASE("btf.json says tileable and records the true visible heights", "[groundtruth][capture]") {
    TraceOptions trace;
    trace.spp = 1;
    GenerateOptions g;
    g.views = parse_direction_list("0,0;45,90;75,300", "--views");
    g.lights = parse_direction_list("2", "--lights");
    g.threads = 2;

    const fs::path win = scratch("pile_window");
    const GroundTruthScene scene = make_groundtruth_scene(GroundTruthPreset::Pile, window(24, 24));
    generate_groundtruth_dataset(scene, trace, g, win);
    const BtfDataset set = open_dataset(win);  // the reader ignores the truth key
    CHECK_FALSE(set.tileable);
    CHECK(set.samples.size() == 6);
    const nlohmann::json truth = manifest(win)["truth"];
    CHECK(truth["capture"] == "window");
    CHECK(truth["preset"] == "pile");
    CHECK(truth["relief"].get<double>() == 6.0);  // the default: a quarter of the window
    const VisibleHeights vh = read_truth_visible_heights(win);
    REQUIRE(vh.quantiles.size() == 101);
    CHECK(vh.samples == 3u * 24u * 24u);  // every camera ray of the 3 views (spp 1)
    CHECK(std::is_sorted(vh.quantiles.begin(), vh.quantiles.end()));
    CHECK(vh.min <= vh.max);
    CHECK(vh.quantiles.front() == vh.min);
    CHECK(vh.quantiles.back() == vh.max);
    // Within the scene, up to the 1e-5 rounding of the manifest's numbers.
    CHECK(vh.min >= scene.bottom() - 1e-5);
    CHECK(vh.max <= scene.top() + 1e-5);
    // Coverage: all of [bottom, top], none above the top, and a central 80% of the quantiles
    // at least 80% (more only where a run of equal heights, the ground, sits at its end).
    CHECK(truth_height_coverage(win, scene.bottom(), scene.top()) == Approx(1.0).margin(1e-9));
    CHECK(truth_height_coverage(win, scene.top() + 1.f, scene.top() + 2.f) == 0.0);
    const double central =
        truth_height_coverage(win, float(vh.quantiles[10]), float(vh.quantiles[90]));
    CHECK(central >= 0.8 - 1e-6);
    CHECK(central <= 1.0);

    const fs::path tile = scratch("weave_tile");
    SceneOptions to;
    to.width = to.height = 16;
    generate_groundtruth_dataset(make_groundtruth_scene(GroundTruthPreset::Weave, to), trace, g,
                                 tile);
    CHECK(open_dataset(tile).tileable);
    CHECK(manifest(tile)["truth"]["capture"] == "tile");
    CHECK(manifest(tile)["truth"]["period"] == nlohmann::json::array({16, 16}));
    // A set without the key (as from --from or a real capture) says so, naming the manifest.
    const fs::path bare = scratch("no_truth");
    fs::create_directories(bare);
    std::ofstream(bare / "btf.json") << R"({"width": 1, "height": 1, "samples": []})";
    CHECK_THROWS_AS(truth_height_coverage(bare, 0.f, 1.f), InputError);
}

TEST_CASE("a window's margin must cover the set's most oblique direction",
          "[groundtruth][capture]") {
    const GroundTruthScene scene =
        make_groundtruth_scene(GroundTruthPreset::Carpet, window(8, 8, 45.f));
    GenerateOptions g;
    g.views = parse_direction_list("60,0", "--views");
    g.lights = parse_direction_list("1", "--lights");
    CHECK_THROWS_AS(generate_groundtruth_dataset(scene, TraceOptions{}, g, scratch("narrow")),
                    InputError);
}

TEST_CASE("random:N directions are uniform in solid angle, within the limit, deterministic",
          "[groundtruth][capture]") {
    const RandomDirections r7{7, 0, 75.f};
    const auto a = parse_direction_list("random:20", "--views", r7);
    CHECK(a.size() == 20);
    CHECK(a == parse_direction_list("random:20", "--views", r7));
    CHECK(a != parse_direction_list("random:20", "--views", RandomDirections{8, 0, 75.f}));
    CHECK(a != parse_direction_list("random:20", "--lights", RandomDirections{7, 1, 75.f}));
    std::set<std::pair<long, long>> names;
    for (const auto& [theta, phi] : a) {
        CHECK((theta >= 0.f && theta <= 75.f));
        CHECK((phi >= 0.f && phi < 360.f));
        names.insert({std::lround(theta), std::lround(phi) % 360});
    }
    CHECK(names.size() == 20);  // distinct UBO2003 file names
    for (const auto& d :
         parse_direction_list("random:50", "--lights", RandomDirections{3, 1, 40.f}))
        CHECK(d.first <= 40.f);
    // Uniform in solid angle over theta <= 75: cos(theta) is uniform on [cos 75, 1], mean
    // (1 + cos 75) / 2 = 0.629, standard deviation (1 - cos 75) / sqrt(12) = 0.214; over 500
    // draws the mean's standard error is 0.0096, so 0.04 is a 4-sigma bound.
    double mean_cos = 0.0;
    const auto many = parse_direction_list("random:500", "--views", RandomDirections{11, 0, 75.f});
    for (const auto& d : many) mean_cos += std::cos(d.first * kDegToRad) / double(many.size());
    CHECK(mean_cos == Approx((1.0 + std::cos(75.0 * kDegToRad)) / 2.0).margin(0.04));
    CHECK_THROWS_AS(parse_direction_list("random:0", "--views"), InputError);
    CHECK_THROWS_AS(parse_direction_list("random:x", "--views"), InputError);
    CHECK_THROWS_AS(parse_direction_list("random:5000", "--views"), InputError);
    CHECK_THROWS_AS(parse_direction_list("random:5", "--views", RandomDirections{1, 0, 95.f}),
                    InputError);
}

TEST_CASE("the deep presets are deep: visible heights span most of their relief",
          "[groundtruth][capture]") {
    // 64x64 windows with the default relief (64 / 4 = 16 texels), camera rays only.
    TraceOptions t;
    t.spp = 1;
    for (GroundTruthPreset p : {GroundTruthPreset::Pile, GroundTruthPreset::Stalks}) {
        const GroundTruthScene scene = make_groundtruth_scene(p, window(64, 64));
        CHECK(scene.relief() == 16.f);
        CHECK(scene.top() > 15.f);
        std::vector<float> heights, top_view;
        for (const auto& [theta, phi] : DirectionList{{0.f, 0.f}, {45.f, 30.f}, {75.f, 200.f}})
            for (const glm::vec3& h :
                 trace_camera_hits(scene, direction_from_degrees(theta, phi), t, 2)) {
                heights.push_back(h.z);
                if (theta == 0.f) top_view.push_back(h.z);
            }
        const VisibleHeights vh = visible_height_quantiles(heights);
        INFO("preset " << int(p) << ": visible heights " << vh.min << ".." << vh.max << ", 5%-95% "
                       << vh.quantiles[5] << ".." << vh.quantiles[95]);
        // Deep: from the ground (or near it) up to the tips or caps.
        CHECK(vh.max - vh.min > 12.0);
        CHECK(vh.quantiles[95] - vh.quantiles[5] > 6.0);
        if (p == GroundTruthPreset::Pile) {
            // Dense: from straight above the ground shows only in gaps.
            const auto ground =
                std::count_if(top_view.begin(), top_view.end(), [](float z) { return z < 0.25f; });
            CHECK(double(ground) < 0.25 * double(top_view.size()));
        }
    }
}

TEST_CASE("lvst gen: --capture, default windows, random held-out directions",
          "[groundtruth][capture][slow]") {
    const fs::path held = scratch("held");
    REQUIRE(run("gen pile -o \"" + held.string() +
                "\" --size 12 --views random:3 --lights random:2 --seed 7 --spp 1") == 0);
    const BtfDataset set = open_dataset(held);
    CHECK_FALSE(set.tileable);  // material presets default to windows
    REQUIRE(set.samples.size() == 6);
    const auto views = parse_direction_list("random:3", "--views", RandomDirections{7, 0, 75.f});
    const auto lights = parse_direction_list("random:2", "--lights", RandomDirections{7, 1, 75.f});
    for (std::size_t k = 0; k < set.samples.size(); ++k) {
        // The manifest keeps the exact angles (shortest float form).
        CHECK(set.samples[k].view_theta == views[k / 2].first);
        CHECK(set.samples[k].light_phi == lights[k % 2].second);
    }
    CHECK(manifest(held)["truth"]["visible_heights"]["quantiles"].size() == 101);

    // A held-out set generated by another run shows the same sample: the window's sample
    // depends on the preset options only, not on the directions of the set.
    const fs::path one = scratch("one_view");
    const fs::path two = scratch("two_views");
    REQUIRE(run("gen stalks -o \"" + one.string() + "\" --size 12 --views 0,0 --lights 30,0") == 0);
    REQUIRE(run("gen stalks -o \"" + two.string() +
                "\" --size 12 --views \"0,0;80,90\" --lights 30,0") == 0);
    const BtfDataset a = open_dataset(one), b = open_dataset(two);
    REQUIRE(b.samples.size() == 2);
    CHECK(load_sample_linear(a, 0).rgb == load_sample_linear(b, 0).rgb);

    const fs::path tile = scratch("stalks_tile");
    REQUIRE(run("gen stalks -o \"" + tile.string() +
                "\" --size 12 --views 2 --lights 1 --spp 1 --capture tile") == 0);
    CHECK(open_dataset(tile).tileable);
    const fs::path plane = scratch("plane");
    REQUIRE(run("gen plane -o \"" + plane.string() + "\" --size 8 --views 2 --lights 1") == 0);
    CHECK(open_dataset(plane).tileable);  // test scenes stay tiles by default
    REQUIRE(run("gen plane -o \"" + plane.string() +
                "\" --size 8 --views 2 --lights 1 --capture window") == 0);
    CHECK_FALSE(open_dataset(plane).tileable);

    CHECK(run("gen pile -o \"" + plane.string() + "\" --capture wall") != 0);
    CHECK(run("gen pile -o \"" + plane.string() + "\" --views random:0") != 0);
    CHECK_FALSE(open_dataset(plane).tileable);  // untouched by the failed runs
}
