#pragma once
// Quality measures of synthesized materials, on the synthesis features (per-layer a and Kd).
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

}  // namespace lvst::synth
