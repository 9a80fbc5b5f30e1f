#pragma once
// What `lvst fit` fits before it fits: the height range (given, estimated from the training
// samples' parallax, or the fallback), the layer count (given or chosen from the range), and
// where the layers go (over the range, or with the bottom one on the ground). Each choice comes
// with the line that says what was chosen and why (docs/fitting.md, Defaults for data nobody
// described).
#include <optional>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/height_estimate.hpp>

namespace lvst::fit {

struct LayerRequest {
    std::optional<std::pair<float, float>> heights;  // BOTTOM, TOP given; else estimated
    int layers = 0;                                  // given; 0: chosen from the range
    bool quiet_count = false;  // the count is chosen elsewhere (--layers auto): no line for it
    // The bottom layer on the reference plane: +1 always, -1 never, 0 for an estimated range
    // of a capture that does not tile (where the estimate misses the ground seen through gaps).
    int ground_layer = 0;
    int threads = 0;
};

struct LayerPlan {
    float bottom = 0.f, top = 0.f;
    int layers = 1;
    bool ground = false;             // place() puts the bottom layer on the ground
    bool ground_by_default = false;  // ... as the default, not because it was asked for
    std::vector<std::string> notes;  // "heights: ...", "layers: ...": one line each

    // The layer heights of an `n`-layer stack under this plan, with their explanation.
    LayerPlacement place(int n) const;
};

// Plans the layers for the training samples `train`. Throws InputError for several layers
// asked for without a range to spread them over.
LayerPlan plan_layers(const btf::SampleSource& train, const LayerRequest& request);

}  // namespace lvst::fit
