// The joint refinement's error against its work (docs/speed_vs_error.md, "Joint refinement").
// A material fitted by the layer sweeps alone (`lvst fit --refine off`) is refined on the
// training samples it was fitted to, and at `--points` moments the training, held-out and
// grazing PSNR (whole images, 8-bit sRGB) are printed against the refinement's seconds (the
// evaluations not counted), next to the sweeps' own time in the same run.
//
//   lvst_bench_refine [--preset pile] [--size 64] [--seed 37] [--known] [--images N]
//                     [--batch B] [--step S] [--final-step F] [--loss srgb|linear]
//                     [--fixed-reading] [--fixed-correlation] [--fixed-heights] [--points 8]
//                     [--threads 2] [--work DIR]
//   lvst_bench_refine --data DIR --material M.lvst [--holdout 0.1 --seed S] [--grazing DIR] [...]
//
// With --preset, the data is made with `lvst gen` (a capture window, and held-out and grazing
// views of it); --known refines instead on a model render of the default fit of that capture
// (`lvst gen --from`: an exact answer exists), starting from the sweeps with the known heights.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/joint_refine.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/progress.hpp>

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Runs `lvst ARGS`; false when it fails.
bool run_lvst(const std::string& args) {
    const std::string cmd = std::string("\"") + LVST_EXE + "\" -q " + args;
    std::printf("$ lvst %s\n", args.c_str());
    std::fflush(stdout);
    return std::system(cmd.c_str()) == 0;
}

struct Loaded {
    BtfDataset set;
    SampleStore store;
    SampleSource source;
};

void load(const std::string& folder, int threads, Loaded& out) {
    out.set = open_dataset(folder, {true, threads});
    out.store = SampleStore::load(out.set, threads);
    out.source = make_sample_source(out.set, out.store);
}

}  // namespace

int main(int argc, char** argv) {
    std::string data, material, preset = "pile", work, grazing;
    RefineOptions ro;
    ro.threads = 2;
    ro.images = 0;  // 0: the budget `lvst fit` gives this data set
    int size = 64, points = 8;
    double holdout = 0.1;
    std::uint64_t seed = 37;
    bool known = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--data") data = next();
        else if (a == "--material") material = next();
        else if (a == "--preset") preset = next();
        else if (a == "--work") work = next();
        else if (a == "--grazing") grazing = next();
        else if (a == "--size") size = std::atoi(next().c_str());
        else if (a == "--known") known = true;
        else if (a == "--images") ro.images = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--batch") ro.batch = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--step") ro.step = std::strtof(next().c_str(), nullptr);
        else if (a == "--final-step") ro.final_step = std::strtof(next().c_str(), nullptr);
        else if (a == "--loss") ro.loss = next() == "linear" ? RefineLoss::Linear : RefineLoss::Srgb;
        else if (a == "--fixed-reading")
            ro.refine_phase_weight = ro.refine_slope_variance = ro.refine_shadow_correlation = false;
        else if (a == "--fixed-correlation") ro.refine_shadow_correlation = false;
        else if (a == "--fixed-heights") ro.refine_heights = false;
        else if (a == "--holdout") holdout = std::atof(next().c_str());
        else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--threads") ro.threads = std::atoi(next().c_str());
        else if (a == "--points") points = std::max(1, std::atoi(next().c_str()));
        else {
            std::fprintf(stderr, "unknown argument %s (see the header of bench_refine.cpp)\n", a.c_str());
            return 2;
        }
    }
    ro.seed = seed;
    double sweeps_seconds = -1.0;
    if (data.empty() != material.empty()) {
        std::fprintf(stderr, "--data and --material go together\n");
        return 2;
    }
    if (data.empty()) {
        // Make the data with the command line, as a user would.
        if (work.empty())
            work = (fs::temp_directory_path() /
                    ("lvst_bench_refine_" + preset + "_" + std::to_string(size) + "_" + std::to_string(seed)))
                       .string();
        fs::create_directories(work);
        const std::string gen = preset + " --size " + std::to_string(size) + " --format jpg --seed " +
                                std::to_string(seed);
        const std::string capture = work + "/capture";
        grazing = work + "/grazing";
        if (!fs::exists(capture + "/btf.json") && !run_lvst("gen " + gen + " -o " + capture)) return 1;
        if (!fs::exists(grazing + "/btf.json") &&
            !run_lvst("gen " + gen + " --grazing --lights random:12 -o " + grazing))
            return 1;
        const std::string split = " --holdout " + std::to_string(holdout) + " --seed " + std::to_string(seed);
        data = capture;
        std::string heights;
        if (known) {
            // The known stack: the default fit of the capture, rendered by the model; its layers
            // kept where the fit spaced them evenly (--fixed-heights), so that --heights names them.
            const std::string truth = work + "/truth.lvst";
            if (!fs::exists(truth + "/material.json") &&
                !run_lvst("--threads " + std::to_string(ro.threads) + " fit " + capture + " -o " + truth +
                      " --seed " + std::to_string(seed) + " --fixed-heights"))
                return 1;
            data = work + "/known";
            if (!fs::exists(data + "/btf.json") && !run_lvst("gen --from " + truth + " -o " + data)) return 1;
            const Material t = read_material(truth);
            const bool ground = t.surface_height.has_value() && t.layers.back().height == 0.f;
            char h[96];
            std::snprintf(h, sizeof h, " --layers %d --heights %.6f:%.6f %s", t.layer_count(),
                          double(t.layers[t.layer_count() - (ground ? 2 : 1)].height),
                          double(t.layers[0].height), ground ? "--ground-layer" : "--no-ground-layer");
            heights = h;
            grazing.clear();  // the known stack's grazing views would be renders of the truth's guesses
        }
        material = work + (known ? "/known-sweeps.lvst" : "/sweeps.lvst");
        const auto t0 = Clock::now();
        if (!run_lvst("--threads " + std::to_string(ro.threads) + " fit " + data + " -o " + material + split +
                  heights + " --refine off"))
            return 1;
        sweeps_seconds = since(t0);
    }
    try {
        Loaded train_set, grazing_set;
        load(data, ro.threads, train_set);
        const SampleSource& source = train_set.source;
        const SampleSplit split = split_samples(source.size(), holdout, seed);
        if (!grazing.empty()) load(grazing, ro.threads, grazing_set);
        Material m = read_material(material);
        if (ro.images == 0) {
            // The budget `lvst fit` gives this data set.
            const RefineOptions fit_budget = refine_options(
                FitOptions{}, source.width, source.height,
                usable_training_samples(source, split.train, ro.theta_cap_deg).size());
            ro.batch = fit_budget.batch;
            ro.images = fit_budget.images;
        }
        // The training figure over an even quarter of the training samples.
        std::vector<std::size_t> probe;
        for (std::size_t i = 0; i < split.train.size(); i += 4) probe.push_back(split.train[i]);
        double paused = 0.0;
        auto t0 = Clock::now();
        auto report = [&](std::size_t images) {
            const auto e0 = Clock::now();
            const double seconds = images == 0 ? 0.0 : since(t0) - paused;
            const double tr = evaluate_material(m, source, probe, {}, ro.threads).overall.psnr_srgb();
            const double ho = evaluate_material(m, source, split.holdout, {}, ro.threads).overall.psnr_srgb();
            const double gr = grazing.empty()
                                  ? 0.0
                                  : evaluate_material(m, grazing_set.source, {}, {}, ro.threads).overall.psnr_srgb();
            std::printf("%8zu images %8.1f s   train %6.2f dB   held-out %6.2f dB", images, seconds, tr, ho);
            if (!grazing.empty()) std::printf("   grazing %6.2f dB", gr);
            std::printf("\n");
            std::fflush(stdout);
            paused += since(e0);
        };
        std::printf("data %s (%zu training samples), from %s; %zu images in batches of %zu%s\n",
                    data.c_str(), split.train.size(), material.c_str(), ro.images, ro.batch,
                    sweeps_seconds > 0 ? "" : " (the sweeps' time is not measured here)");
        if (sweeps_seconds > 0)
            std::printf("the sweeps (lvst fit --refine off, loading included): %.1f s\n", sweeps_seconds);
        report(0);
        paused = 0.0;
        t0 = Clock::now();
        // The material is scattered back after each batch: evaluating it inside the callback
        // sees the material of the batch before.
        std::size_t next = ro.images / static_cast<std::size_t>(points);
        ro.on_batch = [&](std::size_t images, double) {
            if (images >= next && images < ro.images) {
                report(images);
                next += ro.images / static_cast<std::size_t>(points);
            }
        };
        const RefineResult r = refine_material(m, source, split.train, ro);
        const double refine_seconds = r.seconds - paused;  // before the last evaluation
        report(ro.images);
        std::printf("refinement %.1f s (evaluations excluded)%s\n", refine_seconds,
                    sweeps_seconds > 0
                        ? (", " + std::to_string(refine_seconds / sweeps_seconds).substr(0, 4) +
                           "x the sweeps")
                              .c_str()
                        : "");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
