// `lvst fit` and `lvst eval` end to end, on data made by `lvst gen`: a model render of a known
// material (`gen --from`), and ray-traced presets (not made by the model) of different
// thicknesses, where the fit must find its own height range and layer count.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include <lvst/io/material_folder.hpp>

#include "cli_support.hpp"
#include "test_fit_support.hpp"

namespace fs = std::filesystem;
using lvst::test_cli::lvst_run;
using lvst::test_cli::read_json;
using lvst::test_cli::Run;
using namespace lvst;

namespace {

fs::path scratch(const std::string& name) { return lvst::test_cli::scratch_dir("fit_cli", name); }

double psnr_at(const nlohmann::json& j) { return j["overall"]["psnr_srgb"].get<double>(); }

}  // namespace

TEST_CASE("gen --from renders of known materials are fitted back to 40 dB on held-out pairs",
          "[fit][cli][slow]") {
    struct Case {
        std::string name;
        std::vector<float> heights;
        BrdfModel brdf;
        std::string fit_args;
    };
    const Case cases[] = {
        {"three diffuse layers",
         {2.f, 1.f, 0.f},
         BrdfModel::Diffuse,
         "--layers 3 --heights 0:2 --sweeps 8 --max-samples 512"},
        {"one lafortune layer",
         {0.5f},
         BrdfModel::Lafortune,
         "--layers 1 --heights 0:1 --brdf lafortune"},
    };
    for (const Case& c : cases) {
        DYNAMIC_SECTION(c.name) {
            const fs::path dir = scratch("from_model_" + std::to_string(c.heights.size()));
            const Material truth = fit::test::known_material(16, c.heights, c.brdf, 2);
            write_material(truth, dir / "truth.lvst");
            Run r = lvst_run("-q gen --from \"" + (dir / "truth.lvst").string() +
                                 "\" --lights 41 -o \"" + (dir / "btf").string() + "\"",
                             dir / "gen.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            r = lvst_run("-q fit \"" + (dir / "btf").string() + "\" -o \"" +
                             (dir / "fit.lvst").string() +
                             "\" --holdout 0.1 --seed 3 --threads 2 " + c.fit_args,
                         dir / "fit.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            CHECK(r.output.find("held-out") != std::string::npos);  // the summary line
            r = lvst_run("-q eval \"" + (dir / "fit.lvst").string() + "\" \"" +
                             (dir / "btf").string() + "\" --holdout 0.1 --seed 3 --json \"" +
                             (dir / "eval.json").string() + "\"",
                         dir / "eval.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            const nlohmann::json j = read_json(dir / "eval.json");
            CHECK(j["subset"] == "holdout");
            CHECK(j["by_view_theta"].size() == 6);  // the six UBO2003 view rings
            // 8-bit sRGB input caps an exact model at ~59 dB; 40 dB is the solver criterion.
            INFO("held-out PSNR " << psnr_at(j));
            CHECK(psnr_at(j) >= 40.0);
            const Material fitted = read_material(dir / "fit.lvst");
            CHECK(fitted.brdf == c.brdf);
            CHECK(fitted.layer_count() == static_cast<int>(c.heights.size()));
            CHECK(fitted.fit.seconds > 0.0);
            CHECK(fitted.fit.samples > 0);
            CHECK(fitted.fit.rmse >= 0.0);
        }
    }
}

TEST_CASE(
    "fit with no options estimates the height range of gen presets of different "
    "thicknesses and resolutions",
    "[fit][cli][slow]") {
    struct Case {
        std::string preset;
        int size;
        float height;         // the preset's relief (top of the volume) in texels
        float lowest_needed;  // the layers must reach down to here at least
        int min_layers;       // what a sensible choice gives at least
    };
    // A single plane at 1 texel (the one surface of the scene must lie inside the range), and a
    // 3 texel carpet pile on a 24 texel tile (what is seen of it is its upper part: the layers
    // must reach at least half a texel into it).
    for (const Case& c : {Case{"plane", 16, 1.f, 1.f, 1}, Case{"carpet", 24, 3.f, 2.5f, 3}}) {
        DYNAMIC_SECTION(c.preset << " " << c.size) {
            const fs::path dir = scratch("auto_" + c.preset);
            const std::string h = std::to_string(c.height);
            Run r =
                lvst_run("-q gen " + c.preset + " --size " + std::to_string(c.size) + " --height " +
                             h + " --lights 9 -o \"" + (dir / "btf").string() + "\"",
                         dir / "gen.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            r = lvst_run("fit \"" + (dir / "btf").string() + "\" -o \"" +
                             (dir / "m.lvst").string() +
                             "\" --sweeps 1 --max-samples 64 --refine off --threads 2",  // heights only
                         dir / "fit.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            // It says what it picked and why.
            REQUIRE(r.output.find("heights: ") != std::string::npos);
            REQUIRE(r.output.find("layers: ") != std::string::npos);
            const Material m = read_material(dir / "m.lvst");
            // The top layer sits near the top of the relief: within a texel (the estimate sees
            // the visible surface, which lies a little below a rounded top).
            CHECK(m.layers.front().height == Approx(c.height).margin(1.0));
            CHECK(m.layer_count() >= c.min_layers);
            // Both scenes stand on the reference plane the images are rectified to: nothing
            // lies below it, and the layers reach down into what is seen.
            // The estimate keeps a lower bound it measured below h = 0 (only the margin stops
            // there); the measurement near 0 is good to about two candidate steps (0.25 each):
            // the carpet window measures -0.28 for its 3% percentile.
            CHECK(m.layers.back().height >= -0.5f);
            CHECK(m.layers.back().height <= c.lowest_needed);
        }
    }
}

TEST_CASE("on ray-traced presets the layered fit beats a one-layer fit, clearly at grazing views",
          "[fit][cli][slow]") {
    struct Case {
        std::string preset;
        std::string gen_args;
        double held_gain;     // required gain in dB on held-out pairs...
        double grazing_gain;  // ...and on the views at 76-80 degrees
    };
    // Measured on these sets (24x24, 27 lights, scene seeds 1, 2, 3), layered vs one layer, dB:
    //   pebbles  held out +3.9, +3.7, +3.7   grazing +3.3, +3.1, +2.7  (layered ~17 dB there)
    //   carpet   held out +0.9, +1.0, +1.1   grazing +1.3, +1.4, +1.6  (layered ~15.8 dB)
    //   weave    held out +2.7, +2.7, +2.7   grazing +5.1, +5.1, +5.0  (layered ~19 dB)
    // With the phase weight fitted (lvst fit's default), the one-layer fit gains most at grazing
    // views (it holds the backscatter too): pebbles grazing +1.9 (layered 17.07, one layer
    // 15.15 dB), held out +3.2.
    // Neither fit comes close to the ray-traced truth, so each threshold sits 0.3-1.5 dB below
    // the smallest measured gain. The carpet's thin fibres are what an LVST holds worst (a
    // texel cannot hold a fibre's silhouette), and a flat texture at the right height already
    // reproduces much of its fuzz: its gains are the smallest.
    // The carpet is left out to keep the suite short: its gains were the smallest, and its
    // windowed capture is checked against kNN (test_capture_targets.cpp).
    const Case cases[] = {
        {"pebbles", "--height 4", 2.5, 1.5},
        {"weave", "", 2.0, 3.5},
    };
    for (const Case& c : cases) {
        DYNAMIC_SECTION(c.preset) {
            const fs::path dir = scratch("layered_vs_flat_" + c.preset);
            // Tiles: the figures below were measured on tileable data (capture windows have
            // their own tests, where the layers also reach beyond the window).
            const std::string gen =
                "-q gen " + c.preset + " --capture tile --size 24 --lights 27 " + c.gen_args;
            Run r = lvst_run(gen + " -o \"" + (dir / "btf").string() + "\"", dir / "gen.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            // The same scene seen at 76, 78 and 80 degrees, a test set of its own.
            r = lvst_run(gen + " --grazing -o \"" + (dir / "grazing").string() + "\"",
                         dir / "gen_g.log");
            REQUIRE(r.status == 0);
            const std::string common = " --holdout 0.15 --seed 5 --threads 2";
            // The layered fit as a user gets it: height range estimated from the data, layer
            // count chosen to match.
            r = lvst_run("-q fit \"" + (dir / "btf").string() + "\" -o \"" +
                             (dir / "layered.lvst").string() + "\"" + common,
                         dir / "fit_layered.log");
            INFO(r.output);
            REQUIRE(r.status == 0);
            // The one-layer fit sits at the middle of the same estimated range (its best single
            // height; the estimate sees only training pairs, so both fits get the same range).
            r = lvst_run("-q fit \"" + (dir / "btf").string() + "\" -o \"" +
                             (dir / "flat.lvst").string() + "\" --layers 1" + common,
                         dir / "fit_flat.log");
            REQUIRE(r.status == 0);
            auto eval = [&](const std::string& m, const std::string& set,
                            const std::string& extra) {
                const fs::path json = dir / (m + "_" + set + ".json");
                const Run e = lvst_run("-q eval \"" + (dir / (m + ".lvst")).string() + "\" \"" +
                                           (dir / set).string() + "\" " + extra + " --json \"" +
                                           json.string() + "\"",
                                       dir / (m + "_" + set + ".log"));
                REQUIRE(e.status == 0);
                return psnr_at(read_json(json));
            };
            const double layered_held = eval("layered", "btf", "--holdout 0.15 --seed 5");
            const double flat_held = eval("flat", "btf", "--holdout 0.15 --seed 5");
            const double layered_grazing = eval("layered", "grazing", "");
            const double flat_grazing = eval("flat", "grazing", "");
            INFO("held-out: layered " << layered_held << " dB, one layer " << flat_held
                                      << " dB; grazing: " << layered_grazing << " vs "
                                      << flat_grazing << " dB");
            CHECK(layered_held > flat_held + c.held_gain);
            // "Clearly" at the 76-80 degree views, where a flat texture's missing parallax
            // shows most.
            CHECK(layered_grazing > flat_grazing + c.grazing_gain);
        }
    }
}

TEST_CASE("fit and eval reject bad input with one line naming the problem", "[fit][cli]") {
    const fs::path dir = scratch("bad_input");
    Run r = lvst_run(
        "fit \"" + (dir / "missing").string() + "\" -o \"" + (dir / "m.lvst").string() + "\"",
        dir / "missing.log");
    CHECK(r.status != 0);
    CHECK(r.output.find("lvst: error:") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "m.lvst"));
    r = lvst_run("-q gen plane --size 8 --lights 2 --views 2 -o \"" + (dir / "btf").string() + "\"",
                 dir / "gen.log");
    REQUIRE(r.status == 0);
    r = lvst_run("fit \"" + (dir / "btf").string() + "\" -o \"" + (dir / "m.lvst").string() +
                     "\" --brdf phong",
                 dir / "brdf.log");
    CHECK(r.status != 0);
    CHECK(r.output.find("--brdf") != std::string::npos);
    r = lvst_run("fit \"" + (dir / "btf").string() + "\" -o \"" + (dir / "m.lvst").string() +
                     "\" --holdout 1.5",
                 dir / "holdout.log");
    CHECK(r.status != 0);
    CHECK(r.output.find("--holdout") != std::string::npos);
    r = lvst_run(
        "eval \"" + (dir / "nothing.lvst").string() + "\" \"" + (dir / "btf").string() + "\"",
        dir / "eval.log");
    CHECK(r.status != 0);
    CHECK(r.output.find("lvst: error:") != std::string::npos);
}

// The outlier screen as a user meets it: a capture with a flashed and a misregistered frame
// has both left out, named on stderr; a clean capture loses nothing; --keep-outliers fits all.
TEST_CASE("fit leaves out a flashed and a misregistered frame, and says so", "[fit][cli][slow]") {
    const fs::path dir = scratch("outliers");
    REQUIRE(lvst_run("-q gen pile --size 32 --views 27 --lights 27 -o \"" +
                         (dir / "btf").string() + "\"",
                     dir / "gen.log")
                .status == 0);
    const std::string quick = " --layers 1 --sweeps 1 --max-samples 16 --threads 2 -o ";
    const Run clean = lvst_run("fit \"" + (dir / "btf").string() + "\"" + quick + "\"" +
                                   (dir / "clean.lvst").string() + "\"",
                               dir / "clean.log");
    INFO(clean.output);
    REQUIRE(clean.status == 0);
    CHECK(clean.output.find("outliers: none among 729 samples") != std::string::npos);

    // Spoil two frames in place: sample 100 x 8 (clipped where the PNG saturates), sample 400
    // shifted 3 texels along x (wrapping round).
    const btf::BtfDataset set = btf::open_dataset(dir / "btf");
    RgbImage flash = btf::load_sample_linear(set, 100);
    for (float& v : flash.rgb) v = std::min(v * 8.f, 1.f);
    btf::write_sample_image(set.root / set.samples[100].file, flash, set.color_space);
    const RgbImage frame = btf::load_sample_linear(set, 400);
    RgbImage moved = frame;
    for (int y = 0; y < frame.height; ++y)
        for (int x = 0; x < frame.width; ++x)
            for (int c = 0; c < 3; ++c)
                moved.pixel(x, y)[c] = frame.pixel((x + 3) % frame.width, y)[c];
    btf::write_sample_image(set.root / set.samples[400].file, moved, set.color_space);

    const Run spoiled = lvst_run("fit \"" + (dir / "btf").string() + "\"" + quick + "\"" +
                                     (dir / "spoiled.lvst").string() + "\"",
                                 dir / "spoiled.log");
    INFO(spoiled.output);
    REQUIRE(spoiled.status == 0);
    CHECK(spoiled.output.find("outliers: 2 of 729 samples left out of the fit: 1 brighter, 0 "
                              "darker than their neighbours, 1 shifted") != std::string::npos);
    CHECK(spoiled.output.find("to 727 samples") != std::string::npos);
    const Run all = lvst_run("fit \"" + (dir / "btf").string() + "\"" + quick + "\"" +
                                 (dir / "all.lvst").string() + "\" --keep-outliers",
                             dir / "all.log");
    REQUIRE(all.status == 0);
    CHECK(all.output.find("outliers:") == std::string::npos);
    CHECK(all.output.find("to 729 samples") != std::string::npos);
}

// What each export format costs on the material's own data set, as `lvst export` prints it,
// for a fitted Lafortune material (the fit's source is found from material.json). Bounds: the
// 8-bit grids of a 64-texel-range channel move renders by well under one sRGB code (measured
// 53-55 dB against the material's renders and +0.000 to +0.001 dB on the data for the
// presets' fits); 16 bits by nothing an 8-bit image shows.
TEST_CASE("lvst export: the cost of each format on the fit's own data set", "[fit][cli][export][slow]") {
    const fs::path dir = scratch("export");
    REQUIRE(lvst_run("-q gen weave --size 32 --views 27 --lights 27 -o \"" +
                         (dir / "btf").string() + "\"",
                     dir / "gen.log")
                .status == 0);
    REQUIRE(lvst_run("fit \"" + (dir / "btf").string() +
                         "\" --layers 3 --brdf lafortune --sweeps 1 --max-samples 32 --refine off "
                         "--threads 2 "
                         "-o \"" + (dir / "m.lvst").string() + "\"",
                     dir / "fit.log")
                .status == 0);
    const auto figures = [&](const std::string& format) {
        const Run r = lvst_run("export \"" + (dir / "m.lvst").string() + "\" -o \"" +
                                   (dir / (format + ".lvst")).string() + "\" --format " + format +
                                   " --samples 64",
                               dir / (format + ".log"));
        INFO(r.output);
        REQUIRE(r.status == 0);
        double against = 0, psnr = 0, original = 0, delta = 0;
        const std::string label = "renders against the material's: ";
        const auto at = r.output.find(label);
        REQUIRE(at != std::string::npos);
        const std::string rest = r.output.substr(at + label.size());
        against = rest.rfind("identical", 0) == 0 ? 1e9 : std::atof(rest.c_str());
        const auto on = r.output.find(" samples of ");
        REQUIRE(on != std::string::npos);
        const auto p = r.output.find("PSNR ", on);
        REQUIRE(std::sscanf(r.output.c_str() + p, "PSNR %lf dB, the material %lf dB (%lf dB)",
                            &psnr, &original, &delta) == 3);
        return std::array<double, 3>{against, psnr, delta};
    };
    const auto png8 = figures("png8");
    CHECK(png8[0] > 45.0);
    CHECK(std::abs(png8[2]) < 0.1);
    const auto png16 = figures("png16");
    CHECK(png16[0] > 70.0);
    CHECK(std::abs(png16[2]) < 0.01);
    const auto half = figures("exr-half");
    CHECK(half[0] == 1e9);  // the toolkit's own format: the same values
    CHECK(half[2] == 0.0);
}

// `--layers auto --brdf auto` as docs/fitting.md (Choosing the model) states it: a flat textured
// plane gets one layer, a deep windowed preset more than one, a diffuse-only scene a diffuse
// BRDF. The candidates run with a short budget (1 sweep, 64 samples per solve) on 24x24 captures
// of 27 x 27 directions so that the whole case takes seconds; the choice depends on the
// candidates' held-out errors, which keep their order at this budget (measured: plane 33.2 dB
// for 1 layer, 28.3 for 4, 32.4 for 7; weave 14.2 for 1, 15.3 for 4, 15.2 for 8).
TEST_CASE("fit --layers auto --brdf auto chooses the smallest model the data needs",
          "[fit][cli][auto][slow]") {
    const fs::path dir = scratch("auto");
    // The short budget leaves out the joint refinement too: refined, the plane's 7-layer
    // candidate (35.1 dB) passes its 1-layer one (34.6), whose single layer sits at the middle
    // of the estimated range 1.28:2.70, a texel above the plane at 1.
    const std::string quick = " --sweeps 1 --max-samples 64 --refine off --threads 2";
    const auto fit_auto = [&](const std::string& set, const std::string& args) {
        const Run r = lvst_run("fit \"" + (dir / set).string() + "\" -o \"" +
                                   (dir / (set + ".lvst")).string() + "\" " + args + quick,
                               dir / (set + ".log"));
        INFO(r.output);
        REQUIRE(r.status == 0);
        REQUIRE(r.output.find("auto: chose ") != std::string::npos);
        return read_material(dir / (set + ".lvst"));
    };
    const std::string gen = "-q gen ";
    const std::string dirs = " --size 24 --views 27 --lights 27 -o ";
    REQUIRE(lvst_run(gen + "plane" + dirs + "\"" + (dir / "plane").string() + "\"",
                     dir / "gen-plane.log")
                .status == 0);
    CHECK(fit_auto("plane", "--layers auto").layer_count() == 1);
    REQUIRE(lvst_run(gen + "weave" + dirs + "\"" + (dir / "weave").string() + "\"",
                     dir / "gen-weave.log")
                .status == 0);
    CHECK(fit_auto("weave", "--layers auto").layer_count() > 1);
    // A diffuse scene rendered by the model itself: the lobe has nothing to explain.
    write_material(fit::test::known_material(16, {2.f, 0.f}, BrdfModel::Diffuse, 4),
                   dir / "known.lvst");
    REQUIRE(lvst_run("-q gen --from \"" + (dir / "known.lvst").string() +
                         "\" --views 27 --lights 27 -o \"" + (dir / "diffuse").string() + "\"",
                     dir / "gen-diffuse.log")
                .status == 0);
    const Material d = fit_auto("diffuse", "--layers auto --brdf auto");
    CHECK(d.brdf == BrdfModel::Diffuse);
    // --target-psnr and --max-bytes need a choice to make.
    const Run bad = lvst_run("fit \"" + (dir / "plane").string() + "\" -o \"" +
                                 (dir / "x.lvst").string() + "\" --target-psnr 30",
                             dir / "bad.log");
    CHECK(bad.status != 0);
    CHECK(bad.output.find("need --layers auto or --brdf auto") != std::string::npos);
    const Run bad_layers = lvst_run("fit \"" + (dir / "plane").string() + "\" -o \"" +
                                        (dir / "x.lvst").string() + "\" --layers many",
                                    dir / "bad-layers.log");
    CHECK(bad_layers.status != 0);
    CHECK(bad_layers.output.find("--layers 'many': expected 1..16 or auto") != std::string::npos);
}
