#include <lvst/fit/layer_plan.hpp>

#include <lvst/fit/fitter.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::fit {

namespace {

using io::format_text;

// The range of `plan` from the height estimate of `train`, or the fallback range where
// several layers were asked for, or none (one flat layer needs no range).
void estimate_range(const btf::SampleSource& train, const LayerRequest& request, LayerPlan& plan) {
    HeightEstimateOptions ho;
    ho.threads = request.threads;
    const HeightEstimate est = estimate_height_range(train, ho);
    if (est.found) {
        plan.bottom = est.bottom;
        plan.top = est.top;
        plan.notes.push_back("heights: " + format_text("%.2f", plan.bottom) + ":" +
                             format_text("%.2f", plan.top) + " estimated (" + est.explanation +
                             ")");
    } else if (request.layers > 1) {
        // Several layers asked for: fit them over the documented fallback range rather than
        // refuse (fallback_height_range says why that range).
        const FallbackRange f = fallback_height_range(train.width, train.height);
        plan.bottom = f.bottom;
        plan.top = f.top;
        plan.notes.push_back("heights: " + format_text("%.2f", plan.bottom) + ":" +
                             format_text("%.2f", plan.top) +
                             ", fell back: no height range could be measured (" + est.explanation +
                             "); the " + std::to_string(request.layers) + " layers span " +
                             f.explanation + " (--heights BOTTOM:TOP sets it)");
    } else {
        // No layer count asked for: without a measured range any layer heights would be a
        // guess, and one layer needs no range.
        plan.notes.push_back(
            "heights: 0:0, no height range could be measured (" + est.explanation +
            "); fitting one flat layer at the reference plane, which needs no range "
            "(--layers N fits N layers over " +
            fallback_height_range(train.width, train.height).explanation +
            ", --heights BOTTOM:TOP over a given one)");
    }
}

}  // namespace

LayerPlacement LayerPlan::place(int n) const {
    if (ground) return place_layers_over_ground(bottom, top, n);
    LayerPlacement placement;
    placement.heights = layer_heights(bottom, top, n);
    return placement;
}

LayerPlan plan_layers(const btf::SampleSource& train, const LayerRequest& request) {
    LayerPlan plan;
    if (request.heights) {
        plan.bottom = request.heights->first;
        plan.top = request.heights->second;
    } else {
        estimate_range(train, request, plan);
    }
    plan.layers = request.layers;
    if (plan.layers == 0) {
        const LayerChoice choice = choose_layer_count(plan.bottom, plan.top);
        plan.layers = choice.layers;
        if (!request.quiet_count) plan.notes.push_back("layers: " + choice.explanation);
    }
    if (plan.layers > 1 && !(plan.top > plan.bottom))
        throw InputError("--layers " + std::to_string(plan.layers) +
                         ": several layers need a height range (--heights BOTTOM:TOP)");
    // The ground layer by default where the ground seen through gaps is what the estimate
    // misses: a capture window onto a larger sample whose range was estimated.
    plan.ground_by_default = request.ground_layer == 0 && !request.heights && !train.tileable;
    plan.ground = request.ground_layer > 0 || plan.ground_by_default;
    return plan;
}

}  // namespace lvst::fit
