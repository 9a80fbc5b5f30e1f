#pragma once
// `lvst fit --layers auto` and `--brdf auto`: the model chosen by measurement. Candidate stacks
// are fitted on 90% of the training samples and judged on the rest (at most 256 samples, whole
// images, 8-bit sRGB PSNR); the chosen fit is the result, not refitted (docs/fitting.md,
// Choosing the model).
#include <cstddef>
#include <cstdint>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/height_estimate.hpp>
#include <lvst/fit/layer_plan.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::fit {

struct ModelRequest {
    std::vector<int> layer_counts;        // candidates, ascending
    bool try_lafortune = false;           // --brdf auto: a Lafortune fit at the chosen layer count
    BrdfModel brdf = BrdfModel::Diffuse;  // the BRDF otherwise
    double target_psnr = 0.0;             // > 0: the fewest layers reaching it
    std::size_t max_bytes = 0;            // > 0: the best storing at most this many bytes
    std::uint64_t seed = 1;               // of the 90/10 split
};

struct ModelChoice {
    int layers = 1;
    BrdfModel brdf = BrdfModel::Diffuse;
    LayerPlacement placement;
    FitResult result;
};

// 1 layer, half the estimate's count and the estimate's count (one layer when there is no
// range): they bracket the answer at 1.5x the cost of the default fit (docs/speed_vs_error.md).
std::vector<int> auto_layer_candidates(int estimated, bool have_range);

// Fits each candidate of `request` with `base` (its heights from plan.place(), its BRDF the
// candidate's) on 90% of `train_ids` and judges it on the rest; says on `progress` what each
// scored and why the choice. Throws InputError when too few samples are left to judge on.
ModelChoice choose_model(const btf::SampleSource& source, const std::vector<std::size_t>& train_ids,
                         const ModelRequest& request, const LayerPlan& plan, const FitOptions& base,
                         Progress& progress);

}  // namespace lvst::fit
