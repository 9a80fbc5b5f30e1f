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
#include <lvst/btf/ubo2014.hpp>
#include <lvst/fit/empty_layers.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/height_estimate.hpp>
#include <lvst/fit/outlier_screen.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/error.hpp>

#include "commands.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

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

// The training samples only, as a source of their own (so that nothing the fit decides, the
// height range included, ever looks at held-out directions).
lvst::btf::SampleSource subset_source(const lvst::btf::SampleSource& all,
                                      const std::vector<std::size_t>& ids) {
    lvst::btf::SampleSource s;
    s.width = all.width;
    s.height = all.height;
    s.tileable = all.tileable;
    s.name = all.name;
    for (std::size_t k : ids) {
        s.directions.push_back(all.directions[k]);
        s.view_theta_deg.push_back(all.view_theta_deg[k]);
        if (!all.masks.empty()) s.masks.push_back(all.masks[k]);
    }
    auto decode = all.decode;
    s.decode = [decode, ids](std::size_t k, std::span<float> rgb) { decode(ids[k], rgb); };
    if (all.decode_batch) {
        auto batch = all.decode_batch;
        s.decode_batch = [batch, ids](std::span<const std::size_t> local, std::span<float> rgb) {
            std::vector<std::size_t> global(local.size());
            for (std::size_t i = 0; i < local.size(); ++i) global[i] = ids[local[i]];
            batch(global, rgb);
        };
    }
    return s;
}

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

std::string format(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

// ----- --layers auto / --brdf auto (docs/fitting.md, Choosing the model) -----

struct AutoRequest {
    std::vector<int> layer_counts;  // candidates, ascending
    bool try_lafortune = false;     // --brdf auto: a Lafortune fit at the chosen layer count
    lvst::BrdfModel brdf = lvst::BrdfModel::Diffuse;  // the BRDF otherwise
    double target_psnr = 0.0;
    std::size_t max_bytes = 0;
    std::uint64_t seed = 1;
};

struct AutoChoice {
    int layers = 1;
    lvst::BrdfModel brdf = lvst::BrdfModel::Diffuse;
    lvst::fit::LayerPlacement placement;
    lvst::fit::FitResult result;
};

// 1 layer, half the estimate's count and the estimate's count (one layer when there is no
// range): the speed-against-error runs (docs/speed_vs_error.md) found 1 layer within 0.1 dB
// of 8 on one preset and 1.3-3 dB below on others, with 4 in between, so these three bracket
// the answer at 1.5x the cost of the default fit.
std::vector<int> auto_layer_candidates(int estimated, bool have_range) {
    std::vector<int> c = {1};
    if (have_range && estimated >= 4) c.push_back((estimated + 1) / 2);
    if (have_range && estimated > 1) c.push_back(estimated);
    return c;
}

// Fits every candidate on 90% of the training samples and judges it on the rest (at most 256
// samples, whole images, 8-bit sRGB PSNR); returns the chosen fit itself (no refit).
AutoChoice choose_model(
    const lvst::btf::SampleSource& source, const std::vector<std::size_t>& train_ids,
    const AutoRequest& r, const std::function<lvst::fit::LayerPlacement(int)>& place,
    const std::function<lvst::fit::FitOptions(const lvst::fit::LayerPlacement&, lvst::BrdfModel)>&
        options_for,
    int threads, lvst::Progress& progress) {
    using namespace lvst;
    constexpr double kTolerance = 0.1;  // dB: below what the held-out part resolves
    const btf::SampleSplit split = btf::split_samples(train_ids.size(), 0.1, r.seed ^ 0xA5A5u);
    std::vector<std::size_t> fit_ids, judge_ids;
    for (std::size_t i : split.train) fit_ids.push_back(train_ids[i]);
    const std::size_t judged = std::min<std::size_t>(split.holdout.size(), 256);
    for (std::size_t i = 0; i < judged; ++i)
        judge_ids.push_back(train_ids[split.holdout[i * split.holdout.size() / judged]]);
    if (fit_ids.empty() || judge_ids.empty())
        throw InputError(source.name, "too few samples to choose a model automatically (" +
                                          std::to_string(train_ids.size()) + ")");
    struct Candidate {
        AutoChoice fit;
        double psnr = 0, seconds = 0;
        std::size_t bytes = 0;
    };
    const auto texels = double(source.width) * source.height;
    const auto try_one = [&](int layers, BrdfModel model) {
        Candidate c;
        c.fit.layers = layers;
        c.fit.brdf = model;
        c.fit.placement = place(layers);
        const auto t0 = std::chrono::steady_clock::now();
        c.fit.result =
            fit::fit_material(source, fit_ids, options_for(c.fit.placement, model), &progress);
        c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        Material m = c.fit.result.material;
        quantize_to_half(m);  // judged as it will be stored
        c.psnr = fit::evaluate_material(m, source, judge_ids, {}, threads).overall.psnr_srgb();
        c.bytes = material_parameter_bytes(m);
        progress.note("auto: " + std::to_string(layers) + " " +
                      std::string(brdf_model_name(model)) + " layer(s): " + format("%.2f", c.psnr) +
                      " dB on " + std::to_string(judge_ids.size()) +
                      " held-out training samples, " + format("%.1f", c.seconds) + " s, " +
                      format("%.0f", double(m.stored_floats()) / texels) + " values per texel, " +
                      format("%.0f", double(c.bytes) / 1024.0) + " KiB");
        return c;
    };

    const BrdfModel base = r.try_lafortune ? BrdfModel::Diffuse : r.brdf;
    std::vector<Candidate> candidates;
    for (int n : r.layer_counts) candidates.push_back(try_one(n, base));
    const auto best_psnr = [](const std::vector<Candidate>& cs) {
        double best = -1e30;
        for (const Candidate& c : cs) best = std::max(best, c.psnr);
        return best;
    };
    // The fewest layers: that reach the target; within budget and best; or within the tolerance
    // of the best.
    std::size_t pick = 0;
    std::string why;
    if (r.target_psnr > 0) {
        pick = candidates.size();
        for (std::size_t i = 0; i < candidates.size() && pick == candidates.size(); ++i)
            if (candidates[i].psnr >= r.target_psnr) pick = i;
        if (pick == candidates.size()) {
            pick = 0;
            for (std::size_t i = 1; i < candidates.size(); ++i)
                if (candidates[i].psnr > candidates[pick].psnr) pick = i;
            why = "none reached " + format("%.2f", r.target_psnr) + " dB: the best";
        } else {
            why = "the fewest layers reaching " + format("%.2f", r.target_psnr) + " dB";
        }
    } else if (r.max_bytes > 0) {
        bool any = false;
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (candidates[i].bytes <= r.max_bytes &&
                (!any || candidates[i].psnr > candidates[pick].psnr)) {
                pick = i;
                any = true;
            }
        why = any ? "the best within " + std::to_string(r.max_bytes) + " bytes"
                  : "none fits in " + std::to_string(r.max_bytes) + " bytes: the smallest";
    } else {
        const double best = best_psnr(candidates);
        while (candidates[pick].psnr < best - kTolerance) ++pick;
        why = "the fewest layers within " + format("%.1f", kTolerance) + " dB of the best (" +
              format("%.2f", best) + " dB)";
    }
    Candidate chosen = std::move(candidates[pick]);
    if (r.try_lafortune) {
        Candidate lobe = try_one(chosen.fit.layers, BrdfModel::Lafortune);
        const bool fits = r.max_bytes == 0 || lobe.bytes <= r.max_bytes;
        if (fits && lobe.psnr >= chosen.psnr + kTolerance) {
            why += "; the Lafortune lobe buys " + format("%.2f", lobe.psnr - chosen.psnr) + " dB";
            chosen = std::move(lobe);
        } else {
            why += "; diffuse: the Lafortune lobe bought " +
                   format("%+.2f", lobe.psnr - chosen.psnr) + " dB" +
                   (fits ? "" : " and exceeds the byte budget");
        }
    }
    progress.note("auto: chose " + std::to_string(chosen.fit.layers) + " " +
                  std::string(brdf_model_name(chosen.fit.brdf)) + " layer(s), " + why +
                  "; the candidates were fitted on " + std::to_string(fit_ids.size()) +
                  " of the " + std::to_string(train_ids.size()) +
                  " training samples, and the chosen fit is the result");
    return std::move(chosen.fit);
}

void run(const FitArgs& a) {
    using namespace lvst;
    const int threads = a.threads >= 0 ? a.threads : tool::global_options().threads;
    const auto brdf = a.brdf == "auto" ? std::optional<BrdfModel>() : brdf_model_from_name(a.brdf);
    if (!brdf && a.brdf != "auto")
        throw InputError("--brdf '" + a.brdf + "': expected diffuse, lafortune or auto");
    if (!(a.target_psnr > 0.0 || a.target_psnr == 0.0) || a.target_psnr > 100.0)
        throw InputError("--target-psnr: expected a PSNR in dB (0, 100]");
    if ((a.target_psnr > 0.0 || a.max_bytes > 0) && a.layers_text != "auto" && a.brdf != "auto")
        throw InputError("--target-psnr and --max-bytes choose among models: they need "
                         "--layers auto or --brdf auto");
    const auto transmittance = transmittance_from_name(a.transmittance);
    if (!transmittance)
        throw InputError("--transmittance '" + a.transmittance + "': expected discrete or slab");
    // A fitted constant starts from the paper's model: independent shadow lookups, the cosine
    // law, one normal for every view (the first sweep runs as without it).
    const FittedOrFixed shadow_correlation = parse_fitted_or_fixed(
        "--shadow-correlation", a.shadow_correlation, 1e4f, "a length in texels >= 0");
    const FittedOrFixed phase_weight =
        parse_fitted_or_fixed("--phase-weight", a.phase_weight, 1.f, "a share in [0, 1]");
    const FittedOrFixed slope_variance =
        parse_fitted_or_fixed("--slope-variance", a.slope_variance, 4.f, "a variance in [0, 4]");
    if (!(a.empty_layer_epsilon > 0.f && a.empty_layer_epsilon <= 0.5f))
        throw InputError("--empty-layer-epsilon: expected a tolerance in (0, 0.5]");
    if (a.empty_layer_epsilon_given && a.empty_layers < 0)
        throw InputError("--empty-layer-epsilon removes empty layers, --keep-empty-layers keeps "
                         "them: give one of the two");
    int refine_steps = lvst::fit::FitOptions{}.refine_steps;
    if (a.refine == "off") {
        refine_steps = 0;
    } else if (!a.refine.empty()) {
        char* end = nullptr;
        const long n = std::strtol(a.refine.c_str(), &end, 10);
        if (*end != '\0' || n < 0 || n > 1000000)
            throw InputError("--refine '" + a.refine + "': expected a number of steps 0..1000000 or off");
        refine_steps = static_cast<int>(n);
    }
    const bool auto_layers = a.layers_text == "auto";
    const bool auto_brdf = a.brdf == "auto";
    int requested_layers = 0;  // 0: the estimate's choice
    if (!auto_layers && !a.layers_text.empty()) {
        char* end = nullptr;
        const long n = std::strtol(a.layers_text.c_str(), &end, 10);
        if (*end != '\0' || n < 1 || n > 16)
            throw InputError("--layers '" + a.layers_text + "': expected 1..16 or auto");
        requested_layers = static_cast<int>(n);
    }
    const fs::path out(a.output);
    if (out.empty()) throw InputError("fit: -o M.lvst is required");
    // Before loading: a refused output must not cost a fit.
    io::check_output(out, io::OutputKind::MaterialFolder, {tool::dataset_input(a.dataset)});

    auto progress = tool::make_progress();
    btf::OpenOptions open_options;
    open_options.threads = threads;
    // A UBO2014 .btf keeps its factors resident and decodes on demand (no store); `set` then
    // only carries the root and size the rest of this function reports.
    std::optional<btf::Ubo2014File> ubo;
    btf::BtfDataset set;
    btf::SampleStore store;
    btf::SampleSource source;
    if (btf::is_ubo2014_file(a.dataset)) {
        ubo = btf::Ubo2014File::open(a.dataset);
        source = btf::make_sample_source(*ubo);
        set.root = a.dataset;
        set.width = source.width;
        set.height = source.height;
    } else {
        set = btf::open_dataset(a.dataset, open_options, progress.get());
        store = btf::SampleStore::load(set, threads, progress.get());
        source = btf::make_sample_source(set, store);
    }
    const btf::SampleSplit split = btf::split_samples(source.size(), a.holdout, a.seed);
    if (split.train.empty())
        throw InputError(a.dataset, "no samples left to fit after the holdout");
    if (a.holdout > 0.0)
        progress->note("holdout: " + std::to_string(split.holdout.size()) + " of " +
                       std::to_string(source.size()) +
                       " (light, view) pairs kept out of the fit (seed " + std::to_string(a.seed) +
                       ")");
    std::vector<std::size_t> train_ids = split.train;
    if (!a.keep_outliers) {
        fit::OutlierScreenOptions so;
        so.threads = threads;
        const fit::OutlierScreen screen =
            fit::screen_outlier_samples(subset_source(source, train_ids), so, progress.get());
        progress->note("outliers: " + screen.explanation +
                       (screen.rejected.empty() ? "" : "; --keep-outliers fits them too"));
        std::vector<std::size_t> kept;
        for (std::size_t i : screen.kept) kept.push_back(train_ids[i]);
        train_ids = std::move(kept);
        if (train_ids.empty())
            throw InputError(a.dataset, "every sample was screened out as an outlier "
                                        "(--keep-outliers fits them)");
    }
    const btf::SampleSource train = subset_source(source, train_ids);

    // Height range and layer count: given, or chosen from the data.
    float bottom = 0.f, top = 0.f;
    if (!a.heights.empty()) {
        const glm::vec2 r = tool::parse_range(a.heights, "--heights");
        bottom = r.x;
        top = r.y;
    } else {
        fit::HeightEstimateOptions ho;
        ho.threads = threads;
        const fit::HeightEstimate est = fit::estimate_height_range(train, ho);
        if (est.found) {
            bottom = est.bottom;
            top = est.top;
            progress->note("heights: " + format("%.2f", bottom) + ":" + format("%.2f", top) +
                           " estimated (" + est.explanation + ")");
        } else if (requested_layers > 1) {
            // Several layers asked for: fit them over the documented fallback range rather
            // than refuse (fit::fallback_height_range says why that range).
            const fit::FallbackRange f = fit::fallback_height_range(train.width, train.height);
            bottom = f.bottom;
            top = f.top;
            progress->note("heights: " + format("%.2f", bottom) + ":" + format("%.2f", top) +
                           ", fell back: no height range could be measured (" + est.explanation +
                           "); the " + std::to_string(requested_layers) + " layers span " +
                           f.explanation + " (--heights BOTTOM:TOP sets it)");
        } else {
            // No layer count asked for: without a measured range any layer heights would be a
            // guess, and one layer needs no range.
            progress->note("heights: 0:0, no height range could be measured (" + est.explanation +
                           "); fitting one flat layer at the reference plane, which needs no range "
                           "(--layers N fits N layers over " +
                           fit::fallback_height_range(train.width, train.height).explanation +
                           ", --heights BOTTOM:TOP over a given one)");
        }
    }
    int layers = requested_layers;  // 0: the estimate's choice
    if (layers == 0) {
        const fit::LayerChoice choice = fit::choose_layer_count(bottom, top);
        layers = choice.layers;
        if (!auto_layers) progress->note("layers: " + choice.explanation);
    }
    if (layers > 1 && !(top > bottom))
        throw InputError("--layers " + std::to_string(layers) +
                         ": several layers need a height range (--heights BOTTOM:TOP)");

    // The ground layer by default where the ground seen through gaps is what the estimate
    // misses: a capture window onto a larger sample whose range was estimated (see
    // fit::place_layers_over_ground for the measurements).
    const bool ground = a.ground_layer > 0 ||
                        (a.ground_layer == 0 && a.heights.empty() && !train.tileable);
    const auto place = [&](int n) {
        fit::LayerPlacement placement;
        if (ground)
            placement = fit::place_layers_over_ground(bottom, top, n);
        else
            placement.heights = fit::layer_heights(bottom, top, n);
        return placement;
    };
    const auto options_for = [&](const fit::LayerPlacement& placement, BrdfModel model) {
        fit::FitOptions options;
        options.brdf = model;
        options.heights = placement.heights;
        options.threads = threads;
        options.seed = a.seed;
        if (a.sweeps > 0) options.sweeps = a.sweeps;
        options.refine_steps = refine_steps;
        options.extend_beyond_window = !a.window_only;
        options.reading.transmittance = *transmittance;
        options.reading.shadow_correlation = shadow_correlation.value;
        options.reading.fit_shadow_correlation = shadow_correlation.fitted;
        options.reading.slope_variance = slope_variance.value;
        options.reading.fit_slope_variance = slope_variance.fitted;
        options.reading.phase_weight = phase_weight.value;
        options.reading.fit_phase_weight = phase_weight.fitted;
        if (a.max_samples > 0) {
            options.max_samples = a.max_samples;
            options.min_samples = std::min(options.min_samples, a.max_samples);
        }
        return options;
    };

    BrdfModel model = brdf.value_or(BrdfModel::Diffuse);
    fit::LayerPlacement placement;
    fit::FitResult result;
    if (auto_layers || auto_brdf) {
        AutoRequest request;
        request.layer_counts = auto_layers ? auto_layer_candidates(layers, top > bottom)
                                           : std::vector<int>{layers};
        request.try_lafortune = auto_brdf;
        request.brdf = model;
        request.target_psnr = a.target_psnr;
        request.max_bytes = a.max_bytes;
        request.seed = a.seed;
        AutoChoice choice = choose_model(source, train_ids, request, place, options_for, threads,
                                         *progress);
        layers = choice.layers;
        model = choice.brdf;
        placement = choice.placement;
        result = std::move(choice.result);
    } else {
        placement = place(layers);
        if (ground)
            progress->note("layers: " + placement.explanation +
                           (a.ground_layer == 0 && placement.on_ground
                                ? " (the default for an estimated range of a capture that does "
                                  "not tile; --no-ground-layer spreads them over the range)"
                                : ""));
        const fit::FitOptions options = options_for(placement, model);
        std::string heights_text;
        for (float h : options.heights)
            heights_text += (heights_text.empty() ? "" : " ") + format("%.2f", h);
        progress->note("fitting " + std::to_string(layers) + " " +
                       std::string(brdf_model_name(model)) + " layer(s) at heights " +
                       heights_text + " to " + std::to_string(train_ids.size()) + " samples of " +
                       std::to_string(set.width) + "x" + std::to_string(set.height));
        result = fit::fit_material(source, train_ids, options, progress.get());
    }
    Material& m = result.material;
    // A mesh carries the material at the lowest surface the estimate tracked, as it would
    // without the ground layer; the ground then lies below the mesh, seen through the gaps.
    if (placement.on_ground) m.surface_height = bottom;
    // Layers the fit left transparent and black cost storage and lookups, not error
    // (fit/empty_layers.hpp states the bound). By default only where the layer count was the
    // tool's choice: a count asked for stays as asked.
    const bool asked = a.empty_layers > 0 || a.empty_layer_epsilon_given;
    if (asked || (a.empty_layers == 0 && auto_layers)) {
        fit::EmptyLayerOptions eo;
        eo.epsilon = a.empty_layer_epsilon;
        const fit::EmptyLayerRemoval removal = fit::remove_empty_layers(m, eo);
        if (!removal.removed.empty())
            progress->note(removal.explanation +
                           (asked ? ""
                                  : " (the default for --layers auto; --keep-empty-layers keeps "
                                    "them)"));
    }

    // Training error on an even subset of the training samples (a full render of every sample
    // would cost as much as the fit).
    std::vector<std::size_t> probe;
    const std::size_t probes = std::min<std::size_t>(train_ids.size(), 256);
    for (std::size_t i = 0; i < probes; ++i)
        probe.push_back(train_ids[i * train_ids.size() / probes]);
    const fit::EvaluationReport train_error =
        fit::evaluate_material(m, source, probe, {}, threads, nullptr);
    m.fit.source = fs::absolute(set.root).lexically_normal().string();
    m.fit.rmse = train_error.overall.rmse();
    m.fit.psnr_srgb = train_error.overall.psnr_srgb();
    m.fit.seconds = result.seconds;
    m.fit.samples = result.samples_used;

    std::string held;
    if (!split.holdout.empty()) {
        const fit::EvaluationReport h =
            fit::evaluate_material(m, source, split.holdout, {}, threads, progress.get());
        held = ", held-out RMSE " + format("%.5f", h.overall.rmse()) + " PSNR " +
               format("%.2f", h.overall.psnr_srgb()) + " dB (" +
               std::to_string(split.holdout.size()) + " samples)";
    }
    quantize_to_half(m);
    write_material(m, out);
    std::printf(
        "fit: %s, %d %s layer(s), %.1f s, %zu samples used (%zu texel updates), train RMSE "
        "%.5f PSNR %.2f dB%s\n",
        out.string().c_str(), m.layer_count(), std::string(brdf_model_name(model)).c_str(),
        result.seconds, result.samples_used, result.updates, m.fit.rmse, m.fit.psnr_srgb,
        held.c_str());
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
                    "number of steps (each about 49152 training pixels, at most 1.5 passes over "
                    "the images; default 500), or off for the paper's per-layer fit alone");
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
