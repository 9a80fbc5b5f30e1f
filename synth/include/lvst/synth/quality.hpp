#pragma once
// Quality measures of synthesized materials, on the synthesis features (per-layer a and Kd).
#include <cstddef>

#include <lvst/runtime/material.hpp>

namespace lvst::synth {

struct PatchEnergyOptions {
    int radius = 2;            // neighbourhoods are (2 radius + 1)^2 texels
    int max_queries = 4096;    // output neighbourhoods evaluated (a fixed random subset beyond this)
    float attenuation_weight = 1.f;
    int threads = 0;
};

// Patch energy (Kwatra et al. 2005 texture optimisation): the mean, over output neighbourhoods,
// of the distance to the nearest exemplar neighbourhood, as an RMS per texel and feature, in
// the units of a and Kd. 0 when every output neighbourhood occurs in the exemplar. Exact
// nearest neighbours. Neighbourhoods wrap where the material tiles and otherwise stay inside.
double patch_energy(const Material& exemplar, const Material& output,
                    const PatchEnergyOptions& options = {});

// The distribution behind patch_energy(): the mean hides whether the error is spread thinly or
// sits in a few harsh seams (randomly placed patches copy most neighbourhoods verbatim and put
// all their error on the patch borders), so the tail is reported too.
struct PatchEnergy {
    double mean = 0.0;
    double p90 = 0.0;    // 90th percentile of the per-neighbourhood distances
    double p99 = 0.0;
    double max = 0.0;
    std::size_t neighbourhoods = 0;
};
PatchEnergy patch_energy_summary(const Material& exemplar, const Material& output,
                                 const PatchEnergyOptions& options = {});

}  // namespace lvst::synth
