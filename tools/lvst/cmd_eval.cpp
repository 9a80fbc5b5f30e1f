// `lvst eval M.lvst DIR [--json F] [--holdout F --seed S [--on holdout|train|all]]`: error of
// a material against a data set (SPEC §7): RMSE in linear units and PSNR on 8-bit sRGB over
// the valid pixels, overall and by view theta. With the --holdout/--seed of a `lvst fit` run it
// reproduces the same split and, by default, evaluates the held-out pairs only.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/material_io.hpp>

#include "commands.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

struct EvalArgs {
    std::string material;
    std::string dataset;
    std::string json;
    double holdout = 0.0;
    std::uint64_t seed = 1;
    std::string on;  // "", holdout, train, all
    float theta_cap = 85.f;
    bool no_shadows = false;
};

nlohmann::json stats_json(const lvst::fit::ErrorStats& s) {
    return {{"rmse", s.rmse()},
            {"psnr_srgb", s.psnr_srgb()},
            {"samples", s.samples},
            {"values", s.values}};
}

void write_json_atomically(const fs::path& file, const nlohmann::json& j) {
    fs::path tmp = file;
    tmp += ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) throw lvst::InputError(file, "cannot write");
        out << j.dump(2) << "\n";
        if (!out) throw lvst::InputError(file, "cannot write");
    }
    fs::rename(tmp, file);
}

void run(const EvalArgs& a) {
    using namespace lvst;
    const int threads = tool::global_options().threads;
    const Material m = read_material(a.material);
    auto progress = tool::make_progress();
    btf::OpenOptions open_options;
    open_options.threads = threads;
    const btf::BtfDataset set = btf::open_dataset(a.dataset, open_options, progress.get());
    if (set.width != m.width || set.height != m.height)
        throw InputError(a.dataset, "data set is " + std::to_string(set.width) + "x" +
                                        std::to_string(set.height) + " but the material is " +
                                        std::to_string(m.width) + "x" + std::to_string(m.height));
    const btf::SampleStore store = btf::SampleStore::load(set, threads, progress.get());
    const btf::SampleSource source = btf::make_sample_source(set, store);

    std::string on = a.on.empty() ? (a.holdout > 0.0 ? "holdout" : "all") : a.on;
    std::vector<std::size_t> subset;
    if (on != "all") {
        if (!(a.holdout > 0.0))
            throw InputError("--on " + on + ": needs --holdout F (and --seed S)");
        const btf::SampleSplit split = btf::split_samples(source.size(), a.holdout, a.seed);
        if (on == "holdout")
            subset = split.holdout;
        else if (on == "train")
            subset = split.train;
        else
            throw InputError("--on '" + on + "': expected holdout, train or all");
        if (subset.empty()) throw InputError("--on " + on + ": the split leaves no samples");
    }
    EvalOptions eval;
    eval.shadows = !a.no_shadows;
    eval.theta_cap_deg = a.theta_cap;
    const fit::EvaluationReport r =
        fit::evaluate_material(m, source, subset, eval, threads, progress.get());

    std::printf("eval: %s on %s (%s, %zu samples): RMSE %.5f, PSNR %.2f dB (8-bit sRGB)\n",
                a.material.c_str(), a.dataset.c_str(), on.c_str(), r.overall.samples,
                r.overall.rmse(), r.overall.psnr_srgb());
    std::printf("  view theta   samples   RMSE      PSNR dB\n");
    for (const auto& b : r.by_view_theta)
        std::printf("  %10d   %7zu   %.5f   %6.2f\n", b.view_theta_deg, b.stats.samples,
                    b.stats.rmse(), b.stats.psnr_srgb());
    std::fflush(stdout);

    if (!a.json.empty()) {
        nlohmann::json j;
        j["material"] = a.material;
        j["dataset"] = a.dataset;
        j["subset"] = on;
        if (a.holdout > 0.0) {
            j["holdout"] = a.holdout;
            j["seed"] = a.seed;
        }
        j["overall"] = stats_json(r.overall);
        nlohmann::json bins = nlohmann::json::array();
        for (const auto& b : r.by_view_theta) {
            nlohmann::json e = stats_json(b.stats);
            e["view_theta"] = b.view_theta_deg;
            bins.push_back(e);
        }
        j["by_view_theta"] = bins;
        write_json_atomically(a.json, j);
    }
}

}  // namespace

LVST_COMMAND(30, [](CLI::App& app) {
    auto args = std::make_shared<EvalArgs>();
    auto* sub = app.add_subcommand("eval", "error of a material against a BTF data set");
    sub->add_option("material", args->material, "material folder (M.lvst)")->required();
    sub->add_option("dataset", args->dataset, "BTF data set folder")->required();
    sub->add_option("--json", args->json, "also write the figures to this JSON file");
    sub->add_option("--holdout", args->holdout, "the --holdout fraction of the fit to reproduce");
    sub->add_option("--seed", args->seed, "the --seed of the fit")->capture_default_str();
    sub->add_option("--on", args->on, "holdout | train | all (default: holdout with --holdout)");
    sub->add_option("--theta-cap", args->theta_cap, "parallax cap in degrees (SPEC §2)")
        ->capture_default_str();
    sub->add_flag("--no-shadows", args->no_shadows, "render without cast shadows");
    sub->callback([args] { run(*args); });
});
