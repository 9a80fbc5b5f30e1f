#pragma once
// The tuning of the synthesis: how wide the search looks and how the choice among near-best
// candidates is made. No caller sets these; they are what the tests and the benchmark were
// measured with (docs/synthesis.md, What it does).
#include <cstddef>

namespace lvst::synth::detail {

struct SynthTuning {
    // AttenuationKd: weight of a against Kd in the features.
    float attenuation_weight = 1.f;
    // FLANN neighbours re-ranked by the exact overlap error (twice as many are asked for, so
    // that enough remain after the verbatim continuations are skipped).
    int candidates = 24;
    // PCA dimensions of the overlap descriptors the k-d tree indexes.
    int descriptor_dims = 16;
    // Best of the shortlist by overlap error whose boundary cuts are compared.
    int cut_candidates = 8;
    // Choose uniformly among the candidates whose cut costs within (1 + tolerance) x the best,
    // so that repeated structure does not repeat verbatim.
    float tolerance = 0.1f;
    // Torus-closing patches search exhaustively up to this many candidate-texel evaluations
    // (candidate positions x overlap texels) a patch; beyond it, as for a large tileable
    // exemplar, they take FLANN's shortlist widened by closing_widen_exhaustive
    // (docs/synthesis.md, What it does, 5).
    std::size_t exhaustive_work = std::size_t(8) << 20;
    int closing_widen_exhaustive = 16;
    // Torus-closing patches when closing_exhaustive is off: FLANN's shortlist widened this much.
    int closing_widen_flann = 4;
};

}  // namespace lvst::synth::detail
