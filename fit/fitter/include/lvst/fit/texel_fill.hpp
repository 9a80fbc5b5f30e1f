// Filling the texels of a parameter plane that the data does not determine.
//
// A layer beyond the capture window holds texels that only the most oblique training views
// meet, or none; what the fitter left there is its prior, not the material. Rays at views
// more oblique than any training view read exactly those texels, so their content decides
// how a render looks where the capture never looked. The fill is push-pull interpolation
// (Gortler et al., "The Lumigraph", 1996): a pyramid of confidence-weighted averages, pulled
// back down so that each undetermined texel takes the average of the determined texels near
// it, over a neighbourhood that widens with its distance from them. Where nothing is known,
// the expected value is the error-minimising guess: a copy of the nearest texel would add that
// texel's deviation from the mean to the error, and shows as a streak.
#pragma once

#include <span>

namespace lvst::fit {

// Replaces every value of `plane` (width x height, row-major) whose `confidence` is below 1
// by a blend of itself and the push-pull average of its surroundings: confidence 1 keeps the
// texel, 0 replaces it. Confidences are clamped to [0, 1]; a plane with no confident texel at
// all is left unchanged. Deterministic, O(texels).
void push_pull_fill(std::span<float> plane, std::span<const float> confidence, int width,
                    int height);

}  // namespace lvst::fit
