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

#include <lvst/btf/sample_source.hpp>

namespace lvst::fit {

struct HeightEstimateOptions {
    int threads = 0;
    float step = 0.25f;           // candidate height spacing in texels
    float max_abs_height = 16.f;  // candidates lie in [-max, max] (also limited by image size)
    float min_view_theta = 30.f;  // views used against the reference (enough parallax)
    int max_pairs = 16;           // (reference, view) pairs compared, spread over the set
    int window = 7;               // NCC window side in pixels
    float percentile = 0.03f;     // the visible surface is [p, 1 - p] of the per-pixel heights
    float min_score = 0.3f;       // mean NCC a pixel's best height needs to vote
    // Texels added on both sides of the visible surface. A window's best match is the height
    // that dominates the window, so the percentiles of the votes sit inside the true relief
    // (pebbles whose tops reach 4 texels vote up to 2.5): the layers reach a little beyond.
    // On the ray-traced presets 0.5 beat 0 and 1 (docs/fitting.md).
    float margin = 0.5f;
    // The margin never takes the range across h = 0: a capture is rectified to the plane the
    // sample lies on, so a surface seen above that plane has nothing below it (a measured
    // surface that dips below h = 0 by less than the margin is taken as it was measured).
    bool stop_at_reference_plane = true;
};

struct HeightEstimate {
    bool found = false;             // false: not enough texture or parallax to measure
    float bottom = 0.f, top = 0.f;  // the range for the layers
    float visible_bottom = 0.f, visible_top = 0.f;  // the percentiles of the per-pixel heights
    std::size_t pairs = 0;                          // view pairs compared
    double textured_fraction = 0.0;                 // share of pixels confident enough to vote
    std::string explanation;  // one line: what was measured and how the range follows
};

// Estimates the height range of the material in `source` (reference plane h = 0).
HeightEstimate estimate_height_range(const btf::SampleSource& source,
                                     const HeightEstimateOptions& options = {});

struct LayerChoice {
    int layers = 1;
    std::string explanation;
};

// Layers for a height range: one per quarter texel of thickness plus one, at most
// `max_layers`; a range thinner than half a texel gets one layer (no volume to resolve). The
// layers' spacing decides how well oblique views are reproduced (a ray at 78 degrees crosses
// 4.7 texels per texel of height, so layers far apart skip whole features between them): on
// the ray-traced presets 8 layers gained 0.2-0.9 dB at 76-80 degrees over 6, and 4 layers lost
// 0.6-1.7 dB; beyond 8 the gains stop on two of the three presets while the fit time grows
// with the count (docs/fitting.md).
LayerChoice choose_layer_count(float bottom, float top, int max_layers = 8);

}  // namespace lvst::fit
