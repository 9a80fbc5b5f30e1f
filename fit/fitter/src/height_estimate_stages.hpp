#pragma once
// The stages of estimate_height_range (height_estimate.cpp), in the order it runs them, and the
// data they hand on. The method is described in lvst/fit/height_estimate.hpp and measured in
// docs/fitting.md (Defaults for data nobody described; Height estimate).
#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/height_estimate.hpp>

namespace lvst::fit::height_search {

// The solver's tuning: fixed, chosen on the ray-traced and windowed presets (docs/fitting.md,
// Height estimate).
struct HeightSearchTuning {
    float step = 0.25f;           // candidate height spacing near h = 0, in texels
    float relative_step = 0.04f;  // ... and at least this fraction of |h| further out
    // Candidates reach this fraction of the window's smaller side, as far as some pairs can
    // still test them (a tileable set: as far as no pair's shift reaches half the period).
    float max_height_fraction = 0.75f;
    float min_view_theta = 10.f;       // views closer to the reference than this show no parallax
    float max_reference_theta = 20.f;  // the reference view of a light lies within this of Z
    int max_pairs = 24;  // (reference, view) pairs, spread over view angles and lights
    // Oblique reference views near this view angle at four azimuths, each with up to
    // `max_oblique_pairs` pairs with views within `oblique_pair_angle` degrees of it.
    float oblique_reference_theta = 55.f;
    int max_oblique_pairs = 8;
    float oblique_pair_angle = 40.f;
    // The oblique groups search the near-normal group's 1%-99% heights widened by this share
    // of their spread (at least 2 texels) on both sides.
    float oblique_search_margin = 0.25f;
    int window = 7;  // NCC window side in pixels
    // The refining pass: windows of this side, each pixel searched within
    // max(refine_band, refine_relative_band |h|) texels of its first-pass height.
    int refine_window = 3;
    float refine_band = 1.5f;
    float refine_relative_band = 0.15f;
    float min_overlap = 0.5f;  // share of the window a pair's shifted overlap must keep
    float min_score = 0.5f;    // NCC a pair's best height at a pixel needs to count
    // Two pairs agree on a pixel's height when their best heights differ by less than the sum of
    // their tolerances: the candidate spacing, or this many pixels of the pair's own shift.
    float agree_shift = 1.f;
    int min_pairs = 3;                  // agreeing views (distinct view directions) a pixel needs
    float min_direction_spread = 30.f;  // degrees between the shift directions of agreeing pairs
    float percentile = 0.03f;    // the visible surface is [p, 1 - p] of the per-pixel heights
    float min_contrast = 0.02f;  // relative standard deviation of a textured reference window
    // Texels added on both sides of the visible surface: the votes' percentiles sit inside the
    // true relief, a window matching the height that dominates it (docs/fitting.md, Height
    // estimate).
    float margin = 0.5f;
    // Below the visible surface the layers reach this share of its measured thickness when
    // that is more than `margin`: what lies under the tops of a volume is seen through gaps by
    // fewer views, so the votes under-represent it (docs/fitting.md, Height estimate).
    float depth_share = 0.6f;
};

// Windowed mean. A tileable set wraps; otherwise the border mode is irrelevant: results are
// only used where the window lies inside the valid pixels.
cv::Mat box_mean(const cv::Mat& src, int window, bool tileable);

// The bounding box of the pixels every sample holds, on which the whole search runs.
struct ValidRegion {
    cv::Rect bounds;
    int w = 0, h = 0;       // the box's size
    bool tileable = false;  // the set wraps (only when no pixel is missing)
    cv::Mat valid;          // CV_32F 1/0 over the box
    cv::Mat window_ok;      // CV_8U 255 where a whole NCC window of valid pixels is centred
    cv::Mat window_ok_f;    // the same as CV_32F 1/0
};

// A reference view: the pixels of its pairs are compared with each other only.
struct ReferenceView {
    glm::vec3 wo;
    float max_angle_cos;  // pairs with views at most this far from it (cosine); -1: any
    int max_pairs;
};

// A (reference sample, view sample) pair chosen for the search, by sample index.
struct ChosenPair {
    std::size_t ref, view;
    glm::vec2 d;
    float length;
    int group;
};

// A reference sample's luminance and its NCC window statistics.
struct Reference {
    cv::Mat lum, mean, var;
    int group = 0;
};

struct Pair {
    std::size_t reference = 0;  // index into the references
    std::size_t view = 0;       // index into the luminance cache
    glm::vec2 d{0.f};           // t(wo_view) - t(wo_reference): pixels per texel of height
    float length = 0.f;         // |d|
    float view_theta = 0.f;
    int view_id = 0;  // pairs of the same view direction (other lights) share it
    int group = 0;    // the reference view (pixels are compared within a group only)
};

// Everything the NCC passes and the consensus read.
struct HeightSearch {
    const HeightSearchTuning* tuning = nullptr;
    int threads = 0;
    int win = 7;  // the first pass's window side
    ValidRegion region;
    std::vector<ReferenceView> groups;
    std::vector<cv::Mat> lum;  // luminance of every sample compared, over the box
    std::vector<Reference> refs;
    std::vector<Pair> pairs;
    std::vector<float> heights;     // the candidate heights, ascending
    std::vector<cv::Mat> contrast;  // per group: CV_32F relative deviation of its windows
};

// One pair's per-pixel best height (CV_32F, NaN where it found no interior peak).
struct PairPeak {
    cv::Mat height;
};

// --- height_estimate_pairs.cpp: which views are compared ---

// Takes the source and the window side; gives the region, or false with `why` set when the
// valid pixels' box cannot hold two windows across.
bool find_valid_region(const btf::SampleSource& source, int win, ValidRegion& region,
                       std::string& why);

// Takes the source's view directions; gives the near-normal reference view (when one lies
// within `max_reference_theta`) first, then the oblique ones.
std::vector<ReferenceView> choose_reference_views(const btf::SampleSource& source,
                                                  const HeightSearchTuning& tuning);

// Takes the reference views; gives per view the pairs under shared lights with enough parallax,
// spread over the amount of parallax.
std::vector<ChosenPair> choose_view_pairs(const btf::SampleSource& source,
                                          const std::vector<ReferenceView>& groups,
                                          const HeightSearchTuning& tuning);

// Takes the chosen pairs; fills search.lum, search.refs and search.pairs (decoding every
// sample involved once, on the region's box).
void load_pairs(const btf::SampleSource& source, const std::vector<ChosenPair>& chosen,
                HeightSearch& search);

// Whether pair p can test height z at all: its shifted overlap keeps `min_overlap` of the
// window (a tileable set: the shift stays below half a period, beyond which it aliases).
bool pair_can_test(const Pair& p, float z, const ValidRegion& region, int win, float min_overlap);

// Takes the pairs; gives the ascending candidate heights, symmetric about 0, as far out as
// `min_pairs` pairs can test them.
std::vector<float> candidate_heights(const HeightSearch& search);

// The spacing of the candidates around candidate c, and around height z.
float local_step(const std::vector<float>& heights, int c);
float spacing_at(const std::vector<float>& heights, float z);

// --- height_estimate_consensus.cpp: where the pairs agree ---

// Takes the references; gives per group the mean relative deviation of its references'
// windows (parallax cannot be seen on flat pixels).
std::vector<cv::Mat> reference_contrast(const HeightSearch& search);

// Takes every pair's peaks; gives the consensus height of `group` per pixel, NaN where no
// `min_pairs` distinct views agree.
cv::Mat consensus(const HeightSearch& search, const std::vector<PairPeak>& peaks, int group);

// --- height_estimate_ncc.cpp: the two NCC passes ---

// First pass: takes the search; gives per group its consensus height map over every candidate
// (the oblique groups within the near-normal group's heights, widened) and per pair the deepest
// |h| it tested.
std::vector<cv::Mat> coarse_height_maps(const HeightSearch& search, std::vector<float>& pair_reach);

// Whether the refining pass runs (its window is smaller than the first pass's), and its side.
int refine_window_side(const HeightSearch& search);
bool refines(const HeightSearch& search);

// Second pass: takes the first pass's maps; overwrites each pixel that the small windows'
// consensus finds within the band around its first height.
void refine_height_maps(const HeightSearch& search, std::vector<cv::Mat>& maps);

}  // namespace lvst::fit::height_search
