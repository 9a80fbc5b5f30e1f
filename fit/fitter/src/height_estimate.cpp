#include <lvst/fit/height_estimate.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <lvst/fit/fitter.hpp>
#include <lvst/io/text_format.hpp>

#include "height_estimate_stages.hpp"

namespace lvst::fit {

namespace {

using io::format_text;
using height_search::HeightSearch;
using height_search::HeightSearchTuning;
using height_search::Pair;
using height_search::ReferenceView;

// A per-pixel height and half its candidate spacing (the quantisation of the height).
using Vote = std::pair<float, float>;

// Takes the height maps; gives every valid pixel's height of every reference view, and
// in `considered` how many pixels could have voted.
std::vector<Vote> collect_votes(const HeightSearch& search, const std::vector<cv::Mat>& maps,
                                std::size_t& considered) {
    std::vector<Vote> votes;
    considered = 0;
    for (std::size_t g = 0; g < search.groups.size(); ++g)
        for (int y = 0; y < search.region.h; ++y)
            for (int x = 0; x < search.region.w; ++x) {
                if (!search.region.window_ok.at<std::uint8_t>(y, x)) continue;
                ++considered;
                const float z = maps[g].at<float>(y, x);
                if (!std::isnan(z))
                    votes.emplace_back(z, 0.5f * height_search::spacing_at(search.heights, z));
            }
    return votes;
}

// Takes the search; gives the explanation's account of it: pairs, view angles, candidates,
// largest shift, reference views and windows.
std::string describe_search(const HeightSearch& search, const HeightEstimate& est,
                            const std::vector<float>& pair_reach) {
    const std::vector<Pair>& pairs = search.pairs;
    const std::vector<ReferenceView>& groups = search.groups;
    float largest_shift = 0.f;
    for (std::size_t i = 0; i < pairs.size(); ++i)
        largest_shift = std::max(largest_shift, pair_reach[i] * pairs[i].length);
    const auto by_theta = [](const Pair& a, const Pair& b) { return a.view_theta < b.view_theta; };
    const int win = search.win, fine_win = height_search::refine_window_side(search);
    return format_text(
               "%.0f view pairs (views at %.0f-%.0f deg) under shared lights, candidate "
               "heights %.2f:",
               double(pairs.size()),
               double(std::min_element(pairs.begin(), pairs.end(), by_theta)->view_theta),
               double(std::max_element(pairs.begin(), pairs.end(), by_theta)->view_theta),
               est.searched_bottom) +
           format_text("%.2f", est.searched_top) +
           format_text(
               " (each pair while its overlap keeps %.0f%% of the window: shifts up to %.1f px)",
               100.0 * search.tuning->min_overlap, largest_shift) +
           format_text(
               ", %.0f reference view(s) (%.0f oblique), %.0fx%.0f windows", double(groups.size()),
               double(std::count_if(groups.begin(), groups.end(),
                                    [](const ReferenceView& g) { return g.max_angle_cos > -1.f; })),
               double(win), double(win)) +
           (height_search::refines(search)
                ? format_text(" refined with %.0fx%.0f", double(fine_win), double(fine_win))
                : std::string());
}

// Takes the sorted votes; sets the visible surface (the percentiles, padded by the votes'
// quantisation), the range with its margins, and the explanation's conclusion.
void range_from_votes(const std::vector<Vote>& votes, const HeightSearchTuning& o,
                      HeightEstimate& est) {
    auto at = [&](float q) {
        return votes[std::min(votes.size() - 1,
                              static_cast<std::size_t>(q * float(votes.size() - 1) + 0.5f))];
    };
    est.found = true;
    const Vote lo_vote = at(o.percentile), hi_vote = at(1.f - o.percentile);
    const float low = lo_vote.first - lo_vote.second;
    const float high = hi_vote.first + hi_vote.second;
    est.visible_bottom = low;
    est.visible_top = high;
    est.visible_median = at(0.5f).first;
    est.explanation +=
        format_text(": %.0f or more views agreeing on %.0f%% of the pixels", double(o.min_pairs),
                    100.0 * est.textured_fraction) +
        format_text(" put the visible surface between %.2f and %.2f texels (median %.2f)", low,
                    high, est.visible_median) +
        format_text(" (%.0f%%-%.0f%% percentiles); the layers reach %.2f texels above it",
                    100.0 * o.percentile, 100.0 * (1.0 - o.percentile), o.margin) +
        format_text(" and %.2f below it", std::max(o.margin, o.depth_share * (high - low)));
    est.bottom = low - std::max(o.margin, o.depth_share * (high - low));
    est.top = high + o.margin;
    // Captures are rectified to the plane the sample lies on: a surface seen above it has
    // nothing below it (and one seen below, nothing above). The margin stops at h = 0; where
    // the measured surface itself dips a little below (noise of the votes), the range keeps
    // what was measured. Less than a candidate step across h = 0 is h = 0 at the estimate's
    // resolution (the half-step pad for quantisation alone can put it there).
    const float bottom = est.bottom, top = est.top;
    const float lo = low < 0.f && low > -o.step ? 0.f : low;
    const float hi = high > 0.f && high < o.step ? 0.f : high;
    if (hi > 0.f && lo > -o.margin) est.bottom = std::max(est.bottom, std::min(lo, 0.f));
    if (lo < 0.f && hi < o.margin) est.top = std::min(est.top, std::max(hi, 0.f));
    if (est.bottom != bottom || est.top != top)
        est.explanation += ", but not past the reference plane h = 0";
    // A range that stops less than the margin above the plane the sample lies on ends on it:
    // what lies there (a carpet's backing, the ground under a pile) is that plane.
    if (est.bottom > 0.f && est.bottom < o.margin && est.top > o.margin) {
        est.bottom = 0.f;
        est.explanation += ", down to the reference plane h = 0 less than that below it";
    }
}

}  // namespace

FallbackRange fallback_height_range(int width, int height, float fraction) {
    FallbackRange f;
    f.top = fraction * float(std::min(width, height));
    f.explanation = format_text(
        "the fallback range 0:%.2f, %.3g of the %.0f texel window side, from the "
        "reference plane up",
        f.top, fraction, double(std::min(width, height)));
    return f;
}

// The stages run in order; each returns early with the reason when there is nothing to
// measure (height_estimate_stages.hpp describes what each takes and gives).
HeightEstimate estimate_height_range(const btf::SampleSource& source,
                                     const HeightEstimateOptions& options) {
    const HeightSearchTuning tuning;
    HeightEstimate est;
    HeightSearch search;
    search.tuning = &tuning;
    search.threads = options.threads;
    search.win = std::max(3, tuning.window | 1);
    if (!height_search::find_valid_region(source, search.win, search.region, est.explanation))
        return est;

    search.groups = height_search::choose_reference_views(source, tuning);
    const auto chosen = height_search::choose_view_pairs(source, search.groups, tuning);
    if (chosen.empty()) {
        est.explanation = format_text(
            "no pair of views under the same light with parallax (a view within %.0f deg of "
            "the normal and another %.0f deg or more from it)",
            tuning.max_reference_theta, tuning.min_view_theta);
        return est;
    }
    height_search::load_pairs(source, chosen, search);
    est.pairs = search.pairs.size();

    search.heights = height_search::candidate_heights(search);
    est.searched_bottom = search.heights.front();
    est.searched_top = search.heights.back();
    if (search.heights.size() < 3) {
        est.explanation = format_text(
            "the %.0fx%.0f window is too small for the parallax of its %.0f view pairs (no "
            "candidate height beyond 0 keeps enough overlap)",
            double(search.region.w), double(search.region.h), double(est.pairs));
        return est;
    }

    search.contrast = height_search::reference_contrast(search);
    std::vector<float> pair_reach(search.pairs.size(), 0.f);  // the deepest |h| each pair tests
    std::vector<cv::Mat> maps = height_search::coarse_height_maps(search, pair_reach);
    if (height_search::refines(search)) height_search::refine_height_maps(search, maps);

    std::size_t considered = 0;
    std::vector<Vote> votes = collect_votes(search, maps, considered);
    est.textured_fraction = considered ? double(votes.size()) / double(considered) : 0.0;
    est.explanation = "parallax between " + describe_search(search, est, pair_reach);
    if (votes.size() < std::max<std::size_t>(16, considered / 50)) {
        est.explanation += format_text(
            ": too little texture with a confident match (%.0f views agreeing, each at NCC >= "
            "%.2f, on %.1f%% of the pixels)",
            double(tuning.min_pairs), tuning.min_score, 100.0 * est.textured_fraction);
        return est;
    }
    std::sort(votes.begin(), votes.end());
    range_from_votes(votes, tuning, est);
    return est;
}

LayerChoice choose_layer_count(float bottom, float top, int max_layers) {
    LayerChoice c;
    const float thickness = top - bottom;
    if (!(thickness >= 0.5f)) {
        c.layers = 1;
        c.explanation = format_text(
            "1 layer: the range is %.2f texels thick, less than the half texel a "
            "second layer needs to show parallax of its own",
            double(std::max(thickness, 0.f)));
        return c;
    }
    c.layers = std::clamp(1 + static_cast<int>(std::ceil(4.f * thickness - 1e-3f)), 2, max_layers);
    c.explanation =
        format_text("%.0f layers: %.2f texels of thickness, a layer per quarter texel plus one",
                    double(c.layers), double(thickness)) +
        format_text(" (spacing %.2f texels), at most %.0f", double(thickness / float(c.layers - 1)),
                    double(max_layers));
    return c;
}

LayerPlacement place_layers_over_ground(float bottom, float top, int layers) {
    LayerPlacement p;
    const float spacing = layers > 1 ? (top - bottom) / float(layers - 1) : 0.f;
    if (layers >= 3 && bottom > 0.f && bottom > spacing) {
        p.heights = layer_heights(bottom, top, layers - 1);
        p.heights.push_back(0.f);
        p.on_ground = true;
        p.explanation = format_text(
            "the bottom layer on the reference plane (h = 0), the ground seen "
            "through gaps %.2f texels below the estimated range; the other %.0f "
            "over the range",
            double(bottom), double(layers - 1));
    } else {
        p.heights = layer_heights(bottom, top, layers);
        p.explanation = "evenly over the range";
    }
    return p;
}

}  // namespace lvst::fit
