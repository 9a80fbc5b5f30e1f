// A fit of a capture window, end to end through the command line: `render-btf` output of the
// fitted material must be as close to the capture at the borders of its images as in their
// centre (no clamped streaks where oblique views look past the window), unlike a fit whose
// layers stop at the window.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/io/material_folder.hpp>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;

namespace {

fs::path scratch(const std::string& name) {
    return lvst::test_cli::scratch_dir("window_borders", name);
}

int lvst_run(const std::string& args, const fs::path& log, std::string* output = nullptr) {
    const lvst::test_cli::Run r = lvst::test_cli::lvst_run(args, log);
    if (output) *output = r.output;
    return r.status;
}

std::string q(const fs::path& p) { return lvst::test_cli::quoted(p); }

// Mean squared linear error of the rendered set against the capture, over the held-out samples
// whose view is oblique (theta >= 45, where the top layer is met several texels outside the
// window), in the outer `band` pixels of each image and in the rest.
struct BandError {
    double border = 0.0, centre = 0.0;
};

BandError band_error(const fs::path& capture, const fs::path& rendered,
                     const std::vector<std::size_t>& held, int band) {
    const btf::BtfDataset truth_set = btf::open_dataset(capture);
    const btf::BtfDataset render_set = btf::open_dataset(rendered);
    REQUIRE(truth_set.samples.size() == render_set.samples.size());
    BandError e;
    std::size_t nb = 0, nc = 0;
    for (std::size_t k : held) {
        if (truth_set.samples[k].view_theta < 45.f) continue;
        const RgbImage t = btf::load_sample_linear(truth_set, k);
        const RgbImage r = btf::load_sample_linear(render_set, k);
        for (int y = 0; y < t.height; ++y)
            for (int x = 0; x < t.width; ++x) {
                const bool border =
                    x < band || y < band || x >= t.width - band || y >= t.height - band;
                for (int c = 0; c < 3; ++c) {
                    const double d = double(r.pixel(x, y)[c]) - double(t.pixel(x, y)[c]);
                    (border ? e.border : e.centre) += d * d;
                    ++(border ? nb : nc);
                }
            }
    }
    REQUIRE(nb > 0);
    REQUIRE(nc > 0);
    e.border /= double(nb);
    e.centre /= double(nc);
    return e;
}

}  // namespace

TEST_CASE("render-btf of a capture window's fit has no clamped streaks at the image borders",
          "[fit][cli][extents][slow]") {
    const fs::path dir = scratch("stalks");
    // A 32 texel window onto stalks up to 8 texels tall (a quarter of the window): at 60-75
    // degree views the top layer is met 14-30 texels outside the window. Scene seed 3 is not
    // one the fitter's defaults were tuned on.
    REQUIRE(lvst_run("-q gen stalks --size 32 --views 40 --lights 9 --spp 1 --seed 3 -o " +
                         q(dir / "btf"),
                     dir / "gen.log") == 0);
    // A short refinement: both fits get the same, and what is compared is where the layers
    // reach, not how far the refinement climbs.
    const std::string fit_args = " --holdout 0.2 --seed 2 --threads 2 --sweeps 2 --refine 100";
    std::string out;
    REQUIRE(lvst_run("fit " + q(dir / "btf") + " -o " + q(dir / "m.lvst") + fit_args,
                     dir / "fit.log", &out) == 0);
    INFO(out);
    const Material m = read_material(dir / "m.lvst");
    REQUIRE(m.extends_beyond_window());
    // The same layers held to the window, for comparison.
    char heights[64];
    std::snprintf(heights, sizeof heights, "%.4f:%.4f", m.layers.back().height,
                  m.layers.front().height);
    REQUIRE(lvst_run("-q fit " + q(dir / "btf") + " -o " + q(dir / "w.lvst") + fit_args +
                         " --window-only --layers " + std::to_string(m.layer_count()) +
                         " --heights " + heights,
                     dir / "fit_w.log") == 0);
    REQUIRE(lvst_run("-q render-btf " + q(dir / "m.lvst") + " --like " + q(dir / "btf") +
                         " -o " + q(dir / "rm"),
                     dir / "render_m.log") == 0);
    REQUIRE(lvst_run("-q render-btf " + q(dir / "w.lvst") + " --like " + q(dir / "btf") +
                         " -o " + q(dir / "rw"),
                     dir / "render_w.log") == 0);

    const btf::SampleSplit split =
        btf::split_samples(btf::open_dataset(dir / "btf").samples.size(), 0.2, 2);
    const BandError ext = band_error(dir / "btf", dir / "rm", split.holdout, 4);
    const BandError win = band_error(dir / "btf", dir / "rw", split.holdout, 4);
    INFO("layers beyond the window: border MSE " << ext.border << ", centre " << ext.centre);
    INFO("window only: border MSE " << win.border << ", centre " << win.centre);
    // On ray-traced data the model's own error (silhouettes, discrete layers) is much the same
    // everywhere; what differs at the border is what the layers hold there. Measured (scene
    // seeds 3 and 5): the border's MSE is 1.09-1.12x the centre's with layers beyond the
    // window, and the window-only fit's border is 1.63-1.85x that (its centre is also worse:
    // the texels its oblique samples need are missing). The bounds leave room for other scenes.
    CHECK(ext.border <= 1.2 * ext.centre);
    CHECK(win.border >= 1.2 * ext.border);
}
