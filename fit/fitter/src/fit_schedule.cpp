#include <lvst/fit/fit_schedule.hpp>

namespace lvst::fit {

namespace {

FitStep make_step(FitStepKind kind, int sweep, int layer, bool shadowed, std::size_t samples) {
    FitStep s;
    s.kind = kind;
    s.sweep = sweep;
    s.layer = layer;
    s.shadowed = shadowed;
    s.samples = samples;
    return s;
}

}  // namespace

std::vector<FitStep> plan_fit(const FitOptions& o, int layers) {
    std::vector<FitStep> steps;
    const bool warm = o.initial != nullptr;
    const std::size_t solve = o.max_samples;
    const std::size_t blend = o.tuning.attenuation_samples;
    bool shadowed = false;
    for (int sweep = 0; sweep < o.sweeps; ++sweep) {
        // The paper fits without shadows; once a first sweep has placed the attenuation, later
        // sweeps may fit under the shadows it casts (SolverTuning::shadowed_from_sweep).
        shadowed = sweep + 1 >= o.tuning.shadowed_from_sweep;
        const bool first = sweep == 0 && !warm;
        // A Lafortune fit places its layers with the lobe off first: an opaque layer's lobe
        // would otherwise absorb what the layers below send in a sweep that cannot take it back.
        const bool diffuse_only =
            sweep == 0 && o.tuning.lafortune_diffuse_first && o.brdf == BrdfModel::Lafortune && !warm;
        const auto brdf = [&](int n) {
            FitStep s = make_step(FitStepKind::Brdf, sweep, n, shadowed, solve);
            s.diffuse_only = diffuse_only;
            return s;
        };
        for (int n = layers - 1; n >= 0; --n) {
            if (n == layers - 1) {
                FitStep s = brdf(n);
                s.initialise = first;
                steps.push_back(s);
                continue;
            }
            // Eq. 13: first make the layer opaque and fit its radiance (opaque in the residual
            // only: the shadows it casts keep its previous attenuation, or the layers below
            // would go dark and Eq. 13 would have nothing to blend)...
            const bool reopaque = first || o.tuning.opaque_every_sweep;
            const bool joint = !first && o.tuning.joint_attenuation;
            if (reopaque) {
                FitStep s = brdf(n);
                s.initialise = first;
                s.opaque = true;
                steps.push_back(s);
            }
            // ...then blend it against what the layers below send...
            if (!joint)
                steps.push_back(make_step(FitStepKind::Attenuation, sweep, n, shadowed, blend));
            // ...and refit the radiance with a_n fixed, which makes Eq. 13's alpha1 redundant
            // (or, once Eq. 13 has placed a_n, jointly with it).
            FitStep s = brdf(n);
            s.joint = joint;
            steps.push_back(s);
        }
        if (o.reading.fit_phase_weight || o.reading.fit_slope_variance ||
            o.reading.fit_shadow_correlation)
            steps.push_back(make_step(FitStepKind::ViewConstants, sweep, -1, true, blend));
    }
    if (o.tuning.shadowed_refit && !shadowed) {
        for (int n = layers - 1; n >= 0; --n)
            steps.push_back(make_step(FitStepKind::Brdf, o.sweeps, n, true, solve));
    }
    // Eq. 14, top down, so that every layer sees the final Ld of the layers above it.
    for (int n = 1; n < layers; ++n)
        steps.push_back(make_step(FitStepKind::DiffuseRadiance, o.sweeps, n, true, blend));
    // A tile has no texels beyond its views: the fitter skips this step for one (the sample
    // source says whether it tiles, the options do not).
    steps.push_back(make_step(FitStepKind::FillTexels, o.sweeps, -1, false, 0));
    return steps;
}

double planned_samples(const std::vector<FitStep>& steps) {
    double total = 0.0;
    for (const FitStep& s : steps) total += double(s.samples);
    return total;
}

}  // namespace lvst::fit
