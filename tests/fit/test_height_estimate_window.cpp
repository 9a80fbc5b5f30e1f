// The height estimate on captures that are windows onto a larger sample with deep relief
// (docs/model.md, "Layers beyond the window"; docs/groundtruth.md): it must reach the whole
// visible relief, compare only pixels inside the window, and `lvst fit --layers N` must still
// fit when nothing can be measured.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/height_estimate.hpp>
#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/io/material_folder.hpp>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using lvst::test_cli::lvst_run;
using lvst::test_cli::read_json;
using lvst::test_cli::Run;
using namespace lvst;

namespace {

fs::path scratch(const std::string& name) { return lvst::test_cli::scratch_dir("height_window", name); }

// A windowed capture made by `lvst gen` (JPEG, like real captures; 40 views x 9 lights give
// each light a normal view and 39 others over 15-75 degrees).
fs::path gen_window(const std::string& preset, int size, const std::string& name) {
    const fs::path dir = scratch(name);
    const Run r = lvst_run("-q --threads 2 gen " + preset + " --capture window --size " +
                               std::to_string(size) +
                               " --spp 1 --format jpg --views 40 --lights 9 -o \"" +
                               (dir / "btf").string() + "\"",
                           dir / "gen.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    return dir / "btf";
}

fit::HeightEstimate estimate(const btf::SampleSource& s) {
    fit::HeightEstimateOptions o;
    o.threads = 2;
    return fit::estimate_height_range(s, o);
}

}  // namespace

TEST_CASE("the height estimate covers the visible relief of windowed deep captures",
          "[fit][height][slow]") {
    // Measured (40 views x 9 lights, JPEG): pile 48 [4.4, 12.0] covers 94% of the true visible
    // heights (its relief 0-11.9, 10%-90% at 5.8-10.7), pile 64 [5.3, 15.9] 96%, stalks 48
    // [-1.8, 11.1] 98%. The 90% asked for leaves room for a different JPEG or scene seed; the
    // upper bounds keep the layers from being spread over depths the capture does not have
    // (each spare texel widens their spacing).
    struct Case {
        std::string preset;
        int size;
    };
    for (const Case& c : {Case{"pile", 48}, Case{"pile", 64}, Case{"stalks", 48}}) {
        DYNAMIC_SECTION(c.preset << " " << c.size) {
            const fs::path data = gen_window(c.preset, c.size, c.preset + std::to_string(c.size));
            const btf::BtfDataset set = btf::open_dataset(data);
            REQUIRE_FALSE(set.tileable);
            const btf::SampleStore store = btf::SampleStore::load(set, 2);
            const btf::SampleSource source = btf::make_sample_source(set, store);
            const fit::HeightEstimate est = estimate(source);
            INFO(est.explanation);
            REQUIRE(est.found);
            const groundtruth::VisibleHeights truth = groundtruth::read_truth_visible_heights(data);
            INFO("truth " << truth.min << ".." << truth.max << ", estimate " << est.bottom << ":"
                          << est.top);
            CHECK(groundtruth::truth_height_coverage(data, est.bottom, est.top) >= 0.9);
            // Not a range that covers by being huge: within a quarter of the window beyond the
            // visible heights on either side.
            CHECK(est.top <= truth.max + 0.25 * c.size);
            CHECK(est.bottom >= truth.min - 0.25 * c.size);
            // It searched deeper than the relief (the old search stopped near 4 texels).
            CHECK(est.searched_top >= truth.max);
        }
    }
}

TEST_CASE("the height estimate compares only pixels inside the window", "[fit][height]") {
    // The same 48x48 window, alone and inside a 72x72 image whose outside is noise or black
    // and marked invalid by the masks: the estimate works on the valid pixels only, so all
    // three give the same range, to the bit.
    const fs::path data = gen_window("pile", 48, "outside");
    const btf::BtfDataset set = btf::open_dataset(data);
    const btf::SampleStore store = btf::SampleStore::load(set, 2);
    const btf::SampleSource window = btf::make_sample_source(set, store);
    const int pad = 12, big = set.width + 2 * pad;
    auto padded = [&](bool noise) {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> u(0.f, 1.f);
        std::vector<RgbImage> images;
        std::vector<DirectionPair> dirs;
        std::vector<ValidityMask> masks;
        std::vector<float> rgb(static_cast<std::size_t>(set.width) * set.height * 3);
        for (std::size_t k = 0; k < window.size(); ++k) {
            window.decode(k, rgb);
            RgbImage img(big, big);
            ValidityMask mask(img.pixel_count(), 0);
            for (int y = 0; y < big; ++y)
                for (int x = 0; x < big; ++x) {
                    const bool inside =
                        x >= pad && y >= pad && x < pad + set.width && y < pad + set.height;
                    float* p = img.pixel(x, y);
                    for (int ch = 0; ch < 3; ++ch)
                        p[ch] = inside ? rgb[(static_cast<std::size_t>(y - pad) * set.width +
                                              (x - pad)) * 3 + ch]
                                       : (noise ? u(rng) : 0.f);
                    mask[static_cast<std::size_t>(y) * big + x] = inside;
                }
            images.push_back(std::move(img));
            dirs.push_back(window.directions[k]);
            masks.push_back(std::move(mask));
        }
        return btf::make_sample_source(std::move(images), std::move(dirs), false, std::move(masks));
    };
    const fit::HeightEstimate alone = estimate(window);
    INFO(alone.explanation);
    REQUIRE(alone.found);
    for (bool noise : {true, false}) {
        const fit::HeightEstimate e = estimate(padded(noise));
        INFO((noise ? "noise outside: " : "black outside: ") << e.explanation);
        CHECK(e.found == alone.found);
        CHECK(e.bottom == alone.bottom);
        CHECK(e.top == alone.top);
        CHECK(e.textured_fraction == alone.textured_fraction);
    }
}

TEST_CASE("fit --layers 3 on a capture with nothing to measure fits over the fallback range",
          "[fit][height][cli][slow]") {
    // A flat, untextured Lambert plane seen as a 48x48 window: every image is one colour, so no
    // parallax can be measured. Radiance Kd cos(theta_i) (the model's convention, Li = 1).
    const fs::path dir = scratch("flat");
    btf::BtfDataset set;
    set.root = dir / "btf";
    fs::create_directories(set.root);  // the writers make no folder above a view's own
    set.width = set.height = 48;
    set.tileable = false;
    const auto dirs = btf::ubo2003_directions();
    std::size_t index = 0;
    for (std::size_t v = 0; v < dirs.size(); v += 2)
        for (std::size_t l = 0; l < dirs.size(); l += 9) {
            btf::BtfSample s;
            s.light_theta = dirs[l].first;
            s.light_phi = dirs[l].second;
            s.view_theta = dirs[v].first;
            s.view_phi = dirs[v].second;
            s.file = btf::ubo2003_file_name(index++, s, ".png");
            RgbImage img(set.width, set.height);
            const float c = std::cos(s.light_theta * 3.14159265f / 180.f);
            for (std::size_t i = 0; i < img.pixel_count(); ++i) {
                img.rgb[i * 3] = 0.5f * c;
                img.rgb[i * 3 + 1] = 0.4f * c;
                img.rgb[i * 3 + 2] = 0.3f * c;
            }
            btf::write_sample_image(set.root / s.file, img, btf::ColorSpace::Srgb);
            set.samples.push_back(s);
        }
    btf::write_manifest(set);

    Run r = lvst_run("fit \"" + set.root.string() + "\" -o \"" + (dir / "m3.lvst").string() +
                         "\" --layers 3 --sweeps 1 --max-samples 32 --threads 2 --refine off",
                     dir / "fit3.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(r.output.find("fell back") != std::string::npos);
    const Material m3 = read_material(dir / "m3.lvst");
    REQUIRE(m3.layer_count() == 3);
    // The fallback range [0, 1/8 of the window side] (fit::fallback_height_range); layer
    // heights are stored as half floats, exact for these values.
    CHECK(m3.layers.front().height == Approx(48.f / 8.f).margin(1e-3));
    CHECK(m3.layers.back().height == Approx(0.f).margin(1e-3));

    // Without --layers: one flat layer at the reference plane, and it says why.
    r = lvst_run("fit \"" + set.root.string() + "\" -o \"" + (dir / "m.lvst").string() +
                     "\" --sweeps 1 --max-samples 32 --threads 2",
                 dir / "fit.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(r.output.find("no height range could be measured") != std::string::npos);
    CHECK(r.output.find("needs no range") != std::string::npos);
    CHECK(read_material(dir / "m.lvst").layer_count() == 1);
}

TEST_CASE("the bottom layer goes on the reference plane when the estimate stops well above it",
          "[fit][height]") {
    // 10:15 with 8 layers: 7 over the range, the opaque one on the ground at h = 0.
    const fit::LayerPlacement deep = fit::place_layers_over_ground(10.f, 15.f, 8);
    REQUIRE(deep.on_ground);
    REQUIRE(deep.heights.size() == 8);
    CHECK(deep.heights.back() == 0.f);
    const std::vector<float> range = fit::layer_heights(10.f, 15.f, 7);
    CHECK(std::equal(range.begin(), range.end(), deep.heights.begin()));
    // A range that starts within one spacing of the plane, or below it, or too few layers to
    // spare one: the layers stay evenly over the range.
    for (const auto& [bottom, top, layers] :
         {std::tuple{0.5f, 5.f, 8}, std::tuple{-1.f, 15.f, 8}, std::tuple{10.f, 15.f, 2}}) {
        const fit::LayerPlacement p = fit::place_layers_over_ground(bottom, top, layers);
        CHECK_FALSE(p.on_ground);
        CHECK(p.heights == fit::layer_heights(bottom, top, layers));
    }
}

TEST_CASE("fit --ground-layer puts the opaque layer on the reference plane, the mesh above it",
          "[fit][height][cli][slow]") {
    // A weave tile with a range given well above its felt: the flag alone places the ground
    // layer (on tiles and given ranges it is off unless asked for).
    const fs::path dir = fs::path(LVST_TEST_TMP) / "ground_layer";
    fs::remove_all(dir);
    fs::create_directories(dir);
    REQUIRE(lvst_run("-q gen weave --capture tile --size 16 --views 27 --lights 9 -o \"" +
                         (dir / "btf").string() + "\"",
                     dir / "gen.log")
                .status == 0);
    const std::string fit = "fit \"" + (dir / "btf").string() + "\" --heights 6:10 --layers 4 "
                            "--sweeps 1 --refine off --threads 2 -o ";
    const Run r = lvst_run(fit + "\"" + (dir / "m.lvst").string() + "\" --ground-layer",
                           dir / "fit.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const Material m = read_material(dir / "m.lvst");
    REQUIRE(m.layers.size() == 4);
    CHECK(m.layers.back().height == 0.f);
    // The mesh keeps the range's bottom, the lowest layer above the ground.
    REQUIRE(m.surface_height.has_value());
    CHECK(*m.surface_height == Approx(6.f));
    CHECK(r.output.find("the bottom layer on the reference plane") != std::string::npos);
    // Without the flag the given range is taken as it is.
    const Run plain = lvst_run(fit + "\"" + (dir / "plain.lvst").string() + "\"", dir / "plain.log");
    REQUIRE(plain.status == 0);
    CHECK(read_material(dir / "plain.lvst").layers.back().height == Approx(6.f));
}

TEST_CASE("the ground layer is the default for an estimated range of a capture window",
          "[fit][height][cli][slow]") {
    // A windowed pile: the estimate stops at the fibres, texels above the ground between them.
    const fs::path dir = fs::path(LVST_TEST_TMP) / "ground_layer_default";
    fs::remove_all(dir);
    fs::create_directories(dir);
    REQUIRE(lvst_run("-q gen pile --size 32 --views 27 --lights 9 -o \"" + (dir / "btf").string() +
                         "\"",
                     dir / "gen.log")
                .status == 0);
    const std::string fit = "fit \"" + (dir / "btf").string() +
                            "\" --layers 4 --sweeps 1 --refine off --threads 2 -o ";  // heights only
    const Run r = lvst_run(fit + "\"" + (dir / "m.lvst").string() + "\"", dir / "fit.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const Material m = read_material(dir / "m.lvst");
    CHECK(m.layers.back().height == 0.f);
    REQUIRE(m.surface_height.has_value());
    CHECK(*m.surface_height > 1.f);
    CHECK(r.output.find("the default for an estimated range") != std::string::npos);
    // --no-ground-layer spreads the layers over the estimated range.
    const Run off = lvst_run(fit + "\"" + (dir / "off.lvst").string() + "\" --no-ground-layer",
                             dir / "off.log");
    REQUIRE(off.status == 0);
    const Material spread = read_material(dir / "off.lvst");
    CHECK(spread.layers.back().height == Approx(*m.surface_height));
    CHECK_FALSE(spread.surface_height.has_value());
}

TEST_CASE("a set with no view near the normal gets a height estimate or the fallback, no crash",
          "[fit][height]") {
    // Every view 40-70 degrees off the normal: the first reference view is an oblique one, whose
    // pairs must then search every candidate (they once went unsearched, and the consensus read
    // empty maps). Whether the oblique pairs agree enough to measure a range depends on the
    // data; either way the estimate explains itself and `lvst fit` goes on.
    const fs::path dir = scratch("no-normal-view");
    const Run g = lvst_run("-q --threads 2 gen pile --capture window --size 40 --spp 1 "
                           "--views '40,0;40,90;50,180;55,270;60,45;65,135;45,225;70,315;"
                           "50,20;60,200' --lights 9 -o \"" + (dir / "btf").string() + "\"",
                           dir / "gen.log");
    INFO(g.output);
    REQUIRE(g.status == 0);
    const btf::BtfDataset set = btf::open_dataset(dir / "btf");
    const btf::SampleStore store = btf::SampleStore::load(set, 2);
    const fit::HeightEstimate e = estimate(btf::make_sample_source(set, store));
    INFO(e.explanation);
    CHECK(!e.explanation.empty());
    CHECK(std::isfinite(e.bottom));
    CHECK(std::isfinite(e.top));
    CHECK(e.top >= e.bottom);
    const Run f = lvst_run("--threads 2 fit \"" + (dir / "btf").string() + "\" --refine off -o \"" +
                               (dir / "m.lvst").string() + "\"",
                           dir / "fit.log");
    INFO(f.output);
    CHECK(f.status == 0);
    CHECK(f.output.find("heights: ") != std::string::npos);
}
