// Fit time against held-out error (docs/fitting.md). For a data set (made with `lvst gen` when the
// folder does not exist yet) it runs, in the same process and on the same samples:
//   - the baseline: a one-layer fit of the same BRDF over the same height range (the sweeps
//     alone),
//   - the layered fit in the paper's reading (height range estimated from the data, layer
//     count chosen; discrete layers, the cosine law, one normal), the sweeps alone,
//   - the same layers in the reading `lvst fit` fits by default (the phase weight, the slope
//     variance of visible normals and the shadow correlation fitted after every sweep), the
//     sweeps alone,
//   - the default fit: the same with the joint refinement of every layer after the sweeps,
//   - a longer layered fit (twice the sweeps, the paper's reading), to show what more time buys.
// and prints fit time, samples used, held-out RMSE / PSNR, the PSNR on a separate set of views
// at 76-80 degrees (`gen --grazing`, outside the 0-75 degree capture: where volume matters),
// the time ratio to the baseline and the process's peak resident memory.
//
//   lvst_bench_fit [--size 64] [--preset pebbles] [--threads 2] [--data DIR] [--spp 4]
//                  [--brdf diffuse|lafortune] [--holdout 0.1] [--no-long] [--no-grazing]
//                  [--no-reading] [--no-refine] [--gen-args "..."]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/height_estimate.hpp>
#include <lvst/io/progress.hpp>

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;

namespace {

double peak_rss_mib() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

struct Row {
    std::string name;
    int layers = 0;
    double seconds = 0.0;
    std::size_t samples = 0;
    double rmse = 0.0, psnr = 0.0;
    double grazing_psnr = 0.0;
};

// Makes the data set with `lvst gen` unless the folder holds one already.
bool ensure_generated(const std::string& folder, const std::string& gen_args) {
    if (fs::exists(fs::path(folder) / "btf.json")) return true;
    const std::string cmd =
        std::string("\"") + LVST_EXE + "\" -q gen " + gen_args + " -o \"" + folder + "\"";
    std::printf("generating %s: %s\n", folder.c_str(), cmd.c_str());
    std::fflush(stdout);
    return std::system(cmd.c_str()) == 0;
}

}  // namespace

int main(int argc, char** argv) {
    int size = 64, threads = 2, spp = 4;
    std::string preset = "pebbles", data, brdf_name = "diffuse", extra_gen;
    double holdout = 0.1;
    bool run_long = true, grazing = true, run_reading = true, run_refine = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
        if (a == "--size")
            size = std::atoi(next().c_str());
        else if (a == "--preset")
            preset = next();
        else if (a == "--threads")
            threads = std::atoi(next().c_str());
        else if (a == "--data")
            data = next();
        else if (a == "--spp")
            spp = std::atoi(next().c_str());
        else if (a == "--brdf")
            brdf_name = next();
        else if (a == "--holdout")
            holdout = std::atof(next().c_str());
        else if (a == "--no-long")
            run_long = false;
        else if (a == "--no-grazing")
            grazing = false;
        else if (a == "--no-reading")
            run_reading = false;
        else if (a == "--no-refine")
            run_refine = false;
        else if (a == "--gen-args")
            extra_gen = next();
        else {
            std::fprintf(stderr, "unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    const auto brdf = brdf_model_from_name(brdf_name);
    if (!brdf || size <= 0) {
        std::fprintf(stderr, "bad --brdf or --size\n");
        return 2;
    }
    if (data.empty())
        data =
            (fs::temp_directory_path() / ("lvst_bench_fit_" + preset + "_" + std::to_string(size)))
                .string();
    // `lvst gen` makes a capture window by default for the material presets (the layers then
    // reach beyond it); --gen-args adds e.g. "--capture tile" or "--height 16 --margin-theta 80".
    const std::string gen_args = preset + " --size " + std::to_string(size) + " --spp " +
                                 std::to_string(spp) + (extra_gen.empty() ? "" : " " + extra_gen);
    const std::string grazing_data = data + "_grazing";
    if (!ensure_generated(data, gen_args) ||
        (grazing && !ensure_generated(grazing_data, gen_args + " --grazing"))) {
        std::fprintf(stderr, "lvst gen failed\n");
        return 1;
    }

    try {
        NullProgress quiet;
        const auto t0 = std::chrono::steady_clock::now();
        const BtfDataset set = open_dataset(data, {true, threads});
        const SampleStore store = SampleStore::load(set, threads);
        const double load_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const SampleSource source = make_sample_source(set, store);
        const SampleSplit split = split_samples(source.size(), holdout, 1);
        std::printf(
            "data set %s: %dx%d, %zu samples (%zu held out), %.1f MiB resident, loaded in "
            "%.1f s\n",
            data.c_str(), set.width, set.height, source.size(), split.holdout.size(),
            double(store.bytes()) / (1024.0 * 1024.0), load_s);

        // The same scene at 76-80 degrees from the normal (81 lights x 36 views).
        BtfDataset grazing_set;
        SampleStore grazing_store;
        SampleSource grazing_source;
        if (grazing) {
            grazing_set = open_dataset(grazing_data, {true, threads});
            grazing_store = SampleStore::load(grazing_set, threads);
            grazing_source = make_sample_source(grazing_set, grazing_store);
        }

        HeightEstimateOptions ho;
        ho.threads = threads;
        const auto t1 = std::chrono::steady_clock::now();
        const HeightEstimate est = estimate_height_range(source, ho);
        const double est_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
        const float bottom = est.found ? est.bottom : 0.f, top = est.found ? est.top : 0.f;
        const LayerChoice choice = choose_layer_count(bottom, top);
        std::printf("heights %.2f:%.2f in %.2f s (%s)\n%s\n", bottom, top, est_s,
                    est.explanation.c_str(), choice.explanation.c_str());

        auto run = [&](const std::string& name, int layers, int sweeps, bool fitted_reading,
                       bool refine) {
            FitOptions o;  // the fitted reading
            if (!fitted_reading) o.use_paper_reading();
            if (!refine) o.refine_steps = 0;
            o.brdf = *brdf;
            o.threads = threads;
            // As `lvst fit` places them: the ground layer for an estimated range of a window.
            o.heights = set.tileable ? layer_heights(bottom, top, layers)
                                     : place_layers_over_ground(bottom, top, layers).heights;
            if (sweeps > 0) o.sweeps = sweeps;
            const FitResult r = fit_material(source, split.train, o, &quiet);
            const EvaluationReport e =
                evaluate_material(r.material, source, split.holdout, {}, threads);
            Row row{name,           layers,           r.seconds,
                    r.samples_used, e.overall.rmse(), e.overall.psnr_srgb()};
            if (grazing)
                row.grazing_psnr = evaluate_material(r.material, grazing_source, {}, {}, threads)
                                       .overall.psnr_srgb();
            std::printf(
                "  %-24s %d layer(s): %7.1f s, %5zu samples used, held-out RMSE %.5f, PSNR "
                "%.2f dB, grazing PSNR %.2f dB\n",
                name.c_str(), layers, row.seconds, row.samples, row.rmse, row.psnr,
                row.grazing_psnr);
            std::fflush(stdout);
            return row;
        };
        std::vector<Row> rows;
        rows.push_back(run("baseline (one layer)", 1, 0, false, false));
        rows.push_back(run("layered (paper)", choice.layers, 0, false, false));
        if (run_reading)
            rows.push_back(run("fitted reading, sweeps", choice.layers, 0, true, false));
        if (run_refine)
            rows.push_back(run("default (refined)", choice.layers, 0, true, true));
        if (run_long)
            rows.push_back(
                run("layered (2x sweeps)", choice.layers, 2 * FitOptions{}.sweeps, false, false));

        std::printf("\n%-24s %6s %9s %8s %10s %9s %11s %12s\n", "fit", "layers", "time s",
                    "samples", "RMSE", "PSNR dB", "grazing dB", "time/baseline");
        for (const Row& r : rows)
            std::printf("%-24s %6d %9.1f %8zu %10.5f %9.2f %11.2f %12.2f\n", r.name.c_str(),
                        r.layers, r.seconds, r.samples, r.rmse, r.psnr, r.grazing_psnr,
                        r.seconds / rows.front().seconds);
        std::printf("threads %d, peak resident memory %.0f MiB\n", threads, peak_rss_mib());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
