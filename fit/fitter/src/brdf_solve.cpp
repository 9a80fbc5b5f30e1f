// Eq. 11-12: a layer's BRDF and normal, and with them its attenuation once Eq. 13 has placed it,
// by the incremental Gauss-Newton / EKF over the sample stream (fitter_state.hpp).
//
// The incremental Gauss-Newton method is that of D. Bertsekas, Incremental least squares
// methods and the extended Kalman filter, SIAM J. Optim. 1996.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include <lvst/fit/fit_gradient.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "ekf_step.hpp"
#include "fitter_state.hpp"

namespace lvst::fit::detail {

namespace {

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
        const double curvature = options.tuning.coupled_curvature ? 1.0 / std::sqrt(double(wq)) : 1.0;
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
        st.quiet[t] = largest < options.tuning.tolerance ? static_cast<std::uint16_t>(st.quiet[t] + 1)
                                                  : std::uint16_t{0};
        if (st.count[t] >= options.min_samples && st.quiet[t] >= options.tuning.patience) {
            st.converged[t] = 1;
            return SampleOutcome::Converged;
        }
        return SampleOutcome::Added;
    }
};


// The grey start of a layer that took no part yet (it was black while it did not): Kd 0.5 and,
// for a Lafortune layer, a lobe towards the mirror direction (off while the first sweep solves
// Kd and N alone, SolverTuning::lafortune_diffuse_first).
void start_grey(Layer& layer, BrdfModel model, bool lafortune_diffuse_first) {
    for (std::size_t t = 0; t < layer.texel_count(); ++t) {
        TexelParams p = texel_params(layer, model, t);
        p.kd = glm::vec3{0.5f};
        if (model == BrdfModel::Lafortune) {
            p.ks = glm::vec3{lafortune_diffuse_first ? 0.f : 0.1f};
            p.cx = -1.f;
            p.cy = -1.f;
            p.cz = 1.f;
            p.k = 8.f;
        }
        set_texel_params(layer, model, t, p);
    }
}

// The solver's state at the start of a solve: every texel's estimate read from the layer's
// planes (NB parameters of the BRDF and normal, then a when JointA) and the prior's curvature.
// Every solve starts from the prior's curvature; the estimate itself carries over.
template <int NB, bool JointA>
SolverState start_solver_state(const Layer& layer, BrdfModel model, const ParamScales& scales) {
    constexpr int NP = TexelUpdate<NB, JointA>::NP;
    const std::size_t texels = layer.texel_count();
    SolverState st;
    st.theta.assign(texels * NP, 0.f);
    st.inverse.assign(texels * NP * NP, 0.0);
    st.gradient_sum.assign(texels * NP, 0.0);
    st.count.assign(texels, 0);
    st.quiet.assign(texels, 0);
    st.converged.assign(texels, 0);
    for (std::size_t t = 0; t < texels; ++t) {
        const TexelParams p = texel_params(layer, model, t);
        float full[kMaxParamCount] = {};
        pack_params(model, p, full);
        std::copy(full, full + NB, st.theta.data() + t * NP);
        if constexpr (JointA) st.theta[t * NP + NB] = p.a;
        for (int j = 0; j < NB; ++j) st.inverse[t * NP * NP + j * NP + j] = scales.prior[j];
        if constexpr (JointA) st.inverse[t * NP * NP + NB * NP + NB] = kAttenuationPrior;
    }
    return st;
}

// One block of samples over one thread's texels [b, e) of the layer being solved. The layer's
// planes hold the parameters as they were at the start of the block (what neighbours' lookups
// see); each texel's own running estimate is in the solver state. Marks in `touched` the texels
// a sample of the block may have updated, and gives the updates made.
template <int NB, bool JointA>
struct BlockPass {
    const TexelUpdate<NB, JointA>& update;
    const Layer& layer;
    BrdfModel model;
    const SampleStream::Block& block;
    const ContextBuilder::BlockOffsets& offsets;
    std::size_t image_size;  // floats of one measured image
    bool opaque;             // the layer opaque in the residual (nothing below is needed)
    float min_visibility;
    std::vector<std::uint8_t>& touched;

    // Chunks of texels, each sample of the block over the whole chunk in turn: the rays of
    // neighbouring texels for one sample read neighbouring texels of every layer, so the planes
    // stream through the cache once per sample instead of once per texel and sample. Each
    // texel still sees the samples in stream order, so the result is the same as texel by
    // texel.
    std::size_t run(ContextBuilder& ctx, std::size_t b, std::size_t e) const {
        LayerContext c;
        std::array<std::array<float, kMaxParamCount>, 3> jac;
        std::size_t local_updates = 0;
        constexpr std::size_t kChunk = 64;
        std::array<ChunkTexel, kChunk> chunk;
        for (std::size_t c0 = b; c0 < e; c0 += kChunk) {
            const std::size_t c1 = std::min(e, c0 + kChunk);
            for (std::size_t t = c0; t < c1; ++t) start_texel(ctx, t, chunk[t - c0]);
            for (std::size_t s = 0; s < block.ids.size(); ++s) {
                for (std::size_t t = c0; t < c1; ++t) {
                    ChunkTexel& ct = chunk[t - c0];
                    if (!ct.active) continue;
                    if (!ctx.may_see(offsets, ct.q, s)) continue;
                    const RayGeometry& g = block.geometry[s];
                    if (!ctx.build(t, block.ids[s], g, block.pixels.data() + s * image_size,
                                   !opaque, min_visibility, c))
                        continue;
                    const SampleOutcome outcome = update.add_sample(t, ct, c, g, jac);
                    if (outcome == SampleOutcome::Skipped) continue;
                    ++local_updates;
                    // The rest of the block passes a converged texel by.
                    if (outcome == SampleOutcome::Converged) ct.active = false;
                }
            }
        }
        return local_updates;
    }

    // Texel t takes part in the block when it has not converged and a sample of the block may
    // see it; then its position and its parameters at the start of the block.
    void start_texel(const ContextBuilder& ctx, std::size_t t, ChunkTexel& ct) const {
        ct.active = false;
        touched[t] = 0;
        if (update.st.converged[t]) return;
        ct.q = ctx.texel_position(t);
        bool seen = false;
        for (std::size_t s = 0; s < block.ids.size() && !seen; ++s)
            seen = ctx.may_see(offsets, ct.q, s);
        if (!seen) return;
        touched[t] = 1;
        ct.active = true;
        const TexelParams start_params = texel_params(layer, model, t);
        std::fill(ct.start, ct.start + kMaxParamCount, 0.f);
        pack_params(model, start_params, ct.start);
        ct.start_a = start_params.a;
    }
};

// Publishes the block's estimates into the layer's planes (deterministic: every texel wrote only
// its own). A texel no sample of the block saw kept its estimate: nothing to publish.
template <int NB, bool JointA>
void publish_estimates(Layer& layer, BrdfModel model, const SolverState& st,
                       const std::vector<std::uint8_t>& touched, int threads) {
    constexpr int NP = TexelUpdate<NB, JointA>::NP;
    parallel_for(layer.texel_count(), threads, 1024, [&](std::size_t b, std::size_t e) {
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
}

}  // namespace

SolveStats Fitter::solve_brdf(const FitStep& step) {
    if (options_.brdf == BrdfModel::Lafortune && !step.diffuse_only)
        return step.joint ? solve_brdf_impl<kLafortuneParamCount, true>(step)
                          : solve_brdf_impl<kLafortuneParamCount, false>(step);
    return step.joint ? solve_brdf_impl<kDiffuseParamCount, true>(step)
                      : solve_brdf_impl<kDiffuseParamCount, false>(step);
}

// NB may be a prefix of the model's vector (Kd and N only): the rest stays as it is.
template <int NB, bool JointA>
SolveStats Fitter::solve_brdf_impl(const FitStep& solve) {
    const int n = solve.layer;
    const BrdfModel model = options_.brdf;
    const SolverTuning& tuning = options_.tuning;
    Layer& layer = m_.layers[n];
    const std::size_t texels = layer.texel_count();
    if (solve.initialise) start_grey(layer, model, tuning.lafortune_diffuse_first);
    const ParamScales scales = param_scales();
    SolverState st = start_solver_state<NB, JointA>(layer, model, scales);
    std::vector<std::uint8_t> touched(texels, 0);  // seen by a sample of the current block

    const EvalOptions eval = eval_options(options_, solve.shadowed);
    const bool slab = m_.transmittance == Transmittance::Slab;
    const double l0 = tuning.lambda_initial;
    const double tau =
        sweep_ == options_.sweeps - 1 ? tuning.final_lambda_time : tuning.lambda_time;
    const std::uint32_t every = static_cast<std::uint32_t>(std::max(1, tuning.step_every));
    const TexelUpdate<NB, JointA> update{m_,  options_, model, solve.opaque, slab,
                                         l0,  tau,      every, scales,       st};
    SolveStats stats;
    stats.texels = texels;
    std::atomic<std::size_t> updates{0};
    const std::size_t budget = options_.max_samples;
    stats.drawn = stream_blocks(n, eval, budget, [&](const SampleStream::Block& block,
                                                     const ContextBuilder::BlockOffsets& offsets) {
        const BlockPass<NB, JointA> pass{update,       layer,  model,
                                         block,        offsets, pixels_ * 3,
                                         solve.opaque, tuning.min_visibility, touched};
        parallel_for(texels, options_.threads, 64, [&](std::size_t b, std::size_t e) {
            ContextBuilder ctx(m_, source_, n, eval);
            updates += pass.run(ctx, b, e);
        });
        publish_estimates<NB, JointA>(layer, model, st, touched, options_.threads);
        stats.converged = static_cast<std::size_t>(
            std::count(st.converged.begin(), st.converged.end(), std::uint8_t{1}));
        seen_[static_cast<std::size_t>(n)] = st.count;
        return stats.converged != texels;
    });
    advance(double(budget - std::min(budget, stats.drawn)));
    stats.updates = updates.load();
    updates_ += stats.updates;
    return stats;
}

}  // namespace lvst::fit::detail
