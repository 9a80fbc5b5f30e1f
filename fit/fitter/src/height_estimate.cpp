#include <lvst/fit/height_estimate.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/parallel.hpp>

namespace lvst::fit {

namespace {

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, f, a, b, c);
    return buf;
}

glm::vec2 shift_of(const glm::vec3& wo) { return parallax_per_height(wo, 85.f); }

cv::Mat luminance(const btf::SampleSource& s, std::size_t k) {
    std::vector<float> rgb(static_cast<std::size_t>(s.width) * s.height * 3);
    s.decode(k, rgb);
    cv::Mat y(s.height, s.width, CV_32F);
    for (int r = 0; r < s.height; ++r)
        for (int c = 0; c < s.width; ++c) {
            const float* p = rgb.data() + (static_cast<std::size_t>(r) * s.width + c) * 3;
            y.at<float>(r, c) = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
        }
    return y;
}

struct Pair {
    cv::Mat reference, view;        // luminance
    cv::Mat view_mean, view_var;    // windowed statistics of `view`
    glm::vec2 relative_shift{0.f};  // t(wo_view) - t(wo_reference)
};

}  // namespace

HeightEstimate estimate_height_range(const btf::SampleSource& source, const HeightEstimateOptions& o) {
    HeightEstimate est;
    const int w = source.width, h = source.height;
    // Reference per light: the sample of that light seen closest to the normal.
    std::map<std::tuple<int, int, int>, std::size_t> reference;
    auto light_key = [&](std::size_t k) {
        const glm::vec3& wi = source.directions[k].wi;
        return std::make_tuple(int(std::lround(wi.x * 1000)), int(std::lround(wi.y * 1000)),
                               int(std::lround(wi.z * 1000)));
    };
    for (std::size_t k = 0; k < source.size(); ++k) {
        auto [it, fresh] = reference.emplace(light_key(k), k);
        if (!fresh && source.directions[k].wo.z > source.directions[it->second].wo.z)
            it->second = k;
    }
    const float cos_min = std::cos(o.min_view_theta * kDegToRad);
    std::vector<std::pair<std::size_t, std::size_t>> candidates;  // (reference, view)
    for (std::size_t k = 0; k < source.size(); ++k) {
        const std::size_t r = reference[light_key(k)];
        if (r == k || source.directions[k].wo.z > cos_min) continue;
        if (source.directions[r].wo.z < std::cos(20.f * kDegToRad))
            continue;  // no near-normal view
        candidates.emplace_back(r, k);
    }
    if (candidates.empty()) {
        est.explanation =
            "no pair of views under the same light with enough parallax "
            "(a view within 20 deg of the normal and one beyond " +
            fmt("%.0f deg)", o.min_view_theta);
        return est;
    }
    // Spread the pairs evenly over the set (deterministic).
    std::vector<std::pair<std::size_t, std::size_t>> chosen;
    const std::size_t want = std::min<std::size_t>(candidates.size(), std::size_t(o.max_pairs));
    for (std::size_t i = 0; i < want; ++i)
        chosen.push_back(candidates[i * candidates.size() / want]);

    const cv::Size win(o.window, o.window);
    std::vector<Pair> pairs(chosen.size());
    float largest_shift = 0.f;
    parallel_for(chosen.size(), o.threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            Pair& p = pairs[i];
            p.reference = luminance(source, chosen[i].first);
            p.view = luminance(source, chosen[i].second);
            cv::boxFilter(p.view, p.view_mean, CV_32F, win);
            cv::Mat sq;
            cv::boxFilter(p.view.mul(p.view), sq, CV_32F, win);
            p.view_var = sq - p.view_mean.mul(p.view_mean);
            p.relative_shift = shift_of(source.directions[chosen[i].second].wo) -
                               shift_of(source.directions[chosen[i].first].wo);
        }
    });
    for (const Pair& p : pairs)
        largest_shift = std::max(largest_shift, std::sqrt(p.relative_shift.x * p.relative_shift.x +
                                                          p.relative_shift.y * p.relative_shift.y));
    est.pairs = pairs.size();
    // Candidates: a tileable set wraps, so any shift can be compared; otherwise the shifts
    // must stay well inside the image.
    const float limit = source.tileable
                            ? o.max_abs_height
                            : std::min(o.max_abs_height, 0.25f * float(std::min(w, h)) /
                                                             std::max(largest_shift, 1e-3f));
    const int steps = std::max(1, static_cast<int>(std::floor(limit / o.step)));
    const int count = 2 * steps + 1;
    std::vector<cv::Mat> score(static_cast<std::size_t>(count));
    const int border = source.tileable ? cv::BORDER_WRAP : cv::BORDER_REFLECT;
    parallel_for(static_cast<std::size_t>(count), o.threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            const float height = (static_cast<int>(c) - steps) * o.step;
            cv::Mat total = cv::Mat::zeros(h, w, CV_32F);
            for (const Pair& p : pairs) {
                // view(x) ~ reference(x + h (t_view - t_reference))
                const cv::Matx23f m(1.f, 0.f, height * p.relative_shift.x, 0.f, 1.f,
                                    height * p.relative_shift.y);
                cv::Mat warped, mean, sq, cross;
                cv::warpAffine(p.reference, warped, m, p.reference.size(),
                               cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
                cv::boxFilter(warped, mean, CV_32F, win);
                cv::boxFilter(warped.mul(warped), sq, CV_32F, win);
                cv::boxFilter(warped.mul(p.view), cross, CV_32F, win);
                const cv::Mat var = sq - mean.mul(mean);
                cv::Mat den;
                cv::sqrt(cv::max(var.mul(p.view_var), 1e-12), den);
                cv::Mat ncc = (cross - mean.mul(p.view_mean)) / den;
                total += ncc;
            }
            score[c] = total / float(pairs.size());
        }
    });

    // Per pixel: the best candidate, if the match is confident and the pixel textured.
    const int margin =
        source.tileable ? o.window : o.window + static_cast<int>(std::ceil(limit * largest_shift));
    std::vector<float> votes;
    std::size_t considered = 0;
    cv::Mat contrast;
    {
        cv::Mat mean, sq;
        cv::boxFilter(pairs.front().reference, mean, CV_32F, win);
        cv::boxFilter(pairs.front().reference.mul(pairs.front().reference), sq, CV_32F, win);
        cv::sqrt(cv::max(sq - mean.mul(mean), 0.0), contrast);
        contrast /= cv::max(mean, 1e-6);
    }
    for (int y = margin; y < h - margin; ++y)
        for (int x = margin; x < w - margin; ++x) {
            ++considered;
            if (contrast.at<float>(y, x) < 0.02f) continue;  // flat: parallax cannot be seen
            int best = 0;
            float best_score = -2.f;
            for (int c = 0; c < count; ++c) {
                const float s = score[static_cast<std::size_t>(c)].at<float>(y, x);
                if (s > best_score) best_score = s, best = c;
            }
            if (best_score < o.min_score) continue;
            if (best == 0 || best == count - 1) continue;  // at the edge of the search: unreliable
            votes.push_back((best - steps) * o.step);
        }
    est.textured_fraction = considered ? double(votes.size()) / double(considered) : 0.0;
    if (votes.size() < std::max<std::size_t>(16, considered / 50)) {
        est.explanation =
            fmt("too little texture with a confident parallax match (%.1f%% of "
                "pixels over %.0f view pairs)",
                100.0 * est.textured_fraction, double(est.pairs));
        return est;
    }
    std::sort(votes.begin(), votes.end());
    auto at = [&](float q) {
        const std::size_t i = std::min(
            votes.size() - 1, static_cast<std::size_t>(q * float(votes.size() - 1) + 0.5f));
        return votes[i];
    };
    est.found = true;
    // Pad by half a candidate step: the per-pixel heights are quantised to it.
    const float low = at(o.percentile) - 0.5f * o.step;
    const float high = at(1.f - o.percentile) + 0.5f * o.step;
    est.visible_bottom = low;
    est.visible_top = high;
    est.explanation = fmt("parallax between %.0f view pairs under shared lights: per-pixel best "
                          "shifts on %.0f%% of the pixels",
                          double(est.pairs), 100.0 * est.textured_fraction) +
                      fmt(" put the visible surface between %.2f and %.2f texels", low, high) +
                      fmt(" (%.0f%%-%.0f%% percentiles); the layers reach %.2f texels beyond it",
                          100.0 * o.percentile, 100.0 * (1.0 - o.percentile), o.margin);
    est.bottom = low - o.margin;
    est.top = high + o.margin;
    if (o.stop_at_reference_plane) {
        // Captures are rectified to the plane the sample lies on: a surface seen above it has
        // nothing below it (and one seen below, nothing above). The margin stops at h = 0;
        // where the measured surface itself dips a little below (noise of the votes), the range
        // keeps what was measured.
        const float bottom = est.bottom, top = est.top;
        if (high > 0.f && low > -o.margin) est.bottom = std::max(est.bottom, std::min(low, 0.f));
        if (low < 0.f && high < o.margin) est.top = std::min(est.top, std::max(high, 0.f));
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

}  // namespace lvst::fit
