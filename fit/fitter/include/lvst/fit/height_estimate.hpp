#pragma once
// Defaults for a capture nobody described: real captures come with no thickness, so the height
// range of the material is estimated from the data itself, from parallax. A point at height h
// seen at pixel q of a near-normal reference view r appears in view k under the same light at
// q - h d, d = t(wo_k) - t(wo_r) (docs/model.md, Parallax). For every candidate h each view is
// shifted back by h d and compared with the reference by windowed normalised cross correlation
// (NCC). Each pair picks, per reference pixel, its best h; a pixel votes for the height on which
// enough distinct views agree; robust percentiles of the votes give the range. A layer count is
// then chosen to match (see choose_layer_count).
//
// Real captures are windows onto a larger sample whose relief can be a large part of the window
// (pile, moss, stalks: 2-17 texels on 64-128 texel windows, views to 75 degrees). Hence:
// - Only pixels both views hold are compared: an NCC window counts for a pair and a candidate
//   only when it lies inside the reference window and, shifted by -h d, inside the view's window
//   (and, where the source has validity masks, only over pixels valid in every sample; the
//   search runs on their bounding box). A non-tileable capture is never wrapped or reflected:
//   what lies outside is another part of the sample, and a padded border matches wrong heights.
// - A pair tests a candidate only while its shifted overlap keeps `min_overlap` of the window:
//   shallow candidates are tested by every pair, the oblique ones resolving them best; deep
//   ones only by pairs of nearby view angles, whose small shifts keep the overlap. With views
//   to 75 degrees a 64 texel window is searched to 0.75 of its side instead of the ~4 texels a
//   single set of pairs for all candidates allowed.
// - Each pair is judged on its own NCC curve (pairs of different obliquity have different NCC
//   levels, so one pair's score at one depth cannot be compared with another's at another) and
//   the pairs meet in a consensus: a pixel's height is where `min_pairs` distinct views agree
//   within their precision. Occlusion (a view that sees another fibre in front of the
//   reference's point) and ambiguity (a window along an edge, a repetitive pile) scatter the
//   pairs they affect, which then lose the vote.
// - Candidates are a quarter texel apart near the reference plane and `relative_step` of the
//   height apart further out (only pairs of small parallax test deep candidates, and they move
//   less than a pixel per quarter texel there anyway).
// - The layers must hold what every view sees, and the view nearest the normal sees mostly the
//   tops: oblique reference views (near 55 degrees at four azimuths, each paired with views
//   within 40 degrees of it) vote too, each on its own pixels, searching the heights the
//   near-normal group found (widened). On the windowed weave (81 x 81 views) they raised the
//   estimate's top from 9.85 to 10.9 texels, the thread crowns the oblique views see most
//   (coverage of the true visible heights 65% -> 93%); two angles (45, 65) with 12 pairs each
//   covered 95% at 2.3x the time (83 s instead of 15 s on a 192x192 window).
// - A window's best match is the height that dominates it, so crowns and narrow gaps pull
//   towards the window's bulk: a second pass with 3x3 windows searches each pixel only within
//   max(1.5, 0.15 |h|) texels of its first height (small windows alone match falsely far off:
//   3x3 over the whole search put the pile's bottom at -13 texels).
#include <cstddef>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>

namespace lvst::fit {

struct HeightEstimateOptions {
    int threads = 0;
    float step = 0.25f;            // candidate height spacing near h = 0, in texels
    float relative_step = 0.04f;   // ... and at least this fraction of |h| further out
    float max_abs_height = 0.f;    // > 0: candidates stay within [-max, max] texels
    // Candidates reach this fraction of the window's smaller side, as far as some pairs can
    // still test them (a tileable set: as far as no pair's shift reaches half the period).
    float max_height_fraction = 0.75f;
    float min_view_theta = 10.f;   // views closer to the reference than this show no parallax
    float max_reference_theta = 20.f;  // the reference view of a light lies within this of Z
    int max_pairs = 24;            // (reference, view) pairs, spread over view angles and lights
    // Oblique reference views: near each of these view angles at four azimuths (none: the
    // near-normal reference only), each with up to `max_oblique_pairs` pairs with views within
    // `oblique_pair_angle` degrees of it.
    std::vector<float> oblique_reference_thetas{55.f};
    int max_oblique_pairs = 8;
    float oblique_pair_angle = 40.f;
    // The oblique groups search the near-normal group's 1%-99% heights widened by this share
    // of their spread (at least 2 texels) on both sides.
    float oblique_search_margin = 0.25f;
    int window = 7;                // NCC window side in pixels
    // The refining pass: windows of this side (0: no refinement), each pixel searched within
    // max(refine_band, refine_relative_band |h|) texels of its first-pass height.
    int refine_window = 3;
    float refine_band = 1.5f;
    float refine_relative_band = 0.15f;
    float min_overlap = 0.5f;      // share of the window a pair's shifted overlap must keep
    float min_score = 0.5f;        // NCC a pair's best height at a pixel needs to count
    // Two pairs agree on a pixel's height when their best heights differ by less than the sum of
    // their tolerances: the candidate spacing, or this many pixels of the pair's own shift.
    float agree_shift = 1.f;
    int min_pairs = 3;             // agreeing views (distinct view directions) a pixel needs
    float min_direction_spread = 30.f;  // degrees between the shift directions of agreeing pairs
    float percentile = 0.03f;      // the visible surface is [p, 1 - p] of the per-pixel heights
    float min_contrast = 0.02f;    // relative standard deviation of a textured reference window
    // Texels added on both sides of the visible surface. A window's best match is the height
    // that dominates the window, so the percentiles of the votes sit inside the true relief
    // (pebbles whose tops reach 4 texels vote up to 2.5): the layers reach a little beyond.
    // On the ray-traced presets 0.5 beat 0 and 1 (docs/fitting.md).
    float margin = 0.5f;
    // Below the visible surface the layers reach further: a share of its measured thickness
    // when that is more than `margin`. In a volume (fibres, threads, the layers of a fitted
    // stack) what lies under the tops is seen through gaps, by fewer views, so the votes
    // under-represent it and their low percentile sits above the lowest material the views
    // see: on the ray-traced presets 1.7-5 texels above the true visible bottom, on renders of
    // known 8-layer stacks 1.4-1.9 texels (about 60% of the measured thickness) above their
    // lowest layer but the ground (docs/fitting.md, Joint refinement).
    float depth_share = 0.6f;
    // The margin never takes the range across h = 0: a capture is rectified to the plane the
    // sample lies on, so a surface seen above that plane has nothing below it (a measured
    // surface that dips below h = 0 by less than the margin is taken as it was measured), and
    // a range that would stop less than `margin` above it reaches down to it.
    bool stop_at_reference_plane = true;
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
// [0, `fraction` x the window's smaller side]. Why: the capture is rectified to the plane the
// sample lies on, so the volume starts at h = 0; the relief of the captures the toolkit is made
// for (pile, moss, stalks, weaves) reaches 2-17 texels on 64-128 texel windows, 1/32 to 1/4 of
// the side, and 1/8 sits inside that span while keeping the layers of a 64 texel window 8/(N-1)
// texels apart rather than spreading them over depths no view can separate. When nothing could
// be measured the data shows no parallax that a height would explain (a flat or untextured
// capture renders the same at any height), so the choice costs little there; where it matters,
// --heights gives the range.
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
// layers' spacing decides how well oblique views are reproduced (a ray at 78 degrees crosses
// 4.7 texels per texel of height, so layers far apart skip whole features between them): on
// the ray-traced presets 8 layers gained 0.2-0.9 dB at 76-80 degrees over 6, and 4 layers lost
// 0.6-1.7 dB; beyond 8 the gains stop on two of the three presets while the fit time grows
// with the count (docs/fitting.md).
LayerChoice choose_layer_count(float bottom, float top, int max_layers = 8);

// Layer heights for a range, with the ground under it (`lvst fit --ground-layer`, the default
// for an estimated range of a capture that does not tile). Parallax tracks what several views
// see alike, so the ground a deep material stands on, seen only through its gaps and only by
// the steeper views, is missing from the estimate (on the windowed pile and carpet, 81 x 81
// views, the estimate covers 81-87% of the true visible heights; the layers over the ground
// 99-100%). A capture is rectified to the plane the sample lies on, h = 0. So when the bottom
// lies above that plane by more than one layer spacing and there are 3 layers or more, the
// bottom layer (the opaque one) goes on the plane and the others spread evenly over the range;
// otherwise layer_heights(bottom, top, layers). Measured on the windowed presets (seed 5)
// within -0.12 to +0.03 dB of the even spread on interpolated and grazing views, with less
// storage (the ground layer holds just the window). On tiles it is off by default: on a 24x24
// weave tile the gain over one layer at grazing views fell from +5.0 to +3.5 dB, the bottom
// layer having stood for the threads' lower half (docs/fitting.md).
struct LayerPlacement {
    std::vector<float> heights;  // top first
    bool on_ground = false;      // the bottom layer was put on the reference plane
    std::string explanation;
};
LayerPlacement place_layers_over_ground(float bottom, float top, int layers);

}  // namespace lvst::fit
