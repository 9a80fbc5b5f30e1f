// Where the pairs of a reference view agree on a pixel's height.
#include "height_estimate_stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <lvst/runtime/direction.hpp>

namespace lvst::fit::height_search {

namespace {

// One pair's best height at a pixel, as the consensus weighs it.
struct Peak {
    float z, tol, weight;
    int view;
    glm::vec2 dir;
};

// Takes the peaks of every pair at pixel (x, y); gives those of `group`'s pairs that found one,
// each with its tolerance (the candidate spacing, or `agree_shift` pixels of the pair's own
// shift, whichever is larger: a pair with little parallax pins the height down loosely) and its
// weight |d|^2 (the precision of the pair).
void peaks_at(const HeightSearch& search, const std::vector<PairPeak>& peaks, int group, int x,
              int y, std::vector<Peak>& found) {
    const std::vector<Pair>& pairs = search.pairs;
    found.clear();
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        if (pairs[i].group != group) continue;
        const float z = peaks[i].height.at<float>(y, x);
        if (std::isnan(z)) continue;
        found.push_back(
            {z,
             std::max(spacing_at(search.heights, z), search.tuning->agree_shift / pairs[i].length),
             pairs[i].length * pairs[i].length, pairs[i].view_id, pairs[i].d / pairs[i].length});
    }
}

// Takes a pixel's peaks; gives the size of the largest agreeing group (in distinct views) whose
// shifts spread at least `min_sin` in direction, and its weighted mean height. Pairs of one
// view under several lights share its ambiguities (a repetitive pile matches at a wrong shift
// in every light alike), and shifts along one line cannot tell the right match from one along
// an edge or a row of fibres.
std::size_t largest_agreement(const std::vector<Peak>& found, float min_sin,
                              std::vector<int>& views, float& best_z) {
    std::size_t best_n = 0;
    for (const Peak& a : found) {
        views.clear();
        double sw = 0.0, sz = 0.0;
        float spread = 0.f;
        for (const Peak& b : found)
            if (std::abs(a.z - b.z) <= a.tol + b.tol) {
                if (std::find(views.begin(), views.end(), b.view) == views.end())
                    views.push_back(b.view);
                sw += b.weight;
                sz += b.weight * b.z;
                spread = std::max(spread, std::abs(a.dir.x * b.dir.y - a.dir.y * b.dir.x));
            }
        if (spread < min_sin) continue;
        if (views.size() > best_n) best_n = views.size(), best_z = float(sz / sw);
    }
    return best_n;
}

}  // namespace

std::vector<cv::Mat> reference_contrast(const HeightSearch& search) {
    // Averaged over the references (one per light) so that a shadow in one does not decide.
    const int w = search.region.w, h = search.region.h;
    std::vector<cv::Mat> contrast(search.groups.size());
    for (std::size_t g = 0; g < search.groups.size(); ++g) {
        contrast[g] = cv::Mat::zeros(h, w, CV_32F);
        int n = 0;
        for (const Reference& r : search.refs)
            if (r.group == int(g)) {
                cv::Mat sd;
                cv::sqrt(cv::max(r.var, 0.0), sd);
                contrast[g] += sd / cv::max(r.mean, 1e-6);
                ++n;
            }
        if (n > 0) contrast[g] /= double(n);
    }
    return contrast;
}

cv::Mat consensus(const HeightSearch& search, const std::vector<PairPeak>& peaks, int group) {
    // Occluded or ambiguous pairs (a view that sees another fibre in front, a window along an
    // edge) scatter and lose the vote.
    const HeightSearchTuning& o = *search.tuning;
    const int w = search.region.w, h = search.region.h;
    const float min_sin = std::sin(o.min_direction_spread * kDegToRad);
    cv::Mat out(h, w, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
    std::vector<Peak> found;
    std::vector<int> views;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!search.region.window_ok.at<std::uint8_t>(y, x)) continue;
            if (search.contrast[group].at<float>(y, x) < o.min_contrast) continue;
            peaks_at(search, peaks, group, x, y, found);
            if (found.size() < std::size_t(o.min_pairs)) continue;
            float best_z = 0.f;
            const std::size_t best_n = largest_agreement(found, min_sin, views, best_z);
            if (best_n >= std::size_t(o.min_pairs)) out.at<float>(y, x) = best_z;
        }
    return out;
}

}  // namespace lvst::fit::height_search
