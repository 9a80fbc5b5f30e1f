#include <lvst/fit/height_estimate.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <lvst/fit/fitter.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/direction.hpp>

namespace lvst::fit {

namespace {

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, f, a, b, c, d);
    return buf;
}

glm::vec2 shift_of(const glm::vec3& wo) { return parallax_per_height(wo, 85.f); }

cv::Mat luminance(const btf::SampleSource& s, std::size_t k) {
    std::vector<float> rgb(static_cast<std::size_t>(s.width) * s.height * 3);
    s.decode(k, rgb);
    const cv::Mat m(s.height, s.width, CV_32FC3, rgb.data());
    cv::Mat y;
    cv::transform(m, y, cv::Matx13f(0.2126f, 0.7152f, 0.0722f));
    return y;
}

// Windowed mean. A tileable set wraps (cv::boxFilter has no wrapping border, so the image is
// padded first); otherwise the border mode is irrelevant: results are only used where the
// window lies inside the valid pixels.
cv::Mat box_mean(const cv::Mat& src, int window, bool tileable) {
    cv::Mat out;
    if (!tileable) {
        cv::boxFilter(src, out, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true,
                      cv::BORDER_CONSTANT);
        return out;
    }
    const int r = window / 2;
    cv::Mat padded;
    cv::copyMakeBorder(src, padded, r, r, r, r, cv::BORDER_WRAP);
    cv::boxFilter(padded, out, CV_32F, cv::Size(window, window));
    return out(cv::Rect(r, r, src.cols, src.rows)).clone();
}

struct Reference {
    cv::Mat lum, mean, var;
};

struct Pair {
    std::size_t reference = 0;  // index into the references
    std::size_t view = 0;       // index into the luminance cache
    glm::vec2 d{0.f};           // t(wo_view) - t(wo_reference): pixels per texel of height
    float length = 0.f;         // |d|
    float view_theta = 0.f;
    int view_id = 0;            // pairs of the same view direction (other lights) share it
};

}  // namespace

FallbackRange fallback_height_range(int width, int height, float fraction) {
    FallbackRange f;
    f.top = fraction * float(std::min(width, height));
    f.explanation = fmt("the fallback range 0:%.2f, %.3g of the %.0f texel window side, from the "
                        "reference plane up",
                        f.top, fraction, double(std::min(width, height)));
    return f;
}

HeightEstimate estimate_height_range(const btf::SampleSource& source, const HeightEstimateOptions& o) {
    HeightEstimate est;
    const int full_w = source.width, full_h = source.height;
    const int win = std::max(3, o.window | 1);

    // The pixels every sample holds. Masks mark what a rectified capture did not see; a window
    // that touches such a pixel in either view is not compared.
    cv::Mat valid_full(full_h, full_w, CV_32F, cv::Scalar(1.f));
    if (!source.masks.empty())
        for (const ValidityMask& m : source.masks)
            if (m.size() == static_cast<std::size_t>(full_w) * full_h)
                for (int y = 0; y < full_h; ++y)
                    for (int x = 0; x < full_w; ++x)
                        if (!m[static_cast<std::size_t>(y) * full_w + x])
                            valid_full.at<float>(y, x) = 0.f;
    cv::Mat valid_u8;
    valid_full.convertTo(valid_u8, CV_8U);
    const cv::Rect bounds = cv::boundingRect(valid_u8);
    if (bounds.width < 2 * win || bounds.height < 2 * win) {
        est.explanation = fmt("the valid window (%.0fx%.0f pixels) is too small to compare %.0fx%.0f "
                              "pixel windows",
                              bounds.width, bounds.height, win, win);
        return est;
    }
    // Everything below works on the bounding box of the valid pixels, the window the capture
    // actually holds: what lies outside it never enters a computation, and the result is the
    // same as for a capture of that box alone. A tileable set with pixels missing cannot wrap.
    const bool tileable =
        source.tileable && bounds == cv::Rect(0, 0, full_w, full_h);
    const int w = bounds.width, h = bounds.height;
    const cv::Mat valid = valid_full(bounds).clone();
    // 1 where a whole NCC window of valid pixels is centred (outside the image counts invalid
    // unless the set wraps).
    const cv::Mat window_ok = box_mean(valid, win, tileable) > 1.f - 1e-4f;  // CV_8U 0/255
    cv::Mat window_ok_f;
    window_ok.convertTo(window_ok_f, CV_32F, 1.0 / 255.0);

    // Reference per light: the sample of that light seen closest to the normal.
    std::map<std::tuple<int, int, int>, std::size_t> reference_of_light;
    auto light_key = [&](std::size_t k) {
        const glm::vec3& wi = source.directions[k].wi;
        return std::make_tuple(int(std::lround(wi.x * 1000)), int(std::lround(wi.y * 1000)),
                               int(std::lround(wi.z * 1000)));
    };
    for (std::size_t k = 0; k < source.size(); ++k) {
        auto [it, fresh] = reference_of_light.emplace(light_key(k), k);
        if (!fresh && source.directions[k].wo.z > source.directions[it->second].wo.z)
            it->second = k;
    }
    const float min_length = std::tan(o.min_view_theta * kDegToRad);
    const float cos_ref = std::cos(o.max_reference_theta * kDegToRad);
    struct Candidate {
        std::size_t ref, view;
        glm::vec2 d;
        float length;
    };
    std::vector<Candidate> all;
    for (std::size_t k = 0; k < source.size(); ++k) {
        const std::size_t r = reference_of_light[light_key(k)];
        if (r == k || source.directions[r].wo.z < cos_ref) continue;
        const glm::vec2 d = shift_of(source.directions[k].wo) - shift_of(source.directions[r].wo);
        const float len = std::sqrt(d.x * d.x + d.y * d.y);
        if (len < min_length) continue;
        all.push_back({r, k, d, len});
    }
    if (all.empty()) {
        est.explanation = fmt("no pair of views under the same light with parallax (a view within "
                              "%.0f deg of the normal and another %.0f deg or more from it)",
                              o.max_reference_theta, o.min_view_theta);
        return est;
    }

    // Pairs spread over the amount of parallax (half-octave bins of |d|), then evenly over each
    // bin (views and lights): every depth needs pairs whose shift suits it, so no bin may crowd
    // out another.
    std::map<int, std::vector<std::size_t>> bins;
    for (std::size_t i = 0; i < all.size(); ++i)
        bins[static_cast<int>(std::floor(2.f * std::log2(all[i].length)))].push_back(i);
    std::map<int, std::size_t> quota;
    for (std::size_t total = 0, level = 1; total < std::size_t(o.max_pairs); ++level) {
        bool grew = false;
        for (auto& [b, members] : bins)
            if (quota[b] < members.size() && quota[b] < level && total < std::size_t(o.max_pairs)) {
                ++quota[b];
                ++total;
                grew = true;
            }
        if (!grew) break;
    }
    std::vector<Candidate> chosen;
    for (auto& [b, members] : bins)
        for (std::size_t i = 0; i < quota[b]; ++i)
            chosen.push_back(all[members[(2 * i + 1) * members.size() / (2 * quota[b])]]);

    // Luminance of every sample involved, decoded once.
    std::map<std::size_t, std::size_t> slot;
    std::vector<std::size_t> decode_list;
    for (const Candidate& c : chosen)
        for (std::size_t k : {c.ref, c.view})
            if (slot.emplace(k, decode_list.size()).second) decode_list.push_back(k);
    std::vector<cv::Mat> lum(decode_list.size());
    parallel_for(decode_list.size(), o.threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) lum[i] = luminance(source, decode_list[i])(bounds).clone();
    });
    std::map<std::size_t, std::size_t> ref_slot;
    std::vector<Reference> refs;
    std::vector<Pair> pairs;
    for (const Candidate& c : chosen) {
        auto [it, fresh] = ref_slot.emplace(c.ref, refs.size());
        if (fresh) {
            Reference r;
            r.lum = lum[slot[c.ref]];
            r.mean = box_mean(r.lum, win, tileable);
            r.var = box_mean(r.lum.mul(r.lum), win, tileable) - r.mean.mul(r.mean);
            refs.push_back(std::move(r));
        }
        pairs.push_back({it->second, slot[c.view], c.d, c.length,
                         std::acos(std::clamp(source.directions[c.view].wo.z, -1.f, 1.f)) /
                             kDegToRad,
                         0});
    }
    {
        std::map<std::pair<int, int>, int> ids;
        for (Pair& p : pairs)
            p.view_id = ids.emplace(std::make_pair(int(std::lround(p.d.x * 1000)),
                                                   int(std::lround(p.d.y * 1000))),
                                    int(ids.size()))
                            .first->second;
    }
    est.pairs = pairs.size();

    // Candidate heights: a quarter texel apart near h = 0, a fixed fraction of |h| further out.
    const float side_w = float(bounds.width), side_h = float(bounds.height);
    float limit = o.max_height_fraction * std::min(side_w, side_h);
    if (o.max_abs_height > 0.f) limit = std::min(limit, o.max_abs_height);
    std::vector<float> positive{0.f};
    while (true) {
        const float next = positive.back() + std::max(o.step, o.relative_step * positive.back());
        if (next > limit + 1e-4f) break;
        positive.push_back(next);
    }
    // Whether pair p can test height z at all: its shifted overlap keeps enough of the window
    // (a tileable set: the shift stays below half a period, beyond which it aliases).
    auto overlaps = [&](const Pair& p, float z) {
        const float sx = std::abs(z * p.d.x), sy = std::abs(z * p.d.y);
        if (tileable) return sx <= 0.5f * float(w) && sy <= 0.5f * float(h);
        const float ow = side_w - sx, oh = side_h - sy;
        return ow >= float(2 * win) && oh >= float(2 * win) &&
               ow * oh >= o.min_overlap * side_w * side_h;
    };
    auto testable = [&](float z) {
        int n = 0;
        for (const Pair& p : pairs) n += overlaps(p, z);
        return n >= o.min_pairs;
    };
    // Keep the contiguous run of candidates that enough pairs can test.
    std::size_t reach = 0;
    while (reach + 1 < positive.size() && testable(positive[reach + 1]) &&
           testable(-positive[reach + 1]))
        ++reach;
    positive.resize(reach + 1);
    std::vector<float> heights;
    for (std::size_t i = positive.size(); i-- > 1;) heights.push_back(-positive[i]);
    heights.insert(heights.end(), positive.begin(), positive.end());
    const int count = static_cast<int>(heights.size());
    est.searched_bottom = heights.front();
    est.searched_top = heights.back();
    if (count < 3) {
        est.explanation = fmt("the %.0fx%.0f window is too small for the parallax of its %.0f view "
                              "pairs (no candidate height beyond 0 keeps enough overlap)",
                              side_w, side_h, double(pairs.size()));
        return est;
    }
    auto local_step = [&](int c) {
        const int lo = std::max(0, c - 1), hi = std::min(count - 1, c + 1);
        return (heights[hi] - heights[lo]) / float(hi - lo);
    };

    // Per pair, per reference pixel: the candidate of best NCC among those the pair can test
    // there. Each pair is scored on its own curve only, so pairs of different obliquity (whose
    // NCC levels differ: appearance changes more with a larger angle) are never compared with
    // each other; they meet in the per-pixel consensus below.
    struct PairPeak {
        cv::Mat height;  // CV_32F, NaN where the pair found no interior peak
        cv::Mat score;   // CV_32F, the peak's NCC
    };
    std::vector<PairPeak> peaks(pairs.size());
    std::vector<float> pair_reach(pairs.size(), 0.f);  // the deepest |h| each pair tests
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const int border = tileable ? cv::BORDER_WRAP : cv::BORDER_CONSTANT;
    parallel_for(pairs.size(), o.threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const Pair& p = pairs[i];
            const Reference& r = refs[p.reference];
            cv::Mat best_s(h, w, CV_32F, cv::Scalar(-2.f));
            cv::Mat best_c(h, w, CV_32S, cv::Scalar(-1));
            cv::Mat left_ok = cv::Mat::zeros(h, w, CV_8U), right_ok = cv::Mat::zeros(h, w, CV_8U);
            cv::Mat prev_ok = cv::Mat::zeros(h, w, CV_8U);
            for (int c = 0; c < count; ++c) {
                const float z = heights[static_cast<std::size_t>(c)];
                if (!overlaps(p, z)) {
                    prev_ok.setTo(0);
                    continue;
                }
                pair_reach[i] = std::max(pair_reach[i], std::abs(z));
                // warped(q) = view(q - z d): the view's pixel that sees what the reference sees
                // at q, if that point lies at height z.
                const cv::Matx23f m(1.f, 0.f, -z * p.d.x, 0.f, 1.f, -z * p.d.y);
                cv::Mat warped, reach_ok;
                cv::warpAffine(lum[p.view], warped, m, lum[p.view].size(),
                               cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
                // The shifted window must lie inside the view's valid pixels too: the bilinear
                // lookup of the 0/1 window map is 1 only where every pixel it reads is.
                cv::warpAffine(window_ok_f, reach_ok, m, window_ok_f.size(),
                               cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
                const cv::Mat ok = (reach_ok > 1.f - 1e-4f) & window_ok;
                const cv::Mat mean = box_mean(warped, win, tileable);
                const cv::Mat var = box_mean(warped.mul(warped), win, tileable) - mean.mul(mean);
                const cv::Mat cross = box_mean(warped.mul(r.lum), win, tileable) - mean.mul(r.mean);
                cv::Mat den;
                cv::sqrt(cv::max(var.mul(r.var), 1e-12), den);
                const cv::Mat ncc = cross / den;
                for (int y = 0; y < h; ++y) {
                    const float* s = ncc.ptr<float>(y);
                    const std::uint8_t* v = ok.ptr<std::uint8_t>(y);
                    float* bs = best_s.ptr<float>(y);
                    int* bc = best_c.ptr<int>(y);
                    std::uint8_t* lo = left_ok.ptr<std::uint8_t>(y);
                    std::uint8_t* ro = right_ok.ptr<std::uint8_t>(y);
                    std::uint8_t* po = prev_ok.ptr<std::uint8_t>(y);
                    for (int x = 0; x < w; ++x) {
                        if (bc[x] == c - 1 && c > 0) ro[x] = v[x];
                        if (v[x] && s[x] > bs[x]) {
                            bs[x] = s[x];
                            bc[x] = c;
                            lo[x] = po[x];
                            ro[x] = 0;
                        }
                        po[x] = v[x];
                    }
                }
            }
            // A peak at the end of what the pair could test there is no measurement.
            PairPeak& out = peaks[i];
            out.height = cv::Mat(h, w, CV_32F, cv::Scalar(nan));
            out.score = best_s;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const int c = best_c.at<int>(y, x);
                    if (c > 0 && c < count - 1 && left_ok.at<std::uint8_t>(y, x) &&
                        right_ok.at<std::uint8_t>(y, x) && best_s.at<float>(y, x) >= o.min_score)
                        out.height.at<float>(y, x) = heights[static_cast<std::size_t>(c)];
                }
        }
    });

    // Textured reference pixels: parallax cannot be seen on flat ones. Averaged over the
    // references (one per light) so that a shadow in one does not decide.
    cv::Mat contrast = cv::Mat::zeros(h, w, CV_32F);
    for (const Reference& r : refs) {
        cv::Mat sd;
        cv::sqrt(cv::max(r.var, 0.0), sd);
        contrast += sd / cv::max(r.mean, 1e-6);
    }
    contrast /= double(refs.size());

    // Per pixel: the consensus of the pairs. Two pairs agree when their peaks lie within the
    // sum of their tolerances (the candidate spacing, or `agree_shift` pixels of the pair's own
    // shift, whichever is larger: a pair with little parallax pins the height down loosely).
    // The largest agreeing group decides if it has `min_pairs` members; occluded or ambiguous
    // pairs (a view that sees another fibre in front, a window along an edge) scatter and lose.
    // The height is the group's mean weighted by |d|^2 (the precision of each pair).
    auto spacing_at = [&](float z) {
        const auto it = std::lower_bound(heights.begin(), heights.end(), z - 1e-5f);
        return local_step(static_cast<int>(it - heights.begin()));
    };
    std::vector<std::pair<float, float>> votes;  // height, half its candidate spacing
    std::size_t considered = 0;
    struct Peak {
        float z, tol, weight;
        int view;
        glm::vec2 dir;
    };
    const float min_sin = std::sin(o.min_direction_spread * kDegToRad);
    std::vector<Peak> found;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!window_ok.at<std::uint8_t>(y, x)) continue;
            ++considered;
            if (contrast.at<float>(y, x) < o.min_contrast) continue;
            found.clear();
            for (std::size_t i = 0; i < pairs.size(); ++i) {
                const float z = peaks[i].height.at<float>(y, x);
                if (std::isnan(z)) continue;
                found.push_back({z, std::max(spacing_at(z), o.agree_shift / pairs[i].length),
                                 pairs[i].length * pairs[i].length, pairs[i].view_id,
                                 pairs[i].d / pairs[i].length});
            }
            if (found.size() < std::size_t(o.min_pairs)) continue;
            // Agreement counts distinct views, and needs shifts in different directions: pairs
            // of one view under several lights share its ambiguities (a repetitive pile matches
            // at a wrong shift in every light alike), and shifts along one line cannot tell
            // the right match from one along an edge or a row of fibres.
            std::size_t best_n = 0;
            float best_z = 0.f;
            std::vector<int> views;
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
            if (best_n < std::size_t(o.min_pairs)) continue;
            votes.emplace_back(best_z, 0.5f * spacing_at(best_z));
        }
    float largest_shift = 0.f;
    for (std::size_t i = 0; i < pairs.size(); ++i)
        largest_shift = std::max(largest_shift, pair_reach[i] * pairs[i].length);
    est.textured_fraction = considered ? double(votes.size()) / double(considered) : 0.0;
    const std::string searched =
        fmt("%.0f view pairs (views at %.0f-%.0f deg) under shared lights, candidate heights "
            "%.2f:",
            double(pairs.size()),
            double(std::min_element(pairs.begin(), pairs.end(),
                                    [](const Pair& a, const Pair& b) {
                                        return a.view_theta < b.view_theta;
                                    })->view_theta),
            double(std::max_element(pairs.begin(), pairs.end(),
                                    [](const Pair& a, const Pair& b) {
                                        return a.view_theta < b.view_theta;
                                    })->view_theta),
            est.searched_bottom) +
        fmt("%.2f", est.searched_top) +
        fmt(" (each pair while its overlap keeps %.0f%% of the window: shifts up to %.1f px)",
            100.0 * o.min_overlap, largest_shift);
    if (votes.size() < std::max<std::size_t>(16, considered / 50)) {
        est.explanation =
            "parallax between " + searched +
            fmt(": too little texture with a confident match (%.0f views agreeing, each at NCC "
                ">= %.2f, on %.1f%% of the pixels)",
                double(o.min_pairs), o.min_score, 100.0 * est.textured_fraction);
        return est;
    }
    std::sort(votes.begin(), votes.end());
    auto at = [&](float q) {
        return votes[std::min(votes.size() - 1,
                              static_cast<std::size_t>(q * float(votes.size() - 1) + 0.5f))];
    };
    est.found = true;
    // Pad by half a candidate step: the per-pixel heights are quantised to it.
    const auto lo_vote = at(o.percentile), hi_vote = at(1.f - o.percentile);
    const float low = lo_vote.first - lo_vote.second;
    const float high = hi_vote.first + hi_vote.second;
    est.visible_bottom = low;
    est.visible_top = high;
    est.visible_median = at(0.5f).first;
    est.explanation = "parallax between " + searched +
                      fmt(": %.0f or more views agreeing on %.0f%% of the pixels",
                          double(o.min_pairs), 100.0 * est.textured_fraction) +
                      fmt(" put the visible surface between %.2f and %.2f texels (median %.2f)", low,
                          high, est.visible_median) +
                      fmt(" (%.0f%%-%.0f%% percentiles); the layers reach %.2f texels beyond it",
                          100.0 * o.percentile, 100.0 * (1.0 - o.percentile), o.margin);
    est.bottom = low - o.margin;
    est.top = high + o.margin;
    if (o.stop_at_reference_plane) {
        // Captures are rectified to the plane the sample lies on: a surface seen above it has
        // nothing below it (and one seen below, nothing above). The margin stops at h = 0;
        // where the measured surface itself dips a little below (noise of the votes), the range
        // keeps what was measured.
        // Less than a candidate step across h = 0 is h = 0 at the estimate's resolution (the
        // half-step pad for quantisation alone can put it there).
        const float bottom = est.bottom, top = est.top;
        const float lo = low < 0.f && low > -o.step ? 0.f : low;
        const float hi = high > 0.f && high < o.step ? 0.f : high;
        if (hi > 0.f && lo > -o.margin) est.bottom = std::max(est.bottom, std::min(lo, 0.f));
        if (lo < 0.f && hi < o.margin) est.top = std::min(est.top, std::max(hi, 0.f));
        if (est.bottom != bottom || est.top != top)
            est.explanation += ", but not past the reference plane h = 0";
    }
    return est;
}

LayerChoice choose_layer_count(float bottom, float top, int max_layers) {
    LayerChoice c;
    const float thickness = top - bottom;
    if (!(thickness >= 0.5f)) {
        c.layers = 1;
        c.explanation =
            fmt("1 layer: the range is %.2f texels thick, less than the half texel a "
                "second layer needs to show parallax of its own",
                double(std::max(thickness, 0.f)));
        return c;
    }
    c.layers = std::clamp(1 + static_cast<int>(std::ceil(4.f * thickness - 1e-3f)), 2, max_layers);
    c.explanation = fmt("%.0f layers: %.2f texels of thickness, a layer per quarter texel plus one",
                        double(c.layers), double(thickness)) +
                    fmt(" (spacing %.2f texels), at most %.0f",
                        double(thickness / float(c.layers - 1)), double(max_layers));
    return c;
}

LayerPlacement place_layers_over_ground(float bottom, float top, int layers) {
    LayerPlacement p;
    const float spacing = layers > 1 ? (top - bottom) / float(layers - 1) : 0.f;
    if (layers >= 3 && bottom > 0.f && bottom > spacing) {
        p.heights = layer_heights(bottom, top, layers - 1);
        p.heights.push_back(0.f);
        p.on_ground = true;
        p.explanation = fmt("the bottom layer on the reference plane (h = 0), the ground seen "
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
