// The captures' promise, on scenes the tuning did not use: with the fitter's defaults (no
// --heights, no --layers), a 64x64 windowed capture (81 x 81 directions, JPEG) is reproduced
// better than k-nearest-neighbour interpolation of its raw BTF, over whole images, on
// off-grid held-out directions and at grazing views beyond the capture (76-80 degrees).
// The layers also span at least 90% of the heights the capture's rays first meet (the truth
// `gen` records, which the fitter never reads). Tuned on seed 11 (docs/fitting.md); these use
// seed 5.
#include <catch2/catch.hpp>

#include <algorithm>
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
};

Gains gains_over_knn(const std::string& preset) {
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
    const lvst::Material m = lvst::read_material(dir / "m.lvst");
    float lowest = m.layers.front().height, highest = lowest;
    for (const lvst::Layer& layer : m.layers) {
        lowest = std::min(lowest, layer.height);
        highest = std::max(highest, layer.height);
    }
    g.coverage = lvst::groundtruth::truth_height_coverage(dir / "btf", lowest, highest);
    for (const char* set : {"held", "grazing"}) {
        const fs::path json = dir / (std::string(set) + ".json");
        REQUIRE(lvst_quiet("--threads 2 eval " + quoted(dir / "m.lvst") + " " + quoted(dir / set) +
                           " --baselines --train " + quoted(dir / "btf") + " --json " +
                           quoted(json)) == 0);
        const auto methods = read_json(json).at("baselines").at("methods");
        const double gain = methods.at("lvst").at("psnr_srgb").get<double>() -
                            methods.at("knn").at("psnr_srgb").get<double>();
        (std::string(set) == "held" ? g.interpolated : g.grazing) = gain;
    }
    return g;
}

// The targets: kNN + 1 dB on interpolated directions, kNN + 2 dB at grazing views, layers
// over 90% of the visible heights.
void check_targets(const std::string& preset) {
    const Gains g = gains_over_knn(preset);
    INFO("LVST - kNN: interpolated " << g.interpolated << " dB, grazing " << g.grazing
                                     << " dB; layers span " << 100.0 * g.coverage
                                     << "% of the visible heights");
    CHECK(g.interpolated >= 1.0);
    CHECK(g.grazing >= 2.0);
    CHECK(g.coverage >= 0.9);
}

}  // namespace

TEST_CASE("a windowed carpet capture is fitted 1 dB above kNN, 2 dB at grazing views",
          "[fit][captures]") {
    // Measured +1.40 / +2.92 dB on this seed (+1.24 / +3.07 on the tuning seed), layers over
    // 100% of the visible heights (the ground layer on the backing): the margins are what the
    // fit has to spare.
    check_targets("carpet");
}

TEST_CASE("a windowed pile capture is fitted 1 dB above kNN, 2 dB at grazing views",
          "[fit][captures]") {
    // Measured +1.31 / +2.19 dB on this seed, layers over 100%. The grazing margin is the
    // push-pull fill of the texels beyond what the training rays saw: copying the nearest seen
    // texel gave +1.49.
    check_targets("pile");
}

TEST_CASE("a windowed weave capture is fitted 1 dB above kNN, 2 dB at grazing views",
          "[fit][captures]") {
    // Measured +3.16 / +2.35 dB on this seed (+2.86 / +2.56 on the tuning seed), layers over
    // 100% (the estimate reaches the crowns at 10.9, the ground layer the felt): threads over
    // gaps down to a felt base, about 10 texels of relief.
    check_targets("weave");
}
