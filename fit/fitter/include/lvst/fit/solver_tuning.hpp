#pragma once
// The fitter's own tuning: the constants of its solvers and the research switches of its
// schedule, at the values the fitter was measured with (docs/fitting.md, The algorithm; Where
// this departs from the paper). A caller chooses what to fit (FitOptions); these say how the
// fitter gets there. Tests reach them through FitOptions::tuning, to exercise a switch or to
// make a fit quick; `lvst fit` and the benchmarks leave them as they are.
#include <cstddef>
#include <cstdint>

namespace lvst::fit {

struct SolverTuning {
    // ---- The schedule's switches (fit_schedule.hpp) ----
    // Sweeps from this one (1-based) on fit under shadows; > sweeps gives the paper's
    // unshadowed sweeps.
    int shadowed_from_sweep = 2;
    // Eq. 13 blends the layer's radiance against what the layers below send. The first sweep
    // takes that radiance from a fit with the layer made opaque (the paper's Sec. 4.3). Later
    // sweeps take the current (non-opaque) fit instead, unless this is set: the blend of an
    // opaque refit is biased wherever Lo_n+1 is not in the span of the layer's BRDF, so a
    // correct model would not be a fixed point of the sweep.
    bool opaque_every_sweep = false;
    // After the first sweep, solve a_n inside the EKF together with the BRDF and normal
    // (it is linear in the residual) instead of alternating with Eq. 13: the alternation
    // converges slowly where a layer's radiance and its attenuation trade off.
    bool joint_attenuation = true;
    bool lafortune_diffuse_first = true;  // Lafortune: the first sweep solves Kd and N only
    bool shadowed_refit = true;           // after unshadowed sweeps only: refit every BRDF with
                                          // shadows on before Eq. 14

    // ---- Incremental Gauss-Newton / EKF (Eq. 11-12) ----
    int step_every = 8;            // M: parameter update every M valid samples
    double lambda_initial = 0.95;  // forgetting factor at the start of each solve, in (0, 1]...
    // ...approaching 1 as 1 - (1 - l0) exp(-m / lambda_time), m the texel's samples so far, in
    // samples (> 0): larger forgets more of each solve's start. Why 64 (against 256 and 32):
    // docs/fitting.md, The algorithm.
    double lambda_time = 64.0;
    // The last sweep's lambda_time (> 0): shorter, so that the last sweep, which starts close
    // to its solution, ends as a nearly plain least squares over all its samples instead of
    // fitting the last ~100 of the stream (docs/fitting.md, The algorithm).
    double final_lambda_time = 32.0;
    double tolerance = 2e-4;  // converged: every step below this (parameter units)...
    int patience = 12;        // ...for this many consecutive steps
    // Curvature of the whole bilinear lookup rather than of the texel's share of it, so that
    // neighbours correcting the same residual at once add up to one correction (brdf_solve.cpp).
    bool coupled_curvature = true;
    float min_visibility = 0.05f;  // samples with T_n below this get no weight (never divided by)

    // ---- The sample stream ----
    std::size_t attenuation_samples = 384;  // samples for Eq. 13, Eq. 14 and the view constants
    std::size_t block = 32;                 // samples decoded per block of the stream

    // ---- Texels beyond the window that few samples saw ----
    // Texels whose last solve saw fewer than min_texel_samples samples (the corners of the
    // bounding box, what only the most oblique views meet) take the push-pull average of the
    // well-seen texels around them; texels seen by fewer than confident_sample_share x
    // FitOptions::max_samples are blended with that average in proportion to their samples
    // (a third: docs/fitting.md, Evaluation and baselines, Texels the data does not
    // determine).
    std::uint32_t min_texel_samples = 8;
    double confident_sample_share = 1.0 / 3.0;  // in [0, 1]; 0: only the rare texels change
};

}  // namespace lvst::fit
