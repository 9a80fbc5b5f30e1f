// The layer sweep of the paper's Section 4 (see fitter.hpp for the outline): the schedule
// (fit_schedule.hpp) run step by step over the solves of fitter_state.hpp, and what the fit
// hands to the joint refinement.
//
// This work is based on: S. Magda and D. Kriegman, Reconstruction of Volumetric Surface
// Textures for Real-Time Rendering, EGSR 2006 (Eq. 6-14, Appendix A), and on the incremental
// Gauss-Newton method of D. Bertsekas, Incremental least squares methods and the extended
// Kalman filter, SIAM J. Optim. 1996.
#include <lvst/fit/fitter.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <string>

#include <lvst/fit/fit_schedule.hpp>
#include <lvst/fit/joint_refine.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/sampling.hpp>

#include "fitter_state.hpp"

namespace lvst::fit {

FitOptions& FitOptions::use_paper_reading() {
    reading.transmittance = Transmittance::Discrete;
    reading.shadow_correlation = reading.phase_weight = reading.slope_variance = 0.f;
    reading.fit_phase_weight = reading.fit_slope_variance = reading.fit_shadow_correlation = false;
    return *this;
}

namespace detail {

using Clock = std::chrono::steady_clock;

Fitter::Fitter(const btf::SampleSource& source, std::vector<std::size_t> train,
               const FitOptions& options, Progress* progress)
    : source_(source),
      options_(options),
      progress_(progress),
      stream_(source, std::move(train), options.seed, eval_options(options, false),
              options.threads) {
    pixels_ = static_cast<std::size_t>(source.width) * source.height;
    m_ = Material::create(source.width, source.height, options.brdf, options.heights,
                          source.tileable, options.extents);
    seen_.resize(options.heights.size());
    if (options.initial) {
        m_ = *options.initial;
        m_.fit = {};
    }
    // The reading of the model the whole fit works in (the forward model is
    // evaluate_ray's, so this is all the solvers need to know of it, apart from the
    // derivatives, which fit_gradient.hpp and the slab's Eq. 13 in attenuation_solve.cpp
    // provide).
    m_.transmittance = options.reading.transmittance;
    m_.shadow_correlation = options.reading.shadow_correlation;
    m_.phase_weight = options.reading.phase_weight;
    m_.slope_variance = options.reading.slope_variance;
    if (options.initial) return;
    // All layers start transparent and black (they add nothing until they are fitted);
    // the bottom layer is opaque by definition.
    for (Layer& layer : m_.layers) {
        for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB})
            std::fill(layer.plane(c).begin(), layer.plane(c).end(), 0.f);
        if (options.brdf == BrdfModel::Lafortune)
            for (Channel c : {Channel::KsR, Channel::KsG, Channel::KsB})
                std::fill(layer.plane(c).begin(), layer.plane(c).end(), 0.f);
    }
}

EvalOptions Fitter::eval_options(const FitOptions& o, bool shadows) {
    EvalOptions e;
    e.shadows = shadows;
    e.theta_cap_deg = o.theta_cap_deg;
    e.incident_radiance = 1.f;  // samples are decoded divided by Li
    return e;
}

FitResult Fitter::run() {
    const auto start = Clock::now();
    const int layers = m_.layer_count();
    // The schedule is data (fit_schedule.hpp): the progress total is what it draws.
    const std::vector<FitStep> plan = plan_fit(options_, layers);
    planned_ = planned_samples(plan);
    if (progress_) progress_->begin("fit", planned_);

    // One note per layer and sweep, gathered over the layer's steps.
    std::string line;
    std::optional<SolveStats> opaque_stats;
    double mean_a = -1.0;
    for (std::size_t i = 0; i < plan.size(); ++i) {
        const FitStep& step = plan[i];
        sweep_ = step.sweep;
        const bool in_sweep = step.sweep < options_.sweeps;
        const int n = step.layer;
        switch (step.kind) {
            case FitStepKind::Brdf: {
                const SolveStats s = solve_brdf(step);
                if (!in_sweep) {
                    note("shadows, layer " + std::to_string(n + 1) + "/" +
                         std::to_string(layers) + ": brdf " + describe(s));
                } else if (step.opaque) {
                    opaque_stats = s;
                } else if (n == layers - 1) {
                    line = sweep_heading(step, layers) + " brdf " + describe(s);
                } else {
                    if (step.joint) {
                        const auto a = m_.layers[n].plane(Channel::A);
                        mean_a = std::accumulate(a.begin(), a.end(), 0.0) /
                                 double(std::max<std::size_t>(a.size(), 1));
                    }
                    line = sweep_heading(step, layers) +
                           (opaque_stats ? " opaque " + describe(*opaque_stats)
                                         : std::string(step.joint ? " joint a"
                                                                  : " current Ll")) +
                           ", mean a " + io::fixed(mean_a, 3) + ", brdf " + describe(s);
                }
                break;
            }
            case FitStepKind::Attenuation:
                mean_a = solve_attenuation(n, step.shadowed);
                break;
            case FitStepKind::ViewConstants: {
                const ViewConstants v = solve_view_constants();
                m_.phase_weight = v.phase_weight;
                m_.slope_variance = v.slope_variance;
                m_.shadow_correlation = v.shadow_correlation;
                note("sweep " + std::to_string(step.sweep + 1) + ": phase weight " +
                     io::fixed(m_.phase_weight, 3) + ", slope variance " +
                     io::fixed(m_.slope_variance, 3) + ", shadow correlation " +
                     io::fixed(m_.shadow_correlation, 3));
                break;
            }
            case FitStepKind::DiffuseRadiance:
                solve_diffuse_radiance(n);
                break;
            case FitStepKind::FillTexels:
                if (!m_.tileable) fill_rarely_seen_texels();
                break;
        }
        // A layer's note once its last step in the sweep has run.
        const bool layer_done = i + 1 == plan.size() || plan[i + 1].layer != n ||
                                plan[i + 1].sweep != step.sweep;
        if (in_sweep && n >= 0 && layer_done && !line.empty()) {
            note(line);
            line.clear();
            opaque_stats.reset();
            mean_a = -1.0;
        }
    }
    if (progress_) progress_->update(planned_);

    FitResult result;
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    result.samples_used = stream_.used();
    result.updates = updates_;
    result.material = std::move(m_);
    if (progress_) progress_->end();
    return result;
}

std::string Fitter::describe(const SolveStats& s) const {
    return std::to_string(s.drawn) + " samples, " +
           io::fixed(100.0 * double(s.converged) / double(std::max<std::size_t>(s.texels, 1)), 1) +
           "% converged";
}

std::string Fitter::sweep_heading(const FitStep& step, int layers) const {
    return "sweep " + std::to_string(step.sweep + 1) + (step.shadowed ? " (shadows)" : "") +
           ", layer " + std::to_string(step.layer + 1) + "/" + std::to_string(layers) +
           " (h " + io::fixed(m_.layers[step.layer].height, 2) + "):";
}

void Fitter::note(const std::string& line) {
    if (progress_) progress_->note(line);
}

void Fitter::advance(double samples) {
    done_ += samples;
    if (progress_) progress_->update(std::min(done_, planned_));
}

}  // namespace detail

namespace {

using detail::Fitter;

// The refinement's batch error for its note: sRGB errors as the PSNR they amount to (before the
// 8-bit rounding and the clamp of an evaluation), linear ones as an RMSE (%g: data far out of
// range gives a short figure, not forty digits).
std::string refine_error_text(RefineLoss loss, double mse) {
    if (loss == RefineLoss::Srgb)
        return io::format_text("%.2f dB", mse > 0.0 ? -10.0 * std::log10(mse) : 99.0);
    return io::format_text("RMSE %.5g", std::sqrt(mse));
}

void check_options(const btf::SampleSource& source, const FitOptions& o) {
    if (o.heights.empty()) throw InputError("fit options", "no layers");
    if (o.initial) {
        const Material& m = *o.initial;
        bool same = m.width == source.width && m.height == source.height && m.brdf == o.brdf &&
                    m.layer_count() == static_cast<int>(o.heights.size());
        for (int n = 0; same && n < m.layer_count(); ++n) same = m.layers[n].height == o.heights[n];
        if (!same)
            throw InputError("fit options", "initial material differs in size, model or heights");
    }
    for (std::size_t i = 0; i < o.heights.size(); ++i) {
        if (!std::isfinite(o.heights[i])) throw InputError("fit options", "height is not finite");
        if (i > 0 && !(o.heights[i] < o.heights[i - 1]))
            throw InputError("fit options", "layer heights must strictly decrease (top first)");
    }
    if (source.width <= 0 || source.height <= 0) throw InputError(source.name, "no pixels");
    if (!source.decode) throw InputError(source.name, "no decoder");
    if (o.refine_steps < 0) throw InputError("fit options", "refine_steps must be >= 0");
    if (!(o.refine_passes > 0.0 && std::isfinite(o.refine_passes)))
        throw InputError("fit options", "refine_passes must be positive");
    if (o.max_samples == 0 || o.tuning.block == 0 || o.sweeps < 0)
        throw InputError("fit options", "max_samples and block must be positive, sweeps >= 0");
    if (!(o.tuning.lambda_initial > 0.0 && o.tuning.lambda_initial <= 1.0))
        throw InputError("fit options", "lambda_initial must be in (0, 1]");
}

// The options the fit runs with for `options` on the usable samples `ids`: one layer's longer
// solves in place of sweeps, and the extents of layers beyond a capture's window.
FitOptions options_to_run(const btf::SampleSource& source, const std::vector<std::size_t>& ids,
                          const FitOptions& options) {
    FitOptions o = options;
    if (o.heights.size() == 1 && o.sweeps > 2) {
        // One layer has nothing to sweep against: two longer solves (the second restarting
        // from the first's estimate with a fresh curvature) do the work of the sweeps.
        o.max_samples *= 2;
        o.sweeps = 2;
    }
    // Two solves of twice the length already end with lambda near 1 (0.9975), so a faster
    // last approach gains nothing here and would only keep the first, badly linearised steps
    // of a Lafortune lobe (docs/fitting.md, The algorithm).
    if (o.heights.size() == 1) o.tuning.final_lambda_time = o.tuning.lambda_time;
    if (o.heights.size() == 1) o.tuning.shadowed_refit = false;  // nothing above casts shadows
    if (o.extents.empty() && !source.tileable && o.extend_beyond_window && !o.initial) {
        std::vector<DirectionPair> dirs;
        dirs.reserve(ids.size());
        for (std::size_t k : ids) dirs.push_back(source.directions[k]);
        o.extents = layer_extents(source.width, source.height, dirs, o.heights, o.theta_cap_deg,
                                  kExtentGuardTexels);
    }
    return o;
}

}  // namespace

std::vector<std::size_t> usable_training_samples(const btf::SampleSource& source,
                                                 std::span<const std::size_t> train,
                                                 float theta_cap_deg) {
    const float cos_cap = std::cos(theta_cap_deg * kDegToRad);
    auto usable = [&](std::size_t k) {
        const DirectionPair& d = source.directions[k];
        return d.wi.z >= cos_cap && d.wo.z >= cos_cap;
    };
    std::vector<std::size_t> ids;
    if (train.empty()) {
        for (std::size_t k = 0; k < source.size(); ++k)
            if (usable(k)) ids.push_back(k);
    } else {
        for (std::size_t k : train) {
            if (k >= source.size()) throw InputError(source.name, "training index out of range");
            if (usable(k)) ids.push_back(k);
        }
    }
    return ids;
}

RefineOptions refine_options(const FitOptions& o, int width, int height, std::size_t training) {
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    const auto steps = static_cast<std::size_t>(std::max(o.refine_steps, 0));
    const auto affordable =
        std::max<std::size_t>(1, static_cast<std::size_t>(o.refine_passes * double(training)));
    RefineOptions ro;
    ro.batch = std::max<std::size_t>(
        1, std::min((kRefineBatchRays + pixels / 2) / std::max<std::size_t>(pixels, 1),
                    affordable / std::max<std::size_t>(steps, 1)));
    ro.images = std::min(steps * ro.batch, affordable);
    ro.theta_cap_deg = o.theta_cap_deg;
    ro.threads = o.threads;
    ro.seed = o.seed;
    ro.refine_phase_weight = o.reading.fit_phase_weight;
    ro.refine_slope_variance = o.reading.fit_slope_variance;
    ro.refine_shadow_correlation = o.reading.fit_shadow_correlation;
    ro.refine_heights = o.refine_heights;
    return ro;
}

FitResult fit_material(const btf::SampleSource& source, std::span<const std::size_t> train,
                       const FitOptions& options, Progress* progress) {
    check_options(source, options);
    const std::vector<std::size_t> ids =
        usable_training_samples(source, train, options.theta_cap_deg);
    if (ids.empty()) throw InputError(source.name, "no usable samples to fit");
    const FitOptions o = options_to_run(source, ids, options);
    Fitter fitter(source, ids, o, progress);
    FitResult result = fitter.run();
    if (o.refine_steps > 0) {
        const RefineOptions ro = refine_options(o, source.width, source.height, ids.size());
        result.sweeps = result.material;
        const RefineResult r = refine_material(result.material, source, ids, ro, progress);
        if (progress)
            progress->note("refine: " + std::to_string(r.batches) + " steps of " +
                           std::to_string(ro.batch) + " images, error " +
                           refine_error_text(ro.loss, r.first_error) + " -> " +
                           refine_error_text(ro.loss, r.last_error) + " in " +
                           std::to_string(static_cast<int>(std::lround(r.seconds))) + " s");
        result.refine_seconds = r.seconds;
        result.seconds += r.seconds;
    }
    return result;
}

}  // namespace lvst::fit
