// Texels beyond the window that (almost) no training ray met (fitter_state.hpp).
#include <algorithm>
#include <string>
#include <vector>

#include <lvst/fit/texel_fill.hpp>

#include "fitter_state.hpp"

namespace lvst::fit::detail {

// A layer's extent is the bounding box of what the training rays reach, so its corners and
// the texels only the most oblique views meet are seen by few samples or none: their solves
// stayed at (or near) the prior, or fitted the noise of a handful of samples. Views more
// oblique than any training view read exactly these texels. Each one is blended with the
// push-pull average of the well-seen texels around it (texel_fill.hpp), in proportion to
// the samples behind it: none below SolverTuning::min_texel_samples, fully from
// confident_sample_share of the solve's budget on. The average is the least-error guess
// for what the data does not determine; copying the nearest seen texel, the earlier rule,
// showed as streaks (docs/fitting.md, Evaluation and baselines: Texels the data does not
// determine).
void Fitter::fill_rarely_seen_texels() {
    for (int n = 0; n < m_.layer_count(); ++n) {
        Layer& layer = m_.layers[n];
        const std::vector<std::uint32_t>& seen = seen_[static_cast<std::size_t>(n)];
        if (seen.size() != layer.texel_count()) continue;
        const TexelRect& e = layer.extent;
        // Confidence grows with the samples behind the texel's last solve: 0 below
        // min_texel_samples, 1 from confident_sample_share of the solve's budget on.
        const double confident = std::max(
            double(options_.tuning.min_texel_samples),
            options_.tuning.confident_sample_share * double(options_.max_samples));
        std::vector<float> confidence(seen.size());
        std::size_t rare_count = 0, blended = 0;
        for (std::size_t t = 0; t < seen.size(); ++t) {
            const bool rare = seen[t] < options_.tuning.min_texel_samples;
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
             " seen by fewer than " + std::to_string(options_.tuning.min_texel_samples) +
             " samples take the average of their surroundings, " +
             std::to_string(blended - rare_count) + " seen by fewer than " +
             std::to_string(static_cast<long>(confident)) + " are blended with it");
    }
}

}  // namespace lvst::fit::detail
