// `lvst eval M.lvst DIR [--json F] [--holdout F --seed S [--on holdout|train|all]]
//  [--baselines [--train TRAIN_DIR]]`: error of a material against a data set (docs/fitting.md,
// "Evaluation and baselines"): RMSE in linear units and PSNR on 8-bit sRGB (full and half
// resolution) over whole images, overall and by view theta, with the share of pixels whose
// render stayed inside what the layers hold.
// With the --holdout/--seed of a `lvst fit` run it reproduces the same split and, by default,
// evaluates the held-out pairs only. --baselines adds kNN interpolation of the training BTF,
// PCA at equal storage and a one-layer fit on the same images (lvst/fit/baselines.hpp).
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/opened_data_set.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/baselines.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/text_file.hpp>
#include <lvst/runtime/error.hpp>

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
    bool baselines = false;
    std::string train;  // the data set the material was fitted on (--baselines)
    std::string methods;  // --baselines: a comma list of knn, pca, one-layer (empty: all)
};

nlohmann::json stats_json(const lvst::fit::ErrorStats& s) {
    return {{"rmse", s.rmse()},
            {"psnr_srgb", s.psnr_srgb()},
            {"psnr_srgb_half", s.psnr_srgb_half()},
            {"samples", s.samples},
            {"values", s.values},
            {"pixels", s.pixels},
            {"valid_pixels", s.valid_pixels},
            {"coverage", s.coverage()}};
}

nlohmann::json by_theta_json(const lvst::fit::EvaluationReport& r) {
    nlohmann::json bins = nlohmann::json::array();
    for (const auto& b : r.by_view_theta) {
        nlohmann::json e = stats_json(b.stats);
        e["view_theta"] = b.view_theta_deg;
        bins.push_back(e);
    }
    return bins;
}

// Into a hidden sibling, flushed and closed, then renamed: a failed write (a full disk) leaves
// an existing report as it was and names the reason.

bool same_folder(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    const bool same = fs::equivalent(a, b, ec);
    return !ec && same;
}

void print_baselines(const std::vector<lvst::fit::BaselineReport>& rows) {
    std::printf("  %-18s %8s %8s %9s %11s %9s %8s\n", "method", "PSNR dB", "half dB", "RMSE",
                "floats", "build s", "eval s");
    for (const auto& b : rows) {
        char build[32];
        if (b.build_seconds >= 0.0)
            std::snprintf(build, sizeof build, "%9.2f", b.build_seconds);
        else
            std::snprintf(build, sizeof build, "%9s", "?");
        std::printf("  %-18s %8.2f %8.2f %9.5f %11zu %s %8.2f\n", b.label.c_str(),
                    b.error.overall.psnr_srgb(), b.error.overall.psnr_srgb_half(),
                    b.error.overall.rmse(), b.floats, build, b.eval_seconds);
    }
    std::printf("  %-18s %8s", "view theta", "");
    for (const auto& b : rows) std::printf(" %10s", b.method.c_str());
    std::printf("   (PSNR dB, full resolution)\n");
    const auto& bins = rows.front().error.by_view_theta;
    for (std::size_t i = 0; i < bins.size(); ++i) {
        std::printf("  %-18d %8s", bins[i].view_theta_deg, "");
        for (const auto& b : rows)
            std::printf(" %10.2f", b.error.by_view_theta[i].stats.psnr_srgb());
        std::printf("\n");
    }
}

// The baselines --methods selects (all when it is empty); throws for an unknown name.
lvst::fit::BaselineOptions selected_baselines(const std::string& methods) {
    lvst::fit::BaselineOptions o;
    if (methods.empty()) return o;
    o.knn = o.pca = o.one_layer = false;
    std::size_t start = 0;
    while (start <= methods.size()) {
        const std::size_t end = std::min(methods.find(',', start), methods.size());
        const std::string name = methods.substr(start, end - start);
        if (name == "knn")
            o.knn = true;
        else if (name == "pca")
            o.pca = true;
        else if (name == "one-layer")
            o.one_layer = true;
        else
            throw lvst::InputError("--methods '" + methods + "': unknown baseline '" + name +
                                   "' (expected a comma list of knn, pca, one-layer)");
        start = end + 1;
    }
    return o;
}

// Refuses argument combinations that cannot work, and an output that would damage an input,
// before anything is read.
void check_arguments(const EvalArgs& a) {
    using namespace lvst;
    if (!a.train.empty() && !a.baselines)
        throw InputError("--train " + a.train + ": only used with --baselines");
    if (a.baselines && a.train.empty() && !(a.holdout > 0.0))
        throw InputError(
            "--baselines: needs --train TRAIN_DIR (the data set the material was fitted on) or "
            "the --holdout F --seed S of the fit");
    if (!a.methods.empty() && !a.baselines)
        throw InputError("--methods " + a.methods + ": only used with --baselines");
    selected_baselines(a.methods);  // an unknown name is refused before anything is read
    if (!a.json.empty())
        io::check_output(a.json, io::OutputKind::Report,
                         {{a.material, "material"},
                          tool::dataset_input(a.dataset),
                          tool::dataset_input(a.train, "--train data set")});
}

// Takes the material's size; gives the check open_data_set() runs before decoding, with the
// message for `what` ("data set", "training set").
std::function<void(int, int)> same_size_as(const lvst::Material& m, const std::string& path,
                                           const char* what) {
    return [&m, path, what](int width, int height) {
        if (width != m.width || height != m.height)
            throw lvst::InputError(path, std::string(what) + " is " + std::to_string(width) + "x" +
                                             std::to_string(height) + " but the material is " +
                                             std::to_string(m.width) + "x" +
                                             std::to_string(m.height));
    };
}

// The samples evaluated (--on: holdout, train or all of the --holdout split) and the name of
// that choice; an empty list means every sample.
struct EvaluatedSubset {
    std::string on;
    std::vector<std::size_t> samples;
};

EvaluatedSubset evaluated_subset(const EvalArgs& a,
                                 const std::optional<lvst::btf::SampleSplit>& split) {
    using lvst::InputError;
    EvaluatedSubset out;
    out.on = a.on.empty() ? (a.holdout > 0.0 ? "holdout" : "all") : a.on;
    if (out.on == "all") return out;
    if (!split) throw InputError("--on " + out.on + ": needs --holdout F (and --seed S)");
    if (out.on == "holdout")
        out.samples = split->holdout;
    else if (out.on == "train")
        out.samples = split->train;
    else
        throw InputError("--on '" + out.on + "': expected holdout, train or all");
    if (out.samples.empty()) throw InputError("--on " + out.on + ": the split leaves no samples");
    return out;
}

// The training set of the baselines: --train, or the training part of the --holdout split of
// the evaluated set (also when --train names it: the material never saw the held-out part).
struct TrainingSet {
    std::unique_ptr<lvst::btf::OpenedDataSet> opened;  // --train when it is another set
    const lvst::btf::SampleSource* source = nullptr;
    std::vector<std::size_t> samples;
    std::string name;
};

TrainingSet training_set(const EvalArgs& a, const lvst::Material& m,
                         const lvst::btf::SampleSource& evaluated,
                         const std::optional<lvst::btf::SampleSplit>& split,
                         lvst::Progress* progress) {
    TrainingSet t;
    const bool same = a.train.empty() || same_folder(a.train, a.dataset);
    if (same) {
        t.name = a.dataset;
        t.source = &evaluated;
        if (split) t.samples = split->train;
    } else {
        t.name = a.train;
        t.opened = lvst::btf::open_data_set(a.train, lvst::tool::global_options().threads, progress,
                                            same_size_as(m, a.train, "training set"));
        t.source = &t.opened->source;
    }
    if (t.samples.empty()) {
        t.samples.resize(t.source->size());
        for (std::size_t i = 0; i < t.samples.size(); ++i) t.samples[i] = i;
    }
    if (t.samples.empty()) throw lvst::InputError(t.name, "no training samples");
    return t;
}

// Prints the summary line, the coverage note, the table by view theta and the baselines.
void print_report(const EvalArgs& a, const std::string& on, const lvst::fit::EvaluationReport& r,
                  const std::vector<lvst::fit::BaselineReport>& rows, const TrainingSet* train) {
    std::printf(
        "eval: %s on %s (%s, %zu samples): RMSE %.5g, PSNR %.2f dB (8-bit sRGB), %.2f dB "
        "at half resolution\n",
        a.material.c_str(), a.dataset.c_str(), on.c_str(), r.overall.samples, r.overall.rmse(),
        r.overall.psnr_srgb(), r.overall.psnr_srgb_half());
    if (r.overall.valid_pixels < r.overall.pixels)
        std::printf(
            "  coverage %.1f%%: %zu of %zu pixels rendered with every lookup inside the "
            "layers (the rest clamp to a layer's edge); over those pixels alone: RMSE "
            "%.5f, PSNR %.2f dB\n",
            100.0 * r.overall.coverage(), r.overall.valid_pixels, r.overall.pixels,
            r.valid_only.rmse(), r.valid_only.psnr_srgb());
    std::printf("  view theta   samples   RMSE      PSNR dB   half dB   coverage\n");
    for (const auto& b : r.by_view_theta)
        std::printf("  %10d   %7zu   %.5f   %6.2f    %6.2f    %6.1f%%\n", b.view_theta_deg,
                    b.stats.samples, b.stats.rmse(), b.stats.psnr_srgb(), b.stats.psnr_srgb_half(),
                    100.0 * b.stats.coverage());
    if (train) {
        std::printf("baselines on the same %zu images, trained on %zu samples of %s:\n",
                    r.overall.samples, train->samples.size(), train->name.c_str());
        print_baselines(rows);
    }
    std::fflush(stdout);
}

// The figures of print_report() as JSON, marked as written by `lvst eval`.
nlohmann::json report_json(const EvalArgs& a, const std::string& on,
                           const lvst::fit::EvaluationReport& r,
                           const std::vector<lvst::fit::BaselineReport>& rows,
                           const TrainingSet* train) {
    nlohmann::json j;
    j["written_by"] = "lvst eval";  // the mark that lets a later run replace the file
    j["material"] = a.material;
    j["dataset"] = a.dataset;
    j["subset"] = on;
    if (a.holdout > 0.0) {
        j["holdout"] = a.holdout;
        j["seed"] = a.seed;
    }
    j["overall"] = stats_json(r.overall);
    j["coverage"] = r.overall.coverage();
    j["valid_only"] = stats_json(r.valid_only);
    j["seconds"] = r.seconds;
    j["by_view_theta"] = by_theta_json(r);
    if (train) {
        nlohmann::json b;
        b["train"] = train->name;
        b["train_samples"] = train->samples.size();
        nlohmann::json methods;
        for (const auto& row : rows) {
            nlohmann::json e = stats_json(row.error.overall);
            e["label"] = row.label;
            e["floats"] = row.floats;
            e["build_seconds"] = row.build_seconds;
            e["eval_seconds"] = row.eval_seconds;
            if (row.method == "pca") e["components"] = row.components;
            if (row.method == "knn") e["k"] = lvst::fit::KnnOptions{}.k;
            if (row.method == "one_layer") e["height"] = row.height;
            e["by_view_theta"] = by_theta_json(row.error);
            methods[row.method] = e;
        }
        b["methods"] = methods;
        j["baselines"] = b;
    }
    return j;
}

void run(const EvalArgs& a) {
    using namespace lvst;
    const int threads = tool::global_options().threads;
    check_arguments(a);
    const Material m = read_material(a.material);
    auto progress = tool::make_progress();
    const auto data = btf::open_data_set(a.dataset, threads, progress.get(),
                                         same_size_as(m, a.dataset, "data set"));
    const btf::SampleSource& source = data->source;
    std::optional<btf::SampleSplit> split;
    if (a.holdout > 0.0) split = btf::split_samples(source.size(), a.holdout, a.seed);
    const EvaluatedSubset subset = evaluated_subset(a, split);
    EvalOptions eval;
    eval.shadows = !a.no_shadows;
    eval.theta_cap_deg = a.theta_cap;

    std::optional<TrainingSet> train;
    std::vector<fit::BaselineReport> rows;
    fit::EvaluationReport r;
    if (a.baselines) {
        train = training_set(a, m, source, split, progress.get());
        fit::BaselineOptions bo = selected_baselines(a.methods);
        bo.eval = eval;
        bo.seed = a.seed;
        rows = fit::evaluate_with_baselines(m, *train->source, train->samples, source,
                                            subset.samples, bo, threads, progress.get());
        r = rows.front().error;
    } else {
        r = fit::evaluate_material(m, source, subset.samples, eval, threads, progress.get());
    }
    const TrainingSet* shown = train ? &*train : nullptr;
    print_report(a, subset.on, r, rows, shown);
    if (!a.json.empty()) lvst::io::write_text_file(a.json, report_json(a, subset.on, r, rows, shown).dump(2) + "\n");
}

}  // namespace

LVST_COMMAND(30, [](CLI::App& app) {
    auto args = std::make_shared<EvalArgs>();
    auto* sub = app.add_subcommand("eval", "error of a material against a BTF data set");
    sub->add_option("material", args->material, "material folder (M.lvst)")->required();
    sub->add_option("dataset", args->dataset, "BTF data set folder")->required();
    sub->add_option("--json", args->json, "also write the figures to this JSON file");
    sub->add_option("--holdout", args->holdout, "the --holdout fraction of the fit to reproduce")
        ->check(lvst::tool::real_in(0.0, 0.99, ""));  // the range fit takes
    sub->add_option("--seed", args->seed, "the --seed of the fit")
        ->capture_default_str()
        ->check(lvst::tool::integer_in(0, std::numeric_limits<long long>::max(), ""));
    sub->add_option("--on", args->on, "holdout | train | all (default: holdout with --holdout)");
    sub->add_option("--theta-cap", args->theta_cap, "parallax cap in degrees (docs/model.md)")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 89.9, "degrees"));  // the range render-btf takes
    sub->add_flag("--no-shadows", args->no_shadows, "render without cast shadows");
    sub->add_flag("--baselines", args->baselines,
                  "also evaluate kNN interpolation, PCA at equal storage and a one-layer fit");
    sub->add_option("--methods", args->methods,
                    "with --baselines: which of them, a comma list of knn, pca, one-layer "
                    "(default: all three)");
    sub->add_option("--train", args->train,
                    "the data set the material was fitted on (for --baselines; default: the "
                    "training part of the --holdout split of DIR)");
    sub->callback([args] { run(*args); });
});
