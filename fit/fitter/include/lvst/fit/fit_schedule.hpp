#pragma once
// The order of the fitter's solves (docs/model.md, Fitting) as data. The fitter executes these
// steps one by one, and its progress total is the sum of the samples they draw, so the plan the
// user is shown and the work done are the same list.
//
// A fit is `sweeps` sweeps over the stack, bottom layer first. In a sweep the bottom layer
// (opaque by definition) has one BRDF solve. Every upper layer in the first sweep of a fit from
// scratch is solved three times: its BRDF with the layer opaque in the residual, its attenuation
// against what the layers below send (Eq. 13), its BRDF again with that attenuation. Later sweeps
// solve the attenuation inside the EKF with the BRDF (SolverTuning::joint_attenuation), or repeat
// Eq. 13 against the current radiance (or, with opaque_every_sweep, the opaque refit). A fitted
// phase weight, slope variance or shadow correlation follows every sweep. After the sweeps: an
// unshadowed fit is refitted under shadows (shadowed_refit), Ld is solved top down (Eq. 14), and a
// capture window's texels that no view determined are filled. The joint refinement of every
// layer (joint_refine.hpp, FitOptions::refine_steps) follows the plan, with progress of its own.
#include <cstddef>
#include <vector>

#include <lvst/fit/fitter.hpp>

namespace lvst::fit {

enum class FitStepKind {
    Brdf,         // Eq. 11-12: the layer's BRDF and normal by the EKF over the sample stream
    Attenuation,  // Eq. 13: the layer's attenuation, blending its radiance with the layers below's
    ViewConstants,    // the material's phase weight, slope variance and shadow correlation,
                      // over whole renders
    DiffuseRadiance,  // Eq. 14: the layer's Ld
    FillTexels,       // texels no view determined take their surroundings (capture windows only)
};

struct FitStep {
    FitStepKind kind = FitStepKind::Brdf;
    int sweep = 0;              // 0 .. sweeps - 1; `sweeps` for the steps after the last sweep
    int layer = -1;             // 0 = the top layer; -1 for the material-wide steps
    bool shadowed = false;      // the samples are modelled under the shadows of the layers above
    bool initialise = false;    // Brdf: start from the prior, not from the current estimate
    bool opaque = false;        // Brdf: the layer is opaque in the residual (before Eq. 13)
    bool joint = false;         // Brdf: the attenuation joins the EKF's vector
    bool diffuse_only = false;  // Brdf: only Kd and N are solved (a Lafortune lobe stays)
    std::size_t samples = 0;    // samples the step draws from the stream
};

// The steps of a fit of `layers` layers with `options`, in the order they run. A fit that
// starts from FitOptions::initial skips the first sweep's opaque solves and Eq. 13.
std::vector<FitStep> plan_fit(const FitOptions& options, int layers);

// The samples the steps draw: the fit's progress total.
double planned_samples(const std::vector<FitStep>& steps);

}  // namespace lvst::fit
