// The layer sweep of the paper's Section 4 (see fitter.hpp for the outline).
//
// This work is based on: S. Magda and D. Kriegman, Reconstruction of Volumetric Surface
// Textures for Real-Time Rendering, EGSR 2006 (Eq. 6-14, Appendix A), and on the incremental
// Gauss-Newton method of D. Bertsekas, Incremental least squares methods and the extended
// Kalman filter, SIAM J. Optim. 1996.
#include <lvst/fit/fitter.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <random>
#include <string>

#include <Eigen/Core>
#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <opencv2/imgproc.hpp>

#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fit_schedule.hpp>
#include <lvst/fit/fit_gradient.hpp>
#include <lvst/fit/joint_refine.hpp>
#include <lvst/fit/texel_fill.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/sampling.hpp>

#include "ekf_step.hpp"
#include "layer_context.hpp"
#include "sample_stream.hpp"

namespace lvst::fit {

std::vector<float> layer_heights(float bottom, float top, int layers) {
    std::vector<float> h;
    if (layers <= 0) return h;
    if (layers == 1) return {0.5f * (bottom + top)};
    for (int n = 0; n < layers; ++n)
        h.push_back(top - (top - bottom) * static_cast<float>(n) / static_cast<float>(layers - 1));
    return h;
}

std::vector<TexelRect> layer_extents(int width, int height, std::span<const DirectionPair> dirs,
                                     std::span<const float> heights, float theta_cap_deg,
                                     int guard) {
    // Offsets from the window of every lookup a training ray makes on layer n: its view lookup
    // h_n t(wo), and the light lookups of the points below it on their way to the light,
    // h_j t(wo) + (h_n - h_j) t(wi) for every layer j under n.
    const std::size_t layers = heights.size();
    std::vector<glm::vec2> lo(layers, glm::vec2{0.f}), hi(layers, glm::vec2{0.f});
    for (const DirectionPair& d : dirs) {
        const glm::vec2 to = parallax_per_height(d.wo, theta_cap_deg);
        const glm::vec2 ti = parallax_per_height(d.wi, theta_cap_deg);
        for (std::size_t n = 0; n < layers; ++n) {
            auto add = [&](glm::vec2 v) {
                lo[n] = glm::min(lo[n], v);
                hi[n] = glm::max(hi[n], v);
            };
            add(heights[n] * to);
            for (std::size_t j = n + 1; j < layers; ++j)
                add(heights[j] * to + (heights[n] - heights[j]) * ti);
        }
    }
    std::vector<TexelRect> extents(layers);
    for (std::size_t n = 0; n < layers; ++n) {
        // A bilinear lookup at offset v needs texels floor(v) .. ceil(v) beyond the border
        // texels; the slack absorbs rounding of positions that land on a texel exactly.
        constexpr float kSlack = 1e-3f;
        const int x0 = std::min(0, static_cast<int>(std::floor(lo[n].x + kSlack)));
        const int y0 = std::min(0, static_cast<int>(std::floor(lo[n].y + kSlack)));
        const int x1 = std::max(width, width + static_cast<int>(std::ceil(hi[n].x - kSlack)));
        const int y1 = std::max(height, height + static_cast<int>(std::ceil(hi[n].y - kSlack)));
        extents[n] = {x0, y0, x1 - x0, y1 - y0};
        if (guard > 0 && !(extents[n] == TexelRect{0, 0, width, height}))
            extents[n] = {x0 - guard, y0 - guard, x1 - x0 + 2 * guard, y1 - y0 + 2 * guard};
    }
    return extents;
}

namespace {

using Clock = std::chrono::steady_clock;

using detail::SampleStream;

using detail::ContextBuilder;
using detail::LayerContext;

// ---------------------------------------------------------------------------------------------
// Per-texel solver state, structure of arrays over texels. The parameters themselves live in
// the layer's planes (the layer being solved is never read by its own forward model: above,
// below and the shadows on layer n come from other layers). P = C^-1 is kept per texel as one
// contiguous NP x NP block because each Sherman-Morrison update touches all of it.
struct SolverState {
    std::vector<float> theta;          // texels * NP: each texel's running estimate
    std::vector<double> inverse;       // texels * NP * NP
    std::vector<double> gradient_sum;  // texels * NP: sum of g r since the last step (Eq. 12)
    std::vector<std::uint32_t> count;  // valid samples seen in this solve
    std::vector<std::uint16_t> quiet;  // consecutive steps below the tolerance
    std::vector<std::uint8_t> converged;
};

// Prior variances (the initial P) and the scales the convergence test measures steps in.
struct ParamScales {
    std::array<double, kMaxParamCount> prior{};
    std::array<double, kMaxParamCount> unit{};
};

constexpr double kAttenuationPrior = 0.05;  // prior variance of a in a joint solve (sd 0.22)
constexpr int kSlabGrid = 33;  // candidate a of the slab's Eq. 13 (spacing 1/32, then a parabola)

ParamScales param_scales() {
    ParamScales s;
    // Kd: sd 0.5; N.xy: sd 0.3; Ks: sd 0.5; C: sd 0.3; k: sd 5.
    const double prior[kMaxParamCount] = {0.25, 0.25, 0.25, 0.09, 0.09, 0.25,
                                          0.25, 0.25, 0.09, 0.09, 0.09, 25.0};
    const double unit[kMaxParamCount] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 20};
    std::copy(std::begin(prior), std::end(prior), s.prior.begin());
    std::copy(std::begin(unit), std::end(unit), s.unit.begin());
    return s;
}

bool all_finite(const glm::vec3& v, const std::array<std::array<float, kMaxParamCount>, 3>& jac,
                int count) {
    bool ok = std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    for (int c = 0; c < 3 && ok; ++c)
        for (int j = 0; j < count; ++j) ok = ok && std::isfinite(jac[c][j]);
    return ok;
}

// A texel of the chunk being solved: its position and its parameters at the start of the block
// (what its neighbours' lookups see), and whether the block's samples still update it.
struct ChunkTexel {
    glm::ivec2 q{0};
    float start[kMaxParamCount] = {};
    float start_a = 0.f;
    bool active = false;
};

enum class SampleOutcome { Skipped, Added, Converged };

// One texel's share of one sample in a BRDF solve: the prediction and its Jacobian at the
// texel's running estimate, the EKF's update (Eq. 11), and every `every` samples the
// Gauss-Newton step (Eq. 12) and the convergence test. NB parameters of the BRDF and normal,
// then a when JointA. Everything that stays fixed over the solve is held here.
template <int NB, bool JointA>
struct TexelUpdate {
    static constexpr int NP = NB + (JointA ? 1 : 0);
    using Mat = Eigen::Matrix<double, NP, NP>;
    using Vec = Eigen::Matrix<double, NP, 1>;

    const Material& m;
    const FitOptions& options;
    BrdfModel model;
    bool opaque;      // the layer opaque in the residual
    bool slab;        // Transmittance::Slab
    double l0, tau;   // forgetting: 1 - (1 - l0) exp(-m / tau)
    std::uint32_t every;
    const ParamScales& scales;
    SolverState& st;

    SampleOutcome add_sample(std::size_t t, const ChunkTexel& ct, const LayerContext& c,
                             const RayGeometry& g,
                             std::array<std::array<float, kMaxParamCount>, 3>& jac) const {
        float* theta = st.theta.data() + t * NP;
        const float* start = ct.start;
        const float start_a = ct.start_a;
        Eigen::Map<Mat> P(st.inverse.data() + t * NP * NP);
        Eigen::Map<Vec> gsum(st.gradient_sum.data() + t * NP);
        // Layer n where the ray meets it, with this texel's share moved to its running
        // estimate.
        const float wq = c.own_weight;
        TexelParams p = c.at_lookup;
        float v[kMaxParamCount] = {};
        pack_params(model, p, v);
        for (int j = 0; j < NB; ++j) v[j] += wq * (theta[j] - start[j]);
        unpack_params(model, v, p);
        float a = opaque ? 0.f : c.at_lookup.a;
        if constexpr (JointA) a += wq * (theta[NB] - start_a);
        // The layer's transmittance along the view ray and its derivative with respect to a
        // at the lookup (1 for the discrete reading).
        float da = 1.f;
        if (slab) {
            const float s_o = g.view_exponent;
            if constexpr (JointA) da = slab_transmittance_derivative(a, s_o, kSlabDerivativeFloor);
            a = slab_transmittance(a, s_o);
        }
        // NB may be a prefix (diffuse part of a Lafortune layer): the entries beyond it are
        // computed and not used.
        const glm::vec3 ll = layer_reflected_jacobian(m, p, g, c.light, jac);
        // A lobe base above 1 with a large exponent overflows: such a sample says nothing
        // usable about the parameters.
        if (!all_finite(ll, jac, NB)) return SampleOutcome::Skipped;
        // Forgetting (Eq. 11), moved smoothly from l0 towards 1.
        const double lambda = 1.0 - (1.0 - l0) * std::exp(-double(st.count[t]) / tau);
        ekf::forget(P, lambda);
        const double scale = double(c.visibility) * double(wq);
        // The texel shares this residual with the neighbours in its lookup, which all correct
        // it at once. Counting the curvature as if the whole lookup moved with the texel
        // (g g^T / w_q) makes the simultaneous steps add up to one correction instead of
        // 1 / w_q of them.
        const double curvature = options.coupled_curvature ? 1.0 / std::sqrt(double(wq)) : 1.0;
        for (int ch = 0; ch < 3; ++ch) {
            Vec gv;
            for (int j = 0; j < NB; ++j) gv[j] = scale * jac[ch][j];
            if constexpr (JointA) gv[NB] = scale * da * c.below[ch];
            const double r =
                double(c.visibility) * (ll[ch] + a * c.below[ch]) + c.above[ch] - c.measured[ch];
            const Vec h = gv * curvature;
            ekf::add_curvature(P, h);
            gsum += gv * r;
        }
        if (++st.count[t] % every != 0) return SampleOutcome::Added;
        // Eq. 12: one Gauss-Newton step from the batch's gradient.
        const Vec step = ekf::gauss_newton_step(P, gsum);
        if (!step.allFinite()) {
            // Numerical breakdown: restart this texel's curvature.
            P.setZero();
            for (int j = 0; j < NB; ++j) P(j, j) = scales.prior[j];
            if constexpr (JointA) P(NB, NB) = kAttenuationPrior;
            return SampleOutcome::Added;
        }
        double largest = 0.0;
        for (int j = 0; j < NP; ++j) {
            theta[j] -= static_cast<float>(step[j]);
            largest = std::max(largest, std::abs(step[j]) / (j < NB ? scales.unit[j] : 1.0));
        }
        float full[kMaxParamCount];
        std::copy(start, start + kMaxParamCount, full);
        std::copy(theta, theta + NB, full);
        clamp_params(model, full);
        std::copy(full, full + NB, theta);
        if constexpr (JointA) theta[NB] = std::clamp(theta[NB], 0.f, 1.f);
        ekf::symmetrize(P);
        st.quiet[t] = largest < options.tolerance ? static_cast<std::uint16_t>(st.quiet[t] + 1)
                                                  : std::uint16_t{0};
        if (st.count[t] >= options.min_samples && st.quiet[t] >= options.patience) {
            st.converged[t] = 1;
            return SampleOutcome::Converged;
        }
        return SampleOutcome::Added;
    }
};

struct SolveStats {
    std::size_t texels = 0;  // of the layer solved
    std::size_t drawn = 0;
    std::size_t converged = 0;
    std::size_t updates = 0;
};

class Fitter {
public:
    Fitter(const btf::SampleSource& source, std::vector<std::size_t> train, const FitOptions& options,
           Progress* progress)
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
        // derivatives, which fit_gradient.hpp and the slab's Eq. 13 below provide).
        m_.transmittance = options.transmittance;
        m_.shadow_correlation = options.shadow_correlation;
        m_.phase_weight = options.phase_weight;
        m_.slope_variance = options.slope_variance;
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

    static EvalOptions eval_options(const FitOptions& o, bool shadows) {
        EvalOptions e;
        e.shadows = shadows;
        e.theta_cap_deg = o.theta_cap_deg;
        e.incident_radiance = 1.f;  // samples are decoded divided by Li
        return e;
    }

    FitResult run() {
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
                               ", mean a " + format(mean_a, 3) + ", brdf " + describe(s);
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
                         format(m_.phase_weight, 3) + ", slope variance " +
                         format(m_.slope_variance, 3) + ", shadow correlation " +
                         format(m_.shadow_correlation, 3));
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

private:
    static std::string format(double v, int digits) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.*f", digits, v);
        return buf;
    }
    std::string describe(const SolveStats& s) const {
        return std::to_string(s.drawn) + " samples, " +
               format(100.0 * double(s.converged) / double(std::max<std::size_t>(s.texels, 1)), 1) +
               "% converged";
    }
    std::string sweep_heading(const FitStep& step, int layers) const {
        return "sweep " + std::to_string(step.sweep + 1) + (step.shadowed ? " (shadows)" : "") +
               ", layer " + std::to_string(step.layer + 1) + "/" + std::to_string(layers) +
               " (h " + format(m_.layers[step.layer].height, 2) + "):";
    }
    void note(const std::string& line) {
        if (progress_) progress_->note(line);
    }
    void advance(double samples) {
        done_ += samples;
        if (progress_) progress_->update(std::min(done_, planned_));
    }

    // ---- Eq. 11-12: incremental Gauss-Newton / EKF over the sample stream -------------------
    // The step says which layer, under shadows or not, from the prior or the current estimate,
    // opaque or not, with the attenuation in the EKF's vector (`joint`) or not, and whether a
    // Lafortune lobe stays as it is (`diffuse_only`: Kd and N alone).
    SolveStats solve_brdf(const FitStep& step) {
        if (options_.brdf == BrdfModel::Lafortune && !step.diffuse_only)
            return step.joint ? solve_brdf_impl<kLafortuneParamCount, true>(step)
                              : solve_brdf_impl<kLafortuneParamCount, false>(step);
        return step.joint ? solve_brdf_impl<kDiffuseParamCount, true>(step)
                          : solve_brdf_impl<kDiffuseParamCount, false>(step);
    }

    template <int NB, bool JointA>
    SolveStats solve_brdf_impl(const FitStep& solve) {
        const int n = solve.layer;
        const bool shadows = solve.shadowed, initialise = solve.initialise, opaque = solve.opaque;
        constexpr int NP = TexelUpdate<NB, JointA>::NP;  // BRDF and normal, then a when joint
        // NB may be a prefix of the model's vector (Kd and N only): the rest stays as it is.
        const BrdfModel model = options_.brdf;
        Layer& layer = m_.layers[n];
        const std::size_t texels = layer.texel_count();
        if (initialise) {
            // A grey start (the layer was black while it took no part).
            for (std::size_t t = 0; t < texels; ++t) {
                TexelParams p = texel_params(layer, model, t);
                p.kd = glm::vec3{0.5f};
                if (model == BrdfModel::Lafortune) {
                    p.ks = glm::vec3{options_.lafortune_diffuse_first ? 0.f : 0.1f};
                    p.cx = -1.f;
                    p.cy = -1.f;
                    p.cz = 1.f;
                    p.k = 8.f;
                }
                set_texel_params(layer, model, t, p);
            }
        }
        const ParamScales scales = param_scales();
        SolverState st;
        st.theta.assign(texels * NP, 0.f);
        // Every solve starts from the prior's curvature (the estimate itself carries over).
        st.inverse.assign(texels * NP * NP, 0.0);
        st.gradient_sum.assign(texels * NP, 0.0);
        st.count.assign(texels, 0);
        st.quiet.assign(texels, 0);
        st.converged.assign(texels, 0);
        std::vector<std::uint8_t> touched(texels, 0);  // seen by a sample of the current block
        for (std::size_t t = 0; t < texels; ++t) {
            const TexelParams p = texel_params(layer, model, t);
            float full[kMaxParamCount] = {};
            pack_params(model, p, full);
            std::copy(full, full + NB, st.theta.data() + t * NP);
            if constexpr (JointA) st.theta[t * NP + NB] = p.a;
            for (int j = 0; j < NB; ++j) st.inverse[t * NP * NP + j * NP + j] = scales.prior[j];
            if constexpr (JointA) st.inverse[t * NP * NP + NB * NP + NB] = kAttenuationPrior;
        }

        const EvalOptions eval = eval_options(options_, shadows);
        const bool slab = m_.transmittance == Transmittance::Slab;
        const double l0 = options_.lambda_initial;
        const double tau = sweep_ == options_.sweeps - 1 ? options_.final_lambda_time
                                                         : options_.lambda_time;
        const std::uint32_t every = static_cast<std::uint32_t>(std::max(1, options_.step_every));
        const TexelUpdate<NB, JointA> update{m_,   options_, model, opaque, slab,
                                             l0,   tau,      every, scales, st};
        SolveStats stats;
        stats.texels = texels;
        std::atomic<std::size_t> updates{0};
        const std::size_t budget = options_.max_samples;
        while (stats.drawn < budget) {
            const std::size_t count = std::min(options_.block, budget - stats.drawn);
            const SampleStream::Block& block = stream_.next(count);
            const std::size_t image_size = pixels_ * 3;
            // The layer's planes hold the parameters as they were at the start of the block
            // (what neighbours' lookups see); each texel's own running estimate is theta.
            const ContextBuilder::BlockOffsets offsets =
                ContextBuilder(m_, source_, n, eval, options_.lookup).block_offsets(block.geometry);
            parallel_for(texels, options_.threads, 64, [&](std::size_t b, std::size_t e) {
                ContextBuilder ctx(m_, source_, n, eval, options_.lookup);
                LayerContext c;
                std::array<std::array<float, kMaxParamCount>, 3> jac;
                std::size_t local_updates = 0;
                // Chunks of texels, each sample of the block over the whole chunk in turn: the
                // rays of neighbouring texels for one sample read neighbouring texels of every
                // layer, so the planes stream through the cache once per sample instead of once
                // per texel and sample. Each texel still sees the samples in stream order, so
                // the result is the same as texel by texel.
                constexpr std::size_t kChunk = 64;
                std::array<ChunkTexel, kChunk> chunk;
                for (std::size_t c0 = b; c0 < e; c0 += kChunk) {
                    const std::size_t c1 = std::min(e, c0 + kChunk);
                    for (std::size_t t = c0; t < c1; ++t) {
                        ChunkTexel& ct = chunk[t - c0];
                        ct.active = false;
                        touched[t] = 0;
                        if (st.converged[t]) continue;
                        ct.q = ctx.texel_position(t);
                        bool seen = false;
                        for (std::size_t s = 0; s < block.ids.size() && !seen; ++s)
                            seen = ctx.may_see(offsets, ct.q, s);
                        if (!seen) continue;
                        touched[t] = 1;
                        ct.active = true;
                        const TexelParams start_params = texel_params(layer, model, t);
                        std::fill(ct.start, ct.start + kMaxParamCount, 0.f);
                        pack_params(model, start_params, ct.start);
                        ct.start_a = start_params.a;
                    }
                    for (std::size_t s = 0; s < block.ids.size(); ++s) {
                        for (std::size_t t = c0; t < c1; ++t) {
                            ChunkTexel& ct = chunk[t - c0];
                            if (!ct.active) continue;
                            if (!ctx.may_see(offsets, ct.q, s)) continue;
                            const RayGeometry& g = block.geometry[s];
                            if (!ctx.build(t, block.ids[s], g, block.pixels.data() + s * image_size,
                                           !opaque, options_.min_visibility, c))
                                continue;
                            const SampleOutcome outcome = update.add_sample(t, ct, c, g, jac);
                            if (outcome == SampleOutcome::Skipped) continue;
                            ++local_updates;
                            // The rest of the block passes a converged texel by.
                            if (outcome == SampleOutcome::Converged) ct.active = false;
                        }
                    }
                }
                updates += local_updates;
            });
            // Publish the block's estimates (deterministic: every texel wrote only its own).
            // A texel no sample of the block saw kept its estimate: nothing to publish.
            parallel_for(texels, options_.threads, 1024, [&](std::size_t b, std::size_t e) {
                for (std::size_t t = b; t < e; ++t) {
                    if (!touched[t]) continue;
                    TexelParams p = texel_params(layer, model, t);
                    float full[kMaxParamCount] = {};
                    pack_params(model, p, full);
                    std::copy(st.theta.data() + t * NP, st.theta.data() + t * NP + NB, full);
                    unpack_params(model, full, p);
                    if constexpr (JointA) p.a = st.theta[t * NP + NB];
                    set_texel_params(layer, model, t, p);
                }
            });
            stats.drawn += block.ids.size();
            advance(double(block.ids.size()));
            stats.converged = static_cast<std::size_t>(
                std::count(st.converged.begin(), st.converged.end(), std::uint8_t{1}));
            seen_[static_cast<std::size_t>(n)] = st.count;
            if (stats.converged == texels) break;
        }
        advance(double(budget - std::min(budget, stats.drawn)));
        stats.updates = updates.load();
        updates_ += stats.updates;
        return stats;
    }

    // Streams `budget` samples in blocks and calls visit(t, context, geometry) for every texel t
    // of layer n and every sample whose context is valid. Texels are split over threads (each
    // texel on one thread, samples in stream order), so visit may update per-texel state
    // without locks and the result does not depend on the thread count.
    template <class Visit>
    void for_each_valid_sample(int n, const EvalOptions& eval, std::size_t budget, Visit&& visit) {
        const std::size_t texels = m_.layers[n].texel_count();
        std::size_t drawn = 0;
        while (drawn < budget) {
            const SampleStream::Block& block =
                stream_.next(std::min(options_.block, budget - drawn));
            const std::size_t image_size = pixels_ * 3;
            const ContextBuilder::BlockOffsets offsets =
                ContextBuilder(m_, source_, n, eval, options_.lookup).block_offsets(block.geometry);
            parallel_for(texels, options_.threads, 64, [&](std::size_t b, std::size_t e) {
                ContextBuilder ctx(m_, source_, n, eval, options_.lookup);
                LayerContext c;
                for (std::size_t t = b; t < e; ++t) {
                    const glm::ivec2 q = ctx.texel_position(t);
                    for (std::size_t s = 0; s < block.ids.size(); ++s) {
                        if (!ctx.may_see(offsets, q, s)) continue;
                        const RayGeometry& g = block.geometry[s];
                        if (ctx.build(t, block.ids[s], g, block.pixels.data() + s * image_size,
                                      true, options_.min_visibility, c))
                            visit(t, c, g);
                    }
                }
            });
            drawn += block.ids.size();
            advance(double(block.ids.size()));
        }
    }

    // ---- The material-wide constants of the reading, over whole samples ---------------------
    // Every valid, unmasked pixel of `attenuation_samples` samples counts, shadows on.
    // Phase weight: Ll_n = (1 - w) S_n + w P_n for every layer and no transmittance depends on
    // w, so the model's render is Lo(w) = Lo(0) + w (Lo(1) - Lo(0)) and the best w is
    // sum (Lo(1) - Lo(0)) (measured - Lo(0)) / sum (Lo(1) - Lo(0))^2, clamped to [0, 1].
    // Slope variance and shadow correlation: the render is not linear in them, so the squared
    // error (at the current w: one render a sample) is compared on grids over the first
    // kSearchSamples samples of the block: the slope variance first (refined by a parabola
    // through the best grid point and its neighbours, kept only where it does better), then
    // the correlation at that slope variance. w is then solved over the whole block. Fixed
    // constants keep their values. The search is coordinate descent across the sweeps: each
    // starts from the constants the previous one chose.
    static constexpr std::size_t kSearchSamples = 64;
    struct ViewConstants {
        float phase_weight;
        float slope_variance;
        float shadow_correlation;
    };
    ViewConstants solve_view_constants() {
        const SampleStream::Block& block = stream_.next(options_.attenuation_samples);
        const EvalOptions eval = eval_options(options_, true);
        const ViewConstants keep{m_.phase_weight, m_.slope_variance, m_.shadow_correlation};
        const bool fit_w = options_.fit_phase_weight;
        const ParallelFor parallel = parallel_over(options_.threads);
        struct Trial {
            ViewConstants at;
            double error = 0.0;
        };
        // The squared error over the block's first `count` samples at slope variance s and
        // correlation r, with the best w (solve_w) or the current one.
        auto trial = [&](float s, float r, std::size_t count, bool solve_w) {
            m_.slope_variance = s;
            m_.shadow_correlation = r;
            double r0r0 = 0.0, dr0 = 0.0, dd = 0.0;  // r0 = measured - Lo(0), d = Lo(1) - Lo(0)
            ValidityMask valid0, valid1;
            RgbImage lo1;
            for (std::size_t k = 0; k < count; ++k) {
                const DirectionPair& dirs = block.geometry[k].dirs;
                m_.phase_weight = solve_w ? 0.f : keep.phase_weight;
                const RgbImage lo0 = render_rectified(m_, dirs, eval, parallel, &valid0);
                if (solve_w) {
                    m_.phase_weight = 1.f;
                    lo1 = render_rectified(m_, dirs, eval, parallel, &valid1);
                }
                const float* measured = block.pixels.data() + k * pixels_ * 3;
                const ValidityMask* mask =
                    source_.masks.empty() ? nullptr : &source_.masks[block.ids[k]];
                for (std::size_t i = 0; i < pixels_; ++i) {
                    if (!valid0[i] || (solve_w && !valid1[i]) || (mask && !(*mask)[i]))
                        continue;
                    for (int c = 0; c < 3; ++c) {
                        const double e = double(measured[i * 3 + c]) - lo0.rgb[i * 3 + c];
                        const double d =
                            solve_w ? double(lo1.rgb[i * 3 + c]) - lo0.rgb[i * 3 + c] : 0.0;
                        r0r0 += e * e;
                        dr0 += d * e;
                        dd += d * d;
                    }
                }
            }
            Trial t;
            t.at = {keep.phase_weight, s, r};
            if (solve_w) {
                const double w = dd > 0.0 ? dr0 / dd : double(keep.phase_weight);
                t.at.phase_weight = static_cast<float>(
                    std::clamp(std::isfinite(w) ? w : double(keep.phase_weight), 0.0, 1.0));
            }
            const double w = t.at.phase_weight;
            t.error = r0r0 - 2.0 * w * dr0 + w * w * dd;
            return t;
        };
        const std::size_t all = block.ids.size();
        Trial best;
        if (!options_.fit_slope_variance && !options_.fit_shadow_correlation) {
            best = trial(keep.slope_variance, keep.shadow_correlation, all, fit_w);
        } else {
            // The error is flat near its minimum (slope variance 0.1 or 0.2 changes the weave
            // preset's grazing views by 0.03 dB): a sixth of the samples place it well.
            const std::size_t search = std::min(all, kSearchSamples);
            const float r = keep.shadow_correlation;
            if (!options_.fit_slope_variance) {
                best = trial(keep.slope_variance, r, search, false);
            } else {
                // Geometric steps: the error changes with s on the scale of s itself.
                constexpr std::array<float, 5> grid{0.f, 0.04f, 0.08f, 0.16f,
                                                    kMaxFittedSlopeVariance};
                std::array<Trial, grid.size()> trials;
                std::size_t at = 0;
                for (std::size_t g = 0; g < grid.size(); ++g) {
                    trials[g] = trial(grid[g], r, search, false);
                    if (trials[g].error < trials[at].error) at = g;
                }
                best = trials[at];
                if (at > 0 && at + 1 < grid.size()) {
                    // Vertex of the parabola through the three points (unequal spacing).
                    const Trial &a = trials[at - 1], &b = trials[at], &c = trials[at + 1];
                    const double ba = double(b.at.slope_variance) - a.at.slope_variance;
                    const double bc = double(b.at.slope_variance) - c.at.slope_variance;
                    const double fa = b.error - a.error, fc = b.error - c.error;
                    const double den = ba * fc - bc * fa;
                    if (den != 0.0) {
                        const double v =
                            double(b.at.slope_variance) - 0.5 * (ba * ba * fc - bc * bc * fa) / den;
                        if (v > a.at.slope_variance && v < c.at.slope_variance) {
                            const Trial refined =
                                trial(static_cast<float>(v), r, search, false);
                            if (refined.error < best.error) best = refined;
                        }
                    }
                }
            }
            if (options_.fit_shadow_correlation) {
                // Lengths in texels: 0 (independent lookups, the paper's model) and up to a few
                // layer spacings of the captures' fibres and threads.
                for (const float length : kFittedShadowCorrelations) {
                    if (length == best.at.shadow_correlation) continue;
                    const Trial t = trial(best.at.slope_variance, length, search, false);
                    if (t.error < best.error) best = t;
                }
            }
            if (fit_w) best = trial(best.at.slope_variance, best.at.shadow_correlation, all, true);
        }
        m_.phase_weight = keep.phase_weight;
        m_.slope_variance = keep.slope_variance;
        m_.shadow_correlation = keep.shadow_correlation;
        advance(double(block.ids.size()));
        return best.at;
    }

    // ---- Eq. 13: a_n from min over (alpha1, alpha2) of sum [alpha1 Ll + alpha2 Lo_n+1 - Lo_n]^2
    double solve_attenuation(int n, bool shadows) {
        if (m_.transmittance == Transmittance::Slab) return solve_attenuation_slab(n, shadows);
        Layer& layer = m_.layers[n];
        const std::size_t texels = layer.texel_count();
        // Per texel normal equations of the 2-unknown problem (in observed units, i.e. every
        // term multiplied by the visibility T). Where the lookup spans several texels, the
        // neighbours' current attenuation makes up the rest of a at the lookup.
        std::vector<std::array<double, 5>> normal(texels, {0, 0, 0, 0, 0});
        const EvalOptions eval = eval_options(options_, shadows);
        const auto a_now = layer.plane(Channel::A);
        for_each_valid_sample(n, eval, options_.attenuation_samples,
                              [&](std::size_t t, const LayerContext& c, const RayGeometry& g) {
            auto& ne = normal[t];
            const glm::vec3 ll = layer_reflected(m_, c.at_lookup, g, c.light);
            const double rest = double(c.at_lookup.a) - double(c.own_weight) * a_now[t];
            for (int ch = 0; ch < 3; ++ch) {
                const double u = double(c.visibility) * ll[ch];
                const double v = double(c.visibility) * c.own_weight * c.below[ch];
                const double y = double(c.measured[ch]) - c.above[ch] -
                                 double(c.visibility) * rest * c.below[ch];
                ne[0] += u * u;
                ne[1] += u * v;
                ne[2] += v * v;
                ne[3] += u * y;
                ne[4] += v * y;
            }
        });
        std::vector<float> solved(texels);
        double sum = 0.0;
        for (std::size_t t = 0; t < texels; ++t) {
            const auto& ne = normal[t];
            // Flat, featureless texels make Ll and Lo_n+1 (nearly) collinear and a_n ambiguous
            // (the paper's Sec. 4.3): a small ridge pulls (alpha1, alpha2) towards (1, a_now),
            // i.e. keeps the current estimate, whenever the data cannot tell them apart.
            const double ridge = 1e-3 * (ne[0] + ne[2]) + 1e-12;
            const double a11 = ne[0] + ridge, a12 = ne[1], a22 = ne[2] + ridge;
            const double b1 = ne[3] + ridge * 1.0, b2 = ne[4] + ridge * a_now[t];
            const double det = a11 * a22 - a12 * a12;
            double alpha2 = det > 0.0 ? (a11 * b2 - a12 * b1) / det : a_now[t];
            if (!std::isfinite(alpha2)) alpha2 = a_now[t];
            solved[t] = static_cast<float>(std::clamp(alpha2, 0.0, 1.0));
            sum += solved[t];
        }
        std::copy(solved.begin(), solved.end(), a_now.begin());
        return sum / double(std::max<std::size_t>(texels, 1));
    }

    // ---- Eq. 13 for a slab: the layer's share of the residual is alpha1 Ll + a^s Lo_n+1 with
    // s = 1/cos theta_o varying per sample, so the problem is nonlinear in a. For fixed a the
    // best alpha1 is closed form, so the reduced objective J(a) is evaluated on a grid of
    // candidate a, all accumulated in one pass over the samples (the same samples the discrete
    // Eq. 13 uses), and the minimum refined by a parabola through its neighbours.
    double solve_attenuation_slab(int n, bool shadows) {
        constexpr int K = kSlabGrid;
        Layer& layer = m_.layers[n];
        const std::size_t texels = layer.texel_count();
        // Per texel: uu, vv (the ridge's scale), then for every candidate k:
        // sum u r_k and sum r_k^2, with r_k = y - a_k^s v, u = T Ll, v = T Lo_n+1.
        constexpr int stride = 3 + 2 * K;
        std::vector<double> acc(texels * stride, 0.0);
        const EvalOptions eval = eval_options(options_, shadows);
        const auto a_now = layer.plane(Channel::A);
        for_each_valid_sample(n, eval, options_.attenuation_samples,
                              [&](std::size_t t, const LayerContext& c, const RayGeometry& g) {
            double* e = acc.data() + t * stride;
            const glm::vec3 ll = layer_reflected(m_, c.at_lookup, g, c.light);
            const double rest = double(c.at_lookup.a) - double(c.own_weight) * a_now[t];
            double uu = 0, uv = 0, vv = 0, uy = 0, vy = 0, yy = 0;
            for (int ch = 0; ch < 3; ++ch) {
                const double u = double(c.visibility) * ll[ch];
                const double v = double(c.visibility) * c.below[ch];
                const double y = double(c.measured[ch]) - c.above[ch];
                uu += u * u;
                uv += u * v;
                vv += v * v;
                uy += u * y;
                vy += v * y;
                yy += y * y;
            }
            e[0] += uu;
            e[1] += vv * double(c.own_weight) * double(c.own_weight);
            e[2] += yy;
            for (int k = 0; k < K; ++k) {
                const double a = rest + double(c.own_weight) * (double(k) / double(K - 1));
                const double pw = slab_transmittance(float(std::max(a, 0.0)), g.view_exponent);
                e[3 + 2 * k] += uy - pw * uv;
                e[4 + 2 * k] += pw * (pw * vv - 2.0 * vy);
            }
        });
        std::vector<float> solved(texels);
        double sum = 0.0;
        for (std::size_t t = 0; t < texels; ++t) {
            const double* e = acc.data() + t * stride;
            if (!(e[0] > 0.0)) {
                solved[t] = a_now[t];
                sum += solved[t];
                continue;
            }
            // The same ridge as the discrete Eq. 13: towards alpha1 = 1 and the current a.
            const double ridge = 1e-3 * (e[0] + e[1]) + 1e-12;
            std::array<double, K> j{};
            int best = 0;
            for (int k = 0; k < K; ++k) {
                const double sur = e[3 + 2 * k] + ridge;
                const double a = double(k) / double(K - 1);
                j[k] = e[2] + e[4 + 2 * k] + ridge - sur * sur / (e[0] + ridge) +
                       ridge * (a - a_now[t]) * (a - a_now[t]);
                if (j[k] < j[best]) best = k;
            }
            double a = double(best) / double(K - 1);
            if (best > 0 && best < K - 1) {
                const double curv = j[best - 1] - 2.0 * j[best] + j[best + 1];
                if (curv > 0.0)
                    a += std::clamp(0.5 * (j[best - 1] - j[best + 1]) / curv, -0.5, 0.5) /
                         double(K - 1);
            }
            if (!std::isfinite(a)) a = a_now[t];
            solved[t] = static_cast<float>(std::clamp(a, 0.0, 1.0));
            sum += solved[t];
        }
        std::copy(solved.begin(), solved.end(), a_now.begin());
        return sum / double(std::max<std::size_t>(texels, 1));
    }

    // ---- Texels beyond the window that (almost) no training ray met -------------------------
    // A layer's extent is the bounding box of what the training rays reach, so its corners and
    // the texels only the most oblique views meet are seen by few samples or none: their solves
    // stayed at (or near) the prior, or fitted the noise of a handful of samples. Views more
    // oblique than any training view read exactly these texels. Each one is blended with the
    // push-pull average of the well-seen texels around it (texel_fill.hpp), in proportion to
    // the samples behind it: none below FitOptions::min_texel_samples, fully from
    // confident_sample_share of the solve's budget on. The average is the least-error guess
    // for what the data does not determine; copying the nearest seen texel, the earlier rule,
    // showed as streaks and cost 0.4-0.6 dB at grazing views (docs/fitting.md).
    void fill_rarely_seen_texels() {
        for (int n = 0; n < m_.layer_count(); ++n) {
            Layer& layer = m_.layers[n];
            const std::vector<std::uint32_t>& seen = seen_[static_cast<std::size_t>(n)];
            if (seen.size() != layer.texel_count()) continue;
            const TexelRect& e = layer.extent;
            // Confidence grows with the samples behind the texel's last solve: 0 below
            // min_texel_samples, 1 from confident_sample_share of the solve's budget on.
            const double confident = std::max(
                double(options_.min_texel_samples),
                options_.confident_sample_share * double(options_.max_samples));
            std::vector<float> confidence(seen.size());
            std::size_t rare_count = 0, blended = 0;
            for (std::size_t t = 0; t < seen.size(); ++t) {
                const bool rare = seen[t] < options_.min_texel_samples;
                confidence[t] =
                    rare ? 0.f : static_cast<float>(std::min(1.0, double(seen[t]) / confident));
                rare_count += rare;
                blended += confidence[t] < 1.f;
            }
            if (rare_count == seen.size()) {
                note("layer " + std::to_string(n + 1) + ": no texel well seen");
                continue;
            }
            for (auto& plane : layer.planes)
                if (!plane.empty()) push_pull_fill(plane, confidence, e.width, e.height);
            note("layer " + std::to_string(n + 1) + ": holds " + std::to_string(e.width) + "x" +
                 std::to_string(e.height) + " texels from (" + std::to_string(e.x) + ", " +
                 std::to_string(e.y) + "); " + std::to_string(rare_count) +
                 " seen by fewer than " + std::to_string(options_.min_texel_samples) +
                 " samples take the average of their surroundings, " +
                 std::to_string(blended - rare_count) + " seen by fewer than " +
                 std::to_string(static_cast<long>(confident)) + " are blended with it");
        }
    }

    // ---- Eq. 14: Ld_n from the shadowed samples (Li_n < Li) only ----------------------------
    void solve_diffuse_radiance(int n) {
        Layer& layer = m_.layers[n];
        const std::size_t texels = layer.texel_count();
        std::vector<std::array<double, 2>> normal(texels, {0, 0});
        const EvalOptions eval = eval_options(options_, true);
        constexpr float kShadowed = 1.f - 1e-4f;  // Li_n below this counts as shadowed
        const auto ld_now = layer.plane(Channel::Ld);
        for_each_valid_sample(n, eval, options_.attenuation_samples,
                              [&](std::size_t t, const LayerContext& c, const RayGeometry& g) {
            if (!(c.light < kShadowed)) return;
            auto& ne = normal[t];
            // f N.wi, from the runtime's model with unit light and no Ld.
            TexelParams p = c.at_lookup;
            const double ld_rest = double(p.ld) - double(c.own_weight) * ld_now[t];
            p.ld = 0.f;
            const float a_view = view_attenuation(m_, g, c.at_lookup.a);
            const glm::vec3 fcos = layer_reflected(m_, p, g, 1.f);
            for (int ch = 0; ch < 3; ++ch) {
                const double u = double(c.visibility) * c.own_weight * fcos[ch];
                const double y = double(c.measured[ch]) - c.above[ch] -
                                 double(c.visibility) *
                                     (fcos[ch] * (c.light + ld_rest) + a_view * c.below[ch]);
                ne[0] += u * u;
                ne[1] += u * y;
            }
        });
        std::vector<float> solved(texels);
        for (std::size_t t = 0; t < texels; ++t) {
            const double uu = normal[t][0], uy = normal[t][1];
            const double v = uu > 1e-12 ? uy / uu : 0.0;
            solved[t] = static_cast<float>(std::clamp(std::isfinite(v) ? v : 0.0, 0.0, 1.0));
        }
        std::copy(solved.begin(), solved.end(), ld_now.begin());
    }

    const btf::SampleSource& source_;
    FitOptions options_;
    Progress* progress_;
    SampleStream stream_;
    Material m_;
    std::size_t pixels_ = 0;  // of one measured image (the window)
    std::size_t updates_ = 0;
    std::vector<std::vector<std::uint32_t>> seen_;  // per layer: samples of its last solve
    double planned_ = 1.0;
    int sweep_ = 0;
    double done_ = 0.0;
};

// The refinement's batch error for its note: sRGB errors as the PSNR they amount to (before the
// 8-bit rounding and the clamp of an evaluation), linear ones as an RMSE.
std::string refine_error_text(RefineLoss loss, double mse) {
    char buf[64];
    if (loss == RefineLoss::Srgb)
        std::snprintf(buf, sizeof buf, "%.2f dB", mse > 0.0 ? -10.0 * std::log10(mse) : 99.0);
    else
        std::snprintf(buf, sizeof buf, "RMSE %.5f", std::sqrt(mse));
    return buf;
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
    if (o.max_samples == 0 || o.block == 0 || o.sweeps < 0)
        throw InputError("fit options", "max_samples and block must be positive, sweeps >= 0");
    if (!(o.lambda_initial > 0.0 && o.lambda_initial <= 1.0))
        throw InputError("fit options", "lambda_initial must be in (0, 1]");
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
        std::max<std::size_t>(1, static_cast<std::size_t>(kRefinePasses * double(training)));
    RefineOptions ro;
    ro.batch = std::max<std::size_t>(
        1, std::min((kRefineBatchRays + pixels / 2) / std::max<std::size_t>(pixels, 1),
                    affordable / std::max<std::size_t>(steps, 1)));
    ro.images = std::min(steps * ro.batch, affordable);
    ro.theta_cap_deg = o.theta_cap_deg;
    ro.threads = o.threads;
    ro.seed = o.seed;
    ro.refine_phase_weight = o.fit_phase_weight;
    ro.refine_slope_variance = o.fit_slope_variance;
    ro.refine_shadow_correlation = o.fit_shadow_correlation;
    return ro;
}

FitResult fit_material(const btf::SampleSource& source, std::span<const std::size_t> train,
                       const FitOptions& options, Progress* progress) {
    check_options(source, options);
    const std::vector<std::size_t> ids =
        usable_training_samples(source, train, options.theta_cap_deg);
    if (ids.empty()) throw InputError(source.name, "no usable samples to fit");
    FitOptions o = options;
    if (o.heights.size() == 1 && o.sweeps > 2) {
        // One layer has nothing to sweep against: two longer solves (the second restarting
        // from the first's estimate with a fresh curvature) do the work of the sweeps.
        o.max_samples *= 2;
        o.sweeps = 2;
    }
    // Two solves of twice the length already end with lambda near 1 (0.9975), so a faster
    // last approach gains nothing here (measured on pebbles) and would only keep the first,
    // badly linearised steps of a Lafortune lobe (one layer on model data: 54 -> 44 dB).
    if (o.heights.size() == 1) o.final_lambda_time = o.lambda_time;
    if (o.heights.size() == 1) o.shadowed_refit = false;  // nothing above it casts shadows
    if (o.extents.empty() && !source.tileable && o.extend_beyond_window && !o.initial) {
        std::vector<DirectionPair> dirs;
        dirs.reserve(ids.size());
        for (std::size_t k : ids) dirs.push_back(source.directions[k]);
        o.extents = layer_extents(source.width, source.height, dirs, o.heights, o.theta_cap_deg,
                                  kExtentGuardTexels);
    }
    Fitter fitter(source, ids, o, progress);
    FitResult result = fitter.run();
    if (o.refine_steps > 0) {
        const RefineOptions ro = refine_options(o, source.width, source.height, ids.size());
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
