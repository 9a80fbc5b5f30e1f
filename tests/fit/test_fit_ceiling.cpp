// The ceiling of the fit: a BTF rendered by the model itself from a known deep stack has an
// exact answer, so how close the fit comes to it measures the fitter, not the model. The known
// stacks are what a user gets: `lvst fit` of a ray-traced fibre pile (in the fitted reading)
// and of a weave (in the paper's reading), 8 layers over the ground, layers reaching beyond the
// window; `lvst gen --from` renders them to 8-bit sRGB PNG images, and `lvst fit` fits those
// again, with the known heights and with the heights it estimates (docs/fitting.md, Joint
// refinement).
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include <lvst/io/material_folder.hpp>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using lvst::test_cli::lvst_run;
using lvst::test_cli::quoted;
using lvst::test_cli::Run;
using namespace lvst;

namespace {

struct Psnr {
    double train = 0.0, held_out = 0.0;
    double sweeps_train = 0.0;  // the sweeps' training PSNR, on the same probe as `train`
};

// The training and held-out PSNR of `lvst fit`'s summary line, and the sweeps' training PSNR
// it gives before them for a refined fit.
Psnr summary_psnr(const std::string& output) {
    Psnr p;
    const std::size_t train = output.find("train RMSE");
    const std::size_t sweeps = output.find("(the sweeps alone");
    const std::size_t held = output.find("held-out RMSE");
    REQUIRE(train != std::string::npos);
    REQUIRE(sweeps != std::string::npos);
    REQUIRE(held != std::string::npos);
    double rmse = 0.0;
    REQUIRE(std::sscanf(output.c_str() + train, "train RMSE %lf PSNR %lf", &rmse, &p.train) == 2);
    REQUIRE(std::sscanf(output.c_str() + sweeps, "(the sweeps alone %lf", &p.sweeps_train) == 1);
    REQUIRE(std::sscanf(output.c_str() + held, "held-out RMSE %lf PSNR %lf", &rmse, &p.held_out) == 2);
    return p;
}

struct Ceiling {
    Psnr refined, estimated;
};

// Fits a ray-traced capture of `preset` (the known stack, with `truth_args`), renders it with
// the model and fits that: with the known heights (the summary line gives the sweeps' error
// before the joint refinement as well, the figure `--refine off` reports), and with the
// estimated heights (the defaults) when `with_estimate`.
Ceiling fit_known_stack(const std::string& preset, const std::string& truth_args,
                        bool with_estimate = true) {
    const fs::path dir = lvst::test_cli::scratch_dir("fit_ceiling", preset);
    const std::string directions = " --size 32 --seed 41 --views 41 --lights 41 ";
    Run r = lvst_run("-q gen " + preset + directions + "-o " + quoted(dir / "capture"),
                     dir / "gen.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    r = lvst_run("-q --threads 2 fit " + quoted(dir / "capture") + " -o " + quoted(dir / "truth.lvst") +
                     " --seed 41 --fixed-heights " + truth_args,
                 dir / "truth.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const Material truth = read_material(dir / "truth.lvst");
    REQUIRE(truth.layer_count() == 8);
    r = lvst_run("-q gen --from " + quoted(dir / "truth.lvst") +
                     " --views 41 --lights 41 -o " + quoted(dir / "known"),
                 dir / "known.log");
    INFO(r.output);
    REQUIRE(r.status == 0);

    // The known heights as `lvst fit` laid them out (the truth keeps them: --fixed-heights):
    // the ground on h = 0 under seven layers spread evenly over a range, or all eight over it.
    const bool ground = truth.layers.back().height == 0.f &&
                        truth.layers[6].height - 0.f > truth.layers[5].height - truth.layers[6].height;
    char heights[96];
    std::snprintf(heights, sizeof heights, " --layers 8 --heights %.6f:%.6f %s",
                  double(truth.layers[ground ? 6 : 7].height), double(truth.layers[0].height),
                  ground ? "--ground-layer" : "--no-ground-layer");
    const std::string fit = "-q --threads 2 fit " + quoted(dir / "known") + " --holdout 0.1 --seed 41 ";
    Ceiling c;
    r = lvst_run(fit + "-o " + quoted(dir / "refined.lvst") + heights, dir / "refined.log");
    INFO(r.output);
    REQUIRE(r.status == 0);
    c.refined = summary_psnr(r.output);
    if (with_estimate) {
        r = lvst_run(fit + "-o " + quoted(dir / "estimated.lvst"), dir / "estimated.log");
        INFO(r.output);
        REQUIRE(r.status == 0);
        c.estimated = summary_psnr(r.output);
    }
    WARN(preset << ": known heights, sweeps only " << c.refined.sweeps_train << " dB, refined "
                << c.refined.train << " / " << c.refined.held_out
                << " dB; estimated heights, refined " << c.estimated.train << " / "
                << c.estimated.held_out << " dB (train / held out)");
    return c;
}

}  // namespace

TEST_CASE("a known fibre stack in the fitted reading is fitted back to 38 dB, the sweeps alone "
          "stay far below",
          "[fit][ceiling][slow]") {
    // Measured 41.6 / 40.7 dB (train / held out) with the known heights, 24.7 from the sweeps
    // alone; 35.5 / 35.0 with the estimated heights, which the refinement moves (33.3 / 32.8
    // with them kept). Margins of about 2.5 dB: the figures move by tenths of a decibel with
    // the sample order.
    const Ceiling c = fit_known_stack("pile", "");
    CHECK(c.refined.train >= 38.0);
    CHECK(c.refined.held_out >= 37.0);
    CHECK(c.refined.train >= c.refined.sweeps_train + 10.0);
    CHECK(c.estimated.train >= 33.0);
    CHECK(c.estimated.held_out >= 32.5);
}

TEST_CASE("a known woven stack in the paper's reading gains 10 dB over the sweeps alone",
          "[fit][ceiling][slow]") {
    // Measured 31.2 / 30.8 dB with the known heights (the refinement moves them a little:
    // 31.8 / 31.3 kept), 19.7 from the sweeps alone. This stack needs more than the default budget: the sweeps'
    // search picks a correlation length the truth does not have (docs/fitting.md, The fitted
    // reading against the paper's layers), which the refinement only brings down to 2.4
    // texels, and 5 more passes of refinement in the paper's reading climb on to 45.8 dB
    // (docs/fitting.md, Joint refinement).
    // The estimated heights are checked on the pile (above) only, to keep the suite short.
    const Ceiling c = fit_known_stack("weave", "--phase-weight 0 --slope-variance 0 --shadow-correlation 0",
                                      /*with_estimate=*/false);
    CHECK(c.refined.train >= 29.0);
    CHECK(c.refined.held_out >= 28.5);
    CHECK(c.refined.train >= c.refined.sweeps_train + 10.0);
}
