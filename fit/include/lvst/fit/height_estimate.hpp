#pragma once
// Defaults for a capture nobody described: real captures come with no thickness, so the height
// range of the material is estimated from the data itself, from parallax. A point at height h
// appears in the rectified image of view wo at p = u - h t(wo) (SPEC §2), so two views under the
// same light differ by a shift h (t(wo_k) - t(wo_ref)). For every candidate h the reference view
// is shifted accordingly and compared with the other views by windowed normalised cross
// correlation; each textured pixel picks its best h, and robust percentiles of those give the
// range. A layer count is then chosen to match (see choose_layer_count).
#include <cstddef>
#include <string>

#include <lvst/fit/fit_samples.hpp>

namespace lvst::fit {

struct HeightEstimateOptions {
    int threads = 0;
    float step = 0.25f;           // candidate height spacing in texels
    float max_abs_height = 16.f;  // candidates lie in [-max, max] (also limited by image size)
    float min_view_theta = 30.f;  // views used against the reference (enough parallax)
    int max_pairs = 16;           // (reference, view) pairs compared, spread over the set
    int window = 7;               // NCC window side in pixels
    float percentile = 0.03f;     // the range is [p, 1 - p] of the per-pixel heights
    float min_score = 0.3f;       // mean NCC a pixel's best height needs to vote
    // Extend the range to h = 0: a capture is rectified to the plane the sample lies on, and
    // parallax mostly sees the top of a volume, not its base.
    bool include_reference_plane = true;
};

struct HeightEstimate {
    bool found = false;  // false: not enough texture or parallax to measure
    float bottom = 0.f, top = 0.f;
    std::size_t pairs = 0;           // view pairs compared
    double textured_fraction = 0.0;  // share of pixels confident enough to vote
    std::string explanation;         // one line: what was measured and how the range follows
};

// Estimates the height range of the material in `source` (reference plane h = 0).
HeightEstimate estimate_height_range(const SampleSource& source,
                                     const HeightEstimateOptions& options = {});

struct LayerChoice {
    int layers = 1;
    std::string explanation;
};

// Layers for a height range: one per half texel of thickness plus one (adjacent layers then
// differ by at least half a texel of parallax at 45 degrees and a texel beyond 63 degrees,
// where the views that need the volume are), at most `max_layers`; a range thinner than half a
// texel gets one layer (no volume to resolve). On the ray-traced presets layers a texel apart
// left the fit ~1 dB short of half-texel spacing at grazing views (docs/fitting.md).
LayerChoice choose_layer_count(float bottom, float top, int max_layers = 6);

}  // namespace lvst::fit
