#pragma once
// Defaults for a capture nobody described: real captures come with no thickness, so the height
// range of the material is estimated from the data itself, from parallax. A point at height h
// seen at pixel q of a reference view r appears in view k under the same light at q - h d,
// d = t(wo_k) - t(wo_r) (docs/model.md, Parallax). For every candidate h each view is shifted
// back by h d and compared with the reference by windowed normalised cross correlation (NCC).
// Each pair picks, per reference pixel, its best h; a pixel votes for the height on which
// enough distinct views agree; robust percentiles of the votes give the range. A layer count is
// then chosen to match (see choose_layer_count).
//
// Real captures are windows onto a larger sample whose relief can be a large part of the window
// (docs/fitting.md, Defaults for data nobody described). Hence:
// - Only pixels both views hold are compared (inside both windows and the validity masks); a
//   capture that does not tile is never wrapped or reflected: a padded border matches wrong
//   heights.
// - A pair tests a candidate only while its shifted overlap keeps half the window: shallow
//   candidates are tested by every pair, deep ones only by pairs of small parallax, so the
//   search reaches far deeper than one set of pairs for all candidates would.
// - Each pair is judged on its own NCC curve (pairs of different obliquity have different NCC
//   levels) and the pairs meet in a consensus of distinct views: occlusion and ambiguity
//   scatter the pairs they affect, which then lose the vote.
// - Candidates are a quarter texel apart near the reference plane and a fixed share of |h|
//   further out, where only pairs of small parallax test them.
// - The view nearest the normal sees mostly the tops, so oblique reference views vote too,
//   each on its own pixels, within the heights the near-normal group found.
// - A window's best match is the height that dominates it, so a second pass with 3x3 windows
//   searches each pixel only within a band around its first height (small windows alone match
//   falsely far off).
// The solver's tuning is fixed (fit/fitter/src/height_estimate_stages.hpp).
#include <cstddef>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>

namespace lvst::fit {

struct HeightEstimateOptions {
    int threads = 0;  // <= 0: all hardware threads
};

struct HeightEstimate {
    bool found = false;             // false: not enough texture or parallax to measure
    float bottom = 0.f, top = 0.f;  // the range for the layers
    float visible_bottom = 0.f, visible_top = 0.f;  // the percentiles of the per-pixel heights
    float visible_median = 0.f;                     // the median per-pixel height
    float searched_bottom = 0.f, searched_top = 0.f;  // the candidate heights searched
    std::size_t pairs = 0;                            // view pairs compared
    double textured_fraction = 0.0;                   // share of pixels confident enough to vote
    std::string explanation;  // one line: what was measured and how the range follows
};

// Estimates the height range of the material in `source` (reference plane h = 0).
HeightEstimate estimate_height_range(const btf::SampleSource& source,
                                     const HeightEstimateOptions& options = {});

// The range `lvst fit --layers N` uses when estimate_height_range finds nothing:
// [0, `fraction` x the window's smaller side]. The volume starts at the plane the capture is
// rectified to, and 1/8 lies inside the relief of the captures the toolkit is made for (1/32
// to 1/4 of the side) without spreading the layers over depths no view can separate; data with
// no measurable parallax renders nearly the same at any height (docs/fitting.md, Defaults for
// data nobody described). Where it matters, --heights gives the range.
struct FallbackRange {
    float bottom = 0.f, top = 0.f;
    std::string explanation;
};
FallbackRange fallback_height_range(int width, int height, float fraction = 0.125f);

struct LayerChoice {
    int layers = 1;
    std::string explanation;
};

// Layers for a height range: one per quarter texel of thickness plus one, at most
// `max_layers`; a range thinner than half a texel gets one layer (no volume to resolve). The
// spacing decides how well oblique views are reproduced, and beyond 8 layers the gains stopped
// while the fit time grows (docs/fitting.md, Height estimate).
LayerChoice choose_layer_count(float bottom, float top, int max_layers = 8);

// Layer heights for a range, with the ground under it (`lvst fit --ground-layer`, the default
// for an estimated range of a capture that does not tile). Parallax tracks what several views
// see alike, so the ground a deep material stands on, seen only through its gaps, is missing
// from the estimate; the capture is rectified to the plane the sample lies on, h = 0. So when
// the bottom lies above that plane by more than one layer spacing and there are 3 layers or
// more, the bottom (opaque) layer goes on the plane and the others spread evenly over the
// range; otherwise layer_heights(bottom, top, layers). Off by default on tiles, where the
// bottom layer stands for the lower part of the relief (docs/fitting.md, Height estimate).
struct LayerPlacement {
    std::vector<float> heights;  // top first
    bool on_ground = false;      // the bottom layer was put on the reference plane
    std::string explanation;
};
LayerPlacement place_layers_over_ground(float bottom, float top, int layers);

}  // namespace lvst::fit
