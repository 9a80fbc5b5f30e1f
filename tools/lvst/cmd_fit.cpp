// `lvst fit DIR -o M.lvst [--layers N] [--heights B:T] [--brdf diffuse|lafortune] [--threads T]
//  [--holdout F --seed S]`: fits an LVST to a BTF data set (docs/model.md, Fitting;
// docs/fitting.md). With no options it estimates the height range from the data's parallax
// and picks a layer count to match, and says what it picked and why. Progress goes to stderr,
// a one-line summary to stdout.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/opened_data_set.hpp>
#include <lvst/fit/empty_layers.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/height_estimate.hpp>
#include <lvst/fit/layer_plan.hpp>
#include <lvst/fit/model_choice.hpp>
#include <lvst/fit/outlier_screen.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/error.hpp>

#include "commands.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

using lvst::io::format_text;

struct FitArgs {
    std::string dataset;
    std::string output;
    std::string layers_text;  // empty: the estimate's choice; "auto": measured (see choose_model)
    double target_psnr = 0.0;  // --layers/--brdf auto: the smallest model reaching it (0: none)
    std::size_t max_bytes = 0;  // ... or the best model storing at most this much (0: none)
    std::string heights;
    int ground_layer = 0;  // +1 --ground-layer, -1 --no-ground-layer, 0: auto
    std::string brdf = "diffuse";
    int threads = -1;  // -1: the global --threads
    double holdout = 0.0;
    std::uint64_t seed = 1;
    int sweeps = 0;               // 0: the fitter's default
    std::size_t max_samples = 0;  // 0: the fitter's default
    std::string refine;           // joint refinement steps, or "off"; empty: the fitter's default
    bool refine_heights = true;   // the refinement moves the layers' heights
    double refine_passes = lvst::fit::kRefinePasses;  // the most passes over the images
    bool window_only = false;     // layers hold the window only, even for a capture window
    bool keep_outliers = false;   // fit every sample, also those the outlier screen rejects
    int empty_layers = 0;  // +1 --remove-empty-layers, -1 --keep-empty-layers, 0: remove them
                           // for --layers auto only
    float empty_layer_epsilon = lvst::fit::kEmptyLayerEpsilon;
    bool empty_layer_epsilon_given = false;  // --empty-layer-epsilon: implies removal
    std::string transmittance = "discrete";
    // Material constants of the reading: a number, or "auto" (fitted, the default).
    std::string shadow_correlation = "auto";  // texels >= 0 (0: independent lookups)
    std::string slope_variance = "auto";      // >= 0 (0: one normal for every view)
    std::string phase_weight = "auto";        // a share in [0, 1] (0: the cosine law)
};

// A material constant given as "auto" (fitted, from 0) or as a number in [0, max].
struct FittedOrFixed {
    float value = 0.f;
    bool fitted = false;
};
FittedOrFixed parse_fitted_or_fixed(const char* option, const std::string& text, float max,
                                    const char* expected) {
    if (text == "auto") return {0.f, true};
    char* end = nullptr;
    const float v = std::strtof(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(v >= 0.f && v <= max))
        throw lvst::InputError(std::string(option) + " '" + text + "': expected " + expected +
                         " or auto");
    return {v, false};
}

// What the options ask of the fit, parsed and checked before anything is read.
struct FitChoices {
    std::optional<lvst::BrdfModel> brdf;  // empty: --brdf auto
    lvst::Transmittance transmittance = lvst::Transmittance::Discrete;
    FittedOrFixed shadow_correlation, phase_weight, slope_variance;
    int refine_steps = 0;
    int layers = 0;  // 0: the estimate's choice (or --layers auto)
    bool auto_layers = false, auto_brdf = false;
};

int parse_refine_steps(const std::string& text) {
    if (text == "off") return 0;
    if (text.empty()) return lvst::fit::FitOptions{}.refine_steps;
    char* end = nullptr;
    const long n = std::strtol(text.c_str(), &end, 10);
    if (*end != '\0' || n < 0 || n > 1000000)
        throw lvst::InputError("--refine '" + text +
                               "': expected a number of steps 0..1000000 or off");
    return static_cast<int>(n);
}

FitChoices parse_choices(const FitArgs& a) {
    using lvst::InputError;
    FitChoices c;
    c.auto_brdf = a.brdf == "auto";
    if (!c.auto_brdf) {
        c.brdf = lvst::brdf_model_from_name(a.brdf);
        if (!c.brdf)
            throw InputError("--brdf '" + a.brdf + "': expected diffuse, lafortune or auto");
    }
    if (!(a.target_psnr > 0.0 || a.target_psnr == 0.0) || a.target_psnr > 100.0)
        throw InputError("--target-psnr: expected a PSNR in dB (0, 100]");
    if ((a.target_psnr > 0.0 || a.max_bytes > 0) && a.layers_text != "auto" && a.brdf != "auto")
        throw InputError(
            "--target-psnr and --max-bytes choose among models: they need "
            "--layers auto or --brdf auto");
    const auto transmittance = lvst::transmittance_from_name(a.transmittance);
    if (!transmittance)
        throw InputError("--transmittance '" + a.transmittance + "': expected discrete or slab");
    c.transmittance = *transmittance;
    // A fitted constant starts from the paper's model: independent shadow lookups, the cosine
    // law, one normal for every view (the first sweep runs as without it).
    c.shadow_correlation = parse_fitted_or_fixed("--shadow-correlation", a.shadow_correlation, 1e4f,
                                                 "a length in texels >= 0");
    c.phase_weight =
        parse_fitted_or_fixed("--phase-weight", a.phase_weight, 1.f, "a share in [0, 1]");
    c.slope_variance =
        parse_fitted_or_fixed("--slope-variance", a.slope_variance, 4.f, "a variance in [0, 4]");
    if (!(a.empty_layer_epsilon > 0.f && a.empty_layer_epsilon <= 0.5f))
        throw InputError("--empty-layer-epsilon: expected a tolerance in (0, 0.5]");
    if (a.empty_layer_epsilon_given && a.empty_layers < 0)
        throw InputError(
            "--empty-layer-epsilon removes empty layers, --keep-empty-layers keeps "
            "them: give one of the two");
    c.refine_steps = parse_refine_steps(a.refine);
    c.auto_layers = a.layers_text == "auto";
    if (!c.auto_layers && !a.layers_text.empty()) {
        char* end = nullptr;
        const long n = std::strtol(a.layers_text.c_str(), &end, 10);
        if (*end != '\0' || n < 1 || n > 16)
            throw InputError("--layers '" + a.layers_text + "': expected 1..16 or auto");
        c.layers = static_cast<int>(n);
    }
    return c;
}

// The training samples: the --holdout split's training part, less the images the outlier
// screen leaves out (unless --keep-outliers). Says what it kept out.
std::vector<std::size_t> screened_training(const FitArgs& a, const lvst::btf::SampleSource& source,
                                           const lvst::btf::SampleSplit& split, int threads,
                                           lvst::Progress& progress) {
    using namespace lvst;
    if (split.train.empty())
        throw InputError(a.dataset, "no samples left to fit after the holdout");
    if (a.holdout > 0.0)
        progress.note("holdout: " + std::to_string(split.holdout.size()) + " of " +
                      std::to_string(source.size()) +
                      " (light, view) pairs kept out of the fit (seed " + std::to_string(a.seed) +
                      ")");
    if (a.keep_outliers) return split.train;
    fit::OutlierScreenOptions so;
    so.threads = threads;
    const fit::OutlierScreen screen =
        fit::screen_outlier_samples(btf::subset_source(source, split.train), so, &progress);
    progress.note("outliers: " + screen.explanation +
                  (screen.rejected.empty() ? "" : "; --keep-outliers fits them too"));
    std::vector<std::size_t> kept;
    for (std::size_t i : screen.kept) kept.push_back(split.train[i]);
    if (kept.empty())
        throw InputError(a.dataset,
                         "every sample was screened out as an outlier "
                         "(--keep-outliers fits them)");
    return kept;
}

// The fitter's options for every candidate; the heights and BRDF are set per fit.
lvst::fit::FitOptions base_options(const FitArgs& a, const FitChoices& c, int threads) {
    lvst::fit::FitOptions options;
    options.threads = threads;
    options.seed = a.seed;
    if (a.sweeps > 0) options.sweeps = a.sweeps;
    options.refine_steps = c.refine_steps;
    options.refine_heights = a.refine_heights;
    options.refine_passes = a.refine_passes;
    options.extend_beyond_window = !a.window_only;
    options.reading.transmittance = c.transmittance;
    options.reading.shadow_correlation = c.shadow_correlation.value;
    options.reading.fit_shadow_correlation = c.shadow_correlation.fitted;
    options.reading.slope_variance = c.slope_variance.value;
    options.reading.fit_slope_variance = c.slope_variance.fitted;
    options.reading.phase_weight = c.phase_weight.value;
    options.reading.fit_phase_weight = c.phase_weight.fitted;
    if (a.max_samples > 0) {
        options.max_samples = a.max_samples;
        options.min_samples = std::min(options.min_samples, a.max_samples);
    }
    return options;
}

// The fit itself: the model chosen by measurement (--layers/--brdf auto), or the planned one.
lvst::fit::ModelChoice fit_planned(const FitArgs& a, const FitChoices& c,
                                   const lvst::fit::LayerPlan& plan,
                                   const lvst::fit::FitOptions& base,
                                   const lvst::btf::SampleSource& source,
                                   const std::vector<std::size_t>& train_ids,
                                   lvst::Progress& progress) {
    using namespace lvst;
    const BrdfModel model = c.brdf.value_or(BrdfModel::Diffuse);
    if (c.auto_layers || c.auto_brdf) {
        fit::ModelRequest request;
        request.layer_counts = c.auto_layers
                                   ? fit::auto_layer_candidates(plan.layers, plan.top > plan.bottom)
                                   : std::vector<int>{plan.layers};
        request.try_lafortune = c.auto_brdf;
        request.brdf = model;
        request.target_psnr = a.target_psnr;
        request.max_bytes = a.max_bytes;
        request.seed = a.seed;
        return fit::choose_model(source, train_ids, request, plan, base, progress);
    }
    fit::ModelChoice chosen;
    chosen.layers = plan.layers;
    chosen.brdf = model;
    chosen.placement = plan.place(plan.layers);
    if (plan.ground)
        progress.note("layers: " + chosen.placement.explanation +
                      (plan.ground_by_default && chosen.placement.on_ground
                           ? " (the default for an estimated range of a capture that does "
                             "not tile; --no-ground-layer spreads them over the range)"
                           : ""));
    fit::FitOptions options = base;
    options.brdf = model;
    options.heights = chosen.placement.heights;
    std::string heights_text;
    for (float h : options.heights)
        heights_text += (heights_text.empty() ? "" : " ") + format_text("%.2f", h);
    progress.note("fitting " + std::to_string(plan.layers) + " " +
                  std::string(brdf_model_name(model)) + " layer(s) at heights " + heights_text +
                  " to " + std::to_string(train_ids.size()) + " samples of " +
                  std::to_string(source.width) + "x" + std::to_string(source.height));
    chosen.result = fit::fit_material(source, train_ids, options, &progress);
    return chosen;
}

// Layers the fit left transparent and black cost storage and lookups, not error
// (fit/empty_layers.hpp states the bound). By default only where the layer count was the
// tool's choice: a count asked for stays as asked.
void remove_empty_layers_if_asked(const FitArgs& a, const FitChoices& c, lvst::Material& m,
                                  lvst::Progress& progress) {
    const bool asked = a.empty_layers > 0 || a.empty_layer_epsilon_given;
    if (!asked && !(a.empty_layers == 0 && c.auto_layers)) return;
    lvst::fit::EmptyLayerOptions eo;
    eo.epsilon = a.empty_layer_epsilon;
    const lvst::fit::EmptyLayerRemoval removal = lvst::fit::remove_empty_layers(m, eo);
    if (!removal.removed.empty())
        progress.note(
            removal.explanation +
            (asked ? "" : " (the default for --layers auto; --keep-empty-layers keeps them)"));
}

// The fit's record in the material: its source and its training error on an even subset of
// the training samples (a full render of every sample would cost as much as the fit). Gives
// the rest of the summary line: the sweeps' training error where the fit refined them, and
// the held-out error where there is a holdout.
std::string record_errors(lvst::Material& m, const lvst::fit::FitResult& result,
                          const lvst::btf::OpenedDataSet& data,
                          const std::vector<std::size_t>& train_ids,
                          const lvst::btf::SampleSplit& split, int threads,
                          lvst::Progress& progress) {
    using namespace lvst;
    std::vector<std::size_t> probe;
    const std::size_t probes = std::min<std::size_t>(train_ids.size(), 256);
    for (std::size_t i = 0; i < probes; ++i)
        probe.push_back(train_ids[i * train_ids.size() / probes]);
    const fit::EvaluationReport train_error =
        fit::evaluate_material(m, data.source, probe, {}, threads, nullptr);
    m.fit.source = fs::absolute(data.set.root).lexically_normal().string();
    m.fit.rmse = train_error.overall.rmse();
    m.fit.psnr_srgb = train_error.overall.psnr_srgb();
    m.fit.seconds = result.seconds;
    m.fit.samples = result.samples_used;
    // What the refinement bought, on the same probe: the figure `--refine off` would report.
    std::string text;
    if (result.sweeps) {
        const fit::EvaluationReport sweeps =
            fit::evaluate_material(*result.sweeps, data.source, probe, {}, threads, nullptr);
        text = " (the sweeps alone " + format_text("%.2f", sweeps.overall.psnr_srgb()) + " dB)";
    }
    if (split.holdout.empty()) return text;
    const fit::EvaluationReport h =
        fit::evaluate_material(m, data.source, split.holdout, {}, threads, &progress);
    return text + ", held-out RMSE " + format_text("%.5f", h.overall.rmse()) + " PSNR " +
           format_text("%.2f", h.overall.psnr_srgb()) + " dB (" +
           std::to_string(split.holdout.size()) + " samples)";
}

// Parse, load, screen, plan, fit, write.
void run(const FitArgs& a) {
    using namespace lvst;
    const int threads = a.threads >= 0 ? a.threads : tool::global_options().threads;
    const FitChoices choices = parse_choices(a);
    const fs::path out(a.output);
    if (out.empty()) throw InputError("fit: -o M.lvst is required");
    // Before loading: a refused output must not cost a fit.
    io::check_output(out, io::OutputKind::MaterialFolder, {tool::dataset_input(a.dataset)});

    fit::LayerRequest request;
    if (!a.heights.empty()) {
        const glm::vec2 r = tool::parse_range(a.heights, "--heights");
        request.heights = std::make_pair(r.x, r.y);
    }
    request.layers = choices.layers;
    request.quiet_count = choices.auto_layers;
    request.ground_layer = a.ground_layer;
    request.threads = threads;

    auto progress = tool::make_progress();
    const auto data = btf::open_data_set(a.dataset, threads, progress.get());
    const btf::SampleSource& source = data->source;
    const btf::SampleSplit split = btf::split_samples(source.size(), a.holdout, a.seed);
    const std::vector<std::size_t> train_ids =
        screened_training(a, source, split, threads, *progress);
    const fit::LayerPlan plan = fit::plan_layers(btf::subset_source(source, train_ids), request);
    for (const std::string& line : plan.notes) progress->note(line);

    fit::ModelChoice chosen = fit_planned(a, choices, plan, base_options(a, choices, threads),
                                          source, train_ids, *progress);
    Material& m = chosen.result.material;
    // A mesh carries the material at the lowest surface the estimate tracked, as it would
    // without the ground layer; the ground then lies below the mesh, seen through the gaps.
    // The refinement may have moved that layer: the mesh follows it.
    if (chosen.placement.on_ground && m.layer_count() >= 2)
        m.surface_height = m.layers[std::size_t(m.layer_count() - 2)].height;
    remove_empty_layers_if_asked(a, choices, m, *progress);
    const std::string held =
        record_errors(m, chosen.result, *data, train_ids, split, threads, *progress);
    quantize_to_half(m);
    write_material(m, out);
    std::printf(
        "fit: %s, %d %s layer(s), %.1f s, %zu samples used (%zu texel updates), train RMSE "
        "%.5f PSNR %.2f dB%s\n",
        out.string().c_str(), m.layer_count(), std::string(brdf_model_name(chosen.brdf)).c_str(),
        chosen.result.seconds, chosen.result.samples_used, chosen.result.updates, m.fit.rmse,
        m.fit.psnr_srgb, held.c_str());
    std::fflush(stdout);
}

}  // namespace

LVST_COMMAND(20, [](CLI::App& app) {
    auto args = std::make_shared<FitArgs>();
    auto* sub = app.add_subcommand("fit", "fit an LVST material to a BTF data set");
    sub->add_option("dataset", args->dataset, "BTF data set folder (btf.json or UBO2003 layout)")
        ->required();
    sub->add_option("-o,--output", args->output, "output material folder (M.lvst)")->required();
    sub->add_option("--layers", args->layers_text,
                    "number of layers 1..16 (default: chosen from the heights), or auto: the "
                    "fewest that the training data's held-out part says are needed");
    sub->add_flag("--ground-layer,!--no-ground-layer", args->ground_layer,
                  "put the bottom (opaque) layer on the reference plane h = 0 when the height "
                  "range stops more than a layer spacing above it (the ground seen through gaps), "
                  "the other layers over the range; the mesh surface stays at the range's bottom "
                  "(default: on for an estimated range of a capture that does not tile)");
    sub->add_option("--heights", args->heights,
                    "BOTTOM:TOP height range in texels (default: estimated from parallax)");
    sub->add_option("--brdf", args->brdf,
                    "diffuse | lafortune | auto (a Lafortune lobe, on every layer, only if it gains 0.1 dB "
                    "on the held-out part of the training data)")
        ->capture_default_str();
    sub->add_option("--target-psnr", args->target_psnr,
                    "with --layers/--brdf auto: the smallest model reaching this PSNR (dB, 8-bit "
                    "sRGB) on the held-out part of the training data")
        ->check(lvst::tool::real_in(1.0, 100.0, "dB"));
    sub->add_option("--max-bytes", args->max_bytes,
                    "with --layers/--brdf auto: the best model storing at most this many bytes "
                    "of half-float planes")
        ->check(lvst::tool::integer_in(1, 1'000'000'000'000'000, "bytes"));
    sub->add_option("--threads", args->threads, "worker threads (0: all hardware threads)")
        ->check(lvst::tool::integer_in(0, 4096, "(0: all hardware threads)"));
    sub->add_option("--holdout", args->holdout,
                    "fraction of the (light, view) pairs kept out of the fit, for evaluation")
        ->check(lvst::tool::real_in(0.0, 0.99, ""));
    sub->add_option("--seed", args->seed, "seed of the holdout and the sample order")
        ->capture_default_str()
        ->check(lvst::tool::integer_in(0, std::numeric_limits<long long>::max(), ""));
    sub->add_option("--sweeps", args->sweeps, "sweeps over the layers (default: the fitter's)")
        ->check(lvst::tool::integer_in(1, 1000, ""));
    sub->add_option("--max-samples", args->max_samples,
                    "samples per layer solve (default: the fitter's)")
        ->check(lvst::tool::integer_in(1, 1'000'000'000, "samples"));
    sub->add_option("--refine", args->refine,
                    "joint refinement after the layer sweeps: every parameter of every layer and "
                    "the fitted constants of the reading, against whole training images; the "
                    "number of steps (each about 49152 training pixels, at most --refine-passes "
                    "passes over the images together; default 500), or off for the paper's "
                    "per-layer fit alone");
    sub->add_option("--refine-passes", args->refine_passes,
                    "the most passes over the training images the refinement's steps take "
                    "together; with --refine, a larger budget than the default (default 1.5)")
        ->check(lvst::tool::real_in(0.01, 100.0, "passes"));
    sub->add_flag("--refine-heights,!--fixed-heights", args->refine_heights,
                  "let the joint refinement move each layer's height (within 2 texels, the "
                  "order kept), so that a range estimated a fraction of a texel off is corrected; "
                  "--fixed-heights keeps the heights the fit started from (default: on)");
    sub->add_option("--transmittance", args->transmittance,
                    "how a layer's attenuation a is read along a ray: discrete (a thin sheet, a "
                    "along every ray) | slab (a slab as thick as the layer spacing, "
                    "a^(1/cos theta) along the view and the light rays)")
        ->capture_default_str();
    sub->add_option("--shadow-correlation", args->shadow_correlation,
                    "correlated shadowing: length in texels over which a light lookup through a "
                    "layer the view ray passed nearby is blocked together with it (the hot "
                    "spot); 0: independent lookups (the paper's model); auto: the best of 0, 4, 8 "
                    "and 16 after every sweep")
        ->capture_default_str();
    sub->add_option("--slope-variance", args->slope_variance,
                    "visible normals: variance of the facet slopes within a texel, so that the "
                    "normal a view sees leans towards it, the more the more it grazes; 0: one "
                    "normal for every view (the paper's model); auto: fitted after every sweep")
        ->capture_default_str();
    sub->add_option("--phase-weight", args->phase_weight,
                    "share of each layer's diffuse reflection that scatters as diffuse particles "
                    "(Lambert-sphere phase function of the light-view angle, backscattering) "
                    "instead of by the cosine law; 0: the cosine law only; auto: fitted by least "
                    "squares after every sweep")
        ->capture_default_str();
    sub->add_flag("--keep-outliers", args->keep_outliers,
                  "fit every sample: no screen for images far brighter or darker than those of "
                  "nearby directions, or shifted against the other images of their view");
    sub->add_flag("--remove-empty-layers,!--keep-empty-layers", args->empty_layers,
                  "remove the layers the fit left empty: over every texel within 1/1024 of "
                  "transparent (a >= 1 - 1/1024) and black (Kd, and Ks times the lobe's peak, "
                  "<= 1/1024), never the bottom layer; no render at unit light changes by more "
                  "than 2/1024 + 0.2% per layer removed (default: on for --layers auto)");
    auto* epsilon = sub->add_option(
        "--empty-layer-epsilon", args->empty_layer_epsilon,
        "the tolerance E of --remove-empty-layers, in (0, 0.5] (default 1/1024; giving it turns "
        "removal on): a render at unit light changes by at most 2E + 2E of its value per layer "
        "removed");
    sub->add_flag("--window-only", args->window_only,
                  "layers hold the window only, also for a capture that does not tile (less "
                  "storage; oblique views clamp at the window's edge)");
    sub->callback([args, epsilon] {
        args->empty_layer_epsilon_given = epsilon->count() > 0;
        run(*args);
    });
});
