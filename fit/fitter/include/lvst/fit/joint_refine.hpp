#pragma once
// Joint refinement: every parameter of every layer fitted at once against whole training images
// (docs/fitting.md, Joint refinement). The paper's per-layer solves fit one layer with the others
// fixed, sweep after sweep: block coordinate descent over parameters that every ray couples
// across the layers, which stalls far from the optimum of the model. The refinement starts from
// that fit and descends on the squared error of whole rendered samples, with the exact gradient
// of the model's one evaluation (ray_gradient.hpp), by Adam over random batches of images with a
// decaying step.
//
// The error is measured on sRGB values by default (the scale the toolkit's PSNR and a viewer's
// eye work on: dark texels count as much as bright ones), on linear values on request. The
// material-wide constants of the reading (phase weight, slope variance, shadow correlation)
// are refined with the texels unless told otherwise: a fit's search puts them on a coarse grid,
// and a constant off by a grid step holds every texel away from the optimum. So are the layers'
// heights, unless told otherwise; the extents stay as they are, the bottom layer opaque.
//
// Deterministic for a seed, and independent of the thread count: every batch is split into the
// same fixed chunks, each summed in order into its own buffer, and the buffers are added in
// chunk order.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include <lvst/btf/sample_source.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::fit {

enum class RefineLoss {
    Srgb,    // squared difference of sRGB-encoded values (linear above 1)
    Linear,  // squared difference of linear values
};

struct RefineOptions {
    // Images drawn in all, in batches of `batch` (the budget: the work is proportional to it).
    // 0 leaves the material as it is.
    std::size_t images = 0;
    std::size_t batch = 16;
    // Adam's step size in parameter units, decaying geometrically from `step` to `final_step`
    // over the budget.
    float step = 0.06f;
    float final_step = 0.003f;
    RefineLoss loss = RefineLoss::Srgb;
    // Which constants of the reading are refined: the phase weight in [0, 1], the slope
    // variance in [0, kMaxFittedSlopeVariance], the shadow correlation length in
    // [0, 4 x the largest length a fit searches] where it is not 0. Lengths shrinking to 0
    // become the paper's independent lookups (only lookups closer than the length are
    // correlated), where the derivative is 0: a length of 0 stays 0.
    bool refine_phase_weight = true;
    bool refine_slope_variance = true;
    bool refine_shadow_correlation = true;
    // The layers' heights: each moves with the lookups it places (within 2 texels of the
    // fit's, the order kept), so that a height range estimated a fraction of a texel off does
    // not hold every texel away from the optimum. A layer on the reference plane (h = 0, where
    // the images are rectified) stays there; the extents stay as they are.
    bool refine_heights = true;
    float theta_cap_deg = 85.f;  // the parallax cap of the fit (docs/model.md, Parallax)
    int threads = 0;             // <= 0: all hardware threads
    std::uint64_t seed = 1;      // order of the images
    // Called after every batch with the images drawn so far and the batch's mean squared error
    // (in the loss's units) before its step: the refinement's error against its work.
    std::function<void(std::size_t images, double batch_error)> on_batch;
};

struct RefineResult {
    std::size_t batches = 0;
    double first_error = 0.0;  // mean squared error of the first and last few batches
    double last_error = 0.0;
    double seconds = 0.0;
};

// Refines `m` (fitted to `source`) on the samples listed in `train` (all when empty). Samples
// whose directions lie beyond the parallax cap are left out, as in the fit
// (usable_training_samples()).
RefineResult refine_material(Material& m, const btf::SampleSource& source,
                             std::span<const std::size_t> train, const RefineOptions& options,
                             Progress* progress = nullptr);

}  // namespace lvst::fit
