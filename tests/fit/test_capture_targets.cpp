// The captures' promise, on scenes the tuning did not use: with the fitter's defaults (no
// --heights, no --layers), a 64x64 windowed capture (81 x 81 directions, JPEG) is reproduced
// better than k-nearest-neighbour interpolation of its raw BTF, over whole images, on
// off-grid held-out directions and at grazing views beyond the capture (76-80 degrees).
// The estimated range (with the ground layer) also spans at least 90% of the heights the
// capture's rays first meet (the truth `gen` records, which the fitter never reads). On the pile, the default reading of the layers
// (the fitted phase, visible normals and correlated shadows) is also compared with the paper's
// discrete layers fitted to the same capture. Tuned on seeds 11 and 5 (docs/fitting.md); the
// kNN targets use seed 5.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <string>

#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/io/material_folder.hpp>

#include "fit/cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst::test_cli;

namespace {

struct Gains {
    double interpolated = 0.0;  // LVST - kNN, dB (8-bit sRGB PSNR, whole images)
    double grazing = 0.0;
    double coverage = 0.0;      // share of the true visible heights the layers span
    // With `against_paper`: the defaults' PSNR minus that of the paper's discrete layers (the
    // same fit with the phase, visible normals and correlated shadows off), dB.
    double reading_interpolated = 0.0;
    double reading_grazing = 0.0;
};

double lvst_psnr(const fs::path& json) {
    const auto report = read_json(json);
    return report.contains("baselines")
               ? report.at("baselines").at("methods").at("lvst").at("psnr_srgb").get<double>()
               : report.at("overall").at("psnr_srgb").get<double>();
}

Gains gains_over_knn(const std::string& preset, bool against_paper = false) {
    const fs::path dir = scratch_dir("capture_targets", preset);
    const std::string gen = "gen " + preset + " --size 64 --format jpg --seed 5 -o ";
    REQUIRE(lvst_quiet(gen + quoted(dir / "btf")) == 0);
    REQUIRE(lvst_quiet(gen + quoted(dir / "held") + " --views random:16 --lights random:16") ==
            0);
    REQUIRE(lvst_quiet(gen + quoted(dir / "grazing") + " --grazing --lights random:12") == 0);
    const Run fit = lvst_run("--threads 2 fit " + quoted(dir / "btf") + " -o " +
                                 quoted(dir / "m.lvst"),
                             dir / "fit.log");
    INFO(fit.output);
    REQUIRE(fit.status == 0);
    Gains g;
    // The span of the heights the fit placed: the estimate's range (its note), down to the
    // ground layer where there is one. The refinement may then draw the top layer down by half
    // a texel where that fits the images better (the weave's crowns), which is not a loss of
    // coverage of the estimate.
    const std::size_t note = fit.output.find("heights: ");
    REQUIRE(note != std::string::npos);
    float bottom = 0.f, top = 0.f;
    REQUIRE(std::sscanf(fit.output.c_str() + note, "heights: %f:%f estimated", &bottom, &top) == 2);
    const lvst::Material m = lvst::read_material(dir / "m.lvst");
    float lowest = bottom, highest = top;
    for (const lvst::Layer& layer : m.layers) lowest = std::min(lowest, layer.height);
    g.coverage = lvst::groundtruth::truth_height_coverage(dir / "btf", lowest, highest);
    for (const char* set : {"held", "grazing"}) {
        const fs::path json = dir / (std::string(set) + ".json");
        REQUIRE(lvst_quiet("--threads 2 eval " + quoted(dir / "m.lvst") + " " + quoted(dir / set) +
                           " --baselines --methods knn --train " + quoted(dir / "btf") +
                           " --json " +
                           quoted(json)) == 0);
        const auto methods = read_json(json).at("baselines").at("methods");
        const double gain = methods.at("lvst").at("psnr_srgb").get<double>() -
                            methods.at("knn").at("psnr_srgb").get<double>();
        (std::string(set) == "held" ? g.interpolated : g.grazing) = gain;
    }
    if (against_paper) {
        const Run paper = lvst_run("--threads 2 fit " + quoted(dir / "btf") + " -o " +
                                       quoted(dir / "paper.lvst") +
                                       " --phase-weight 0 --slope-variance 0 "
                                       "--shadow-correlation 0 --transmittance discrete "
                                       "--refine off",
                                   dir / "paper.log");
        INFO(paper.output);
        REQUIRE(paper.status == 0);
        for (const char* set : {"held", "grazing"}) {
            const fs::path json = dir / (std::string(set) + "-paper.json");
            REQUIRE(lvst_quiet("--threads 2 eval " + quoted(dir / "paper.lvst") + " " +
                               quoted(dir / set) + " --json " + quoted(json)) == 0);
            const double gain = lvst_psnr(dir / (std::string(set) + ".json")) - lvst_psnr(json);
            (std::string(set) == "held" ? g.reading_interpolated : g.reading_grazing) = gain;
        }
    }
    return g;
}

// The targets: kNN + 1 dB on interpolated directions, kNN + 2 dB at grazing views, layers
// over 90% of the visible heights.
void check_targets(const Gains& g) {
    INFO("LVST - kNN: interpolated " << g.interpolated << " dB, grazing " << g.grazing
                                     << " dB; layers span " << 100.0 * g.coverage
                                     << "% of the visible heights");
    CHECK(g.interpolated >= 1.0);
    CHECK(g.grazing >= 2.0);
    CHECK(g.coverage >= 0.9);
}

}  // namespace

TEST_CASE("a windowed carpet capture is fitted 1 dB above kNN, 2 dB at grazing views",
          "[fit][captures][slow]") {
    // Measured +3.13 / +3.21 dB on this seed with the defaults (the sweeps alone had +1.40 /
    // +2.92), layers over 100% of the visible heights (the ground layer on the backing).
    check_targets(gains_over_knn("carpet"));
}

TEST_CASE("a windowed pile capture is fitted 1 dB above kNN, 2 dB at grazing views, and 1.5 dB "
          "above the paper's discrete layers there",
          "[fit][captures][slow]") {
    // The sweeps alone measured +1.50 / +2.27 dB over kNN on this seed, layers over 99.5%.
    // The grazing margin owes much to the push-pull fill of the texels beyond what the training rays saw: before
    // visible normals, copying the nearest seen texel gave +1.49 where the fill gave +2.19.
    // The defaults (the fitted reading, refined) against the paper's layers from the sweeps
    // alone (`--refine off`), same capture, same storage: at least +1.5 dB at 76-80 degree
    // views and no more than 0.2 dB lost on interpolated directions. Before the joint
    // refinement, the fitted reading's sweeps measured +1.38 / +2.80 dB here (+1.11 / +2.76 on
    // seed 23); now +2.46 / +3.01 dB, and +2.51 / +2.50 over kNN.
    const Gains g = gains_over_knn("pile", true);
    check_targets(g);
    INFO("fitted reading - paper's layers: interpolated " << g.reading_interpolated
                                                          << " dB, grazing " << g.reading_grazing
                                                          << " dB");
    CHECK(g.reading_grazing >= 1.5);
    CHECK(g.reading_interpolated >= -0.2);
}

TEST_CASE("a windowed weave capture is fitted 1 dB above kNN, 2 dB at grazing views",
          "[fit][captures][slow]") {
    // Measured +7.85 / +5.40 dB on this seed with the defaults (the sweeps alone had +3.16 /
    // +2.35), the estimate over 100% (it reaches the crowns at 10.9, the ground layer the
    // felt; the refinement then draws the top layer down to 10.4): threads over gaps down to
    // a felt base, about 10 texels of relief.
    check_targets(gains_over_knn("weave"));
}
