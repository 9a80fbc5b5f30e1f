#include <lvst/fit/outlier_screen.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <lvst/fit/baselines.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/text_format.hpp>

namespace lvst::fit {
namespace {

using lvst::io::format_text;

using Clock = std::chrono::steady_clock;

// Rec. 709 luminance of linear RGB.
float luminance(const float* p) { return 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]; }

double median_of(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2 == 1) return *mid;
    return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// Samples grouped by view direction (equal to 1e-5), in order of first appearance.
std::vector<std::vector<std::size_t>> group_by_view(const btf::SampleSource& s) {
    std::map<std::tuple<long, long, long>, std::size_t> index;
    std::vector<std::vector<std::size_t>> groups;
    for (std::size_t k = 0; k < s.size(); ++k) {
        const glm::vec3 wo = s.directions[k].wo;
        const auto key = std::make_tuple(std::lround(wo.x * 1e5), std::lround(wo.y * 1e5),
                                         std::lround(wo.z * 1e5));
        const auto [it, fresh] = index.emplace(key, groups.size());
        if (fresh) groups.emplace_back();
        groups[it->second].push_back(k);
    }
    return groups;
}

struct ViewResult {
    std::vector<double> log_mean;  // per sample of the group
    std::vector<double> shift;     // per sample of the group (texels; 0 when not checked)
};

// Decodes one view's samples, their mean luminance and, with 3 or more, each one's shift
// against the median of its nearest lights.
ViewResult screen_view(const btf::SampleSource& s, const std::vector<std::size_t>& group,
                       const OutlierScreenOptions& o) {
    const int w = s.width, h = s.height;
    const int cw = std::min(w, o.crop), ch = std::min(h, o.crop);
    const int x0 = (w - cw) / 2, y0 = (h - ch) / 2;
    const std::size_t texels = static_cast<std::size_t>(w) * h;
    ViewResult r;
    r.log_mean.assign(group.size(), 0.0);
    r.shift.assign(group.size(), 0.0);
    std::vector<cv::Mat> crops;  // filled in order (sized construction: GCC 12's false
    crops.reserve(group.size()); // -Wnull-dereference on cv::Mat's default constructor)
    constexpr std::size_t kBatch = 16;  // a batch decoder (UBO2014) reuses its factors over 16
    std::vector<float> rgb(kBatch * texels * 3);
    for (std::size_t b = 0; b < group.size(); b += kBatch) {
        const std::size_t n = std::min(kBatch, group.size() - b);
        s.decode_many(std::span<const std::size_t>(group).subspan(b, n),
                      std::span<float>(rgb).subspan(0, n * texels * 3));
        for (std::size_t i = 0; i < n; ++i) {
            const float* im = rgb.data() + i * texels * 3;
            double sum = 0;
            std::size_t count = 0;
            const ValidityMask* mask = s.masks.empty() ? nullptr : &s.masks[group[b + i]];
            for (std::size_t t = 0; t < texels; ++t) {
                if (mask && !mask->empty() && !(*mask)[t]) continue;
                const float y = luminance(im + 3 * t);
                if (std::isfinite(y)) {
                    sum += std::max(0.f, y);
                    ++count;
                }
            }
            // A black image has no brightness to compare: log of a tiny floor, so that a black
            // image among lit ones still counts as far darker.
            r.log_mean[b + i] = std::log(std::max(count ? sum / double(count) : 0.0, 1e-6));
            cv::Mat crop(ch, cw, CV_32F);
            for (int y = 0; y < ch; ++y)
                for (int x = 0; x < cw; ++x) {
                    const float v = luminance(
                        im + 3 * (static_cast<std::size_t>(y0 + y) * w + (x0 + x)));
                    crop.at<float>(y, x) = std::isfinite(v) ? v : 0.f;
                }
            crops.push_back(crop);
        }
    }
    if (group.size() < 3 || cw < 8 || ch < 8) return r;
    // Shifts are searched by normalised cross correlation of the frame's interior (the crop
    // less `reach` texels on each side) over the neighbour's crop: integer shifts up to reach.
    const int reach = std::min({o.max_search_texels, (cw - 8) / 2, (ch - 8) / 2});
    if (reach < 2) return r;
    const cv::Rect interior(reach, reach, cw - 2 * reach, ch - 2 * reach);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(o.registration_neighbours),
                                                group.size() - 1);
    std::vector<std::pair<float, std::size_t>> by_light;
    std::vector<cv::Point> shifts(k);
    std::vector<double> gain(k);
    cv::Mat score;
    for (std::size_t i = 0; i < group.size(); ++i) {
        const glm::vec3 wi = s.directions[group[i]].wi;
        by_light.clear();
        for (std::size_t j = 0; j < group.size(); ++j)
            if (j != i)
                by_light.push_back(
                    {glm::dot(wi - s.directions[group[j]].wi, wi - s.directions[group[j]].wi), j});
        std::partial_sort(by_light.begin(), by_light.begin() + static_cast<std::ptrdiff_t>(k),
                          by_light.end());
        // The frame's shift against each of its nearest lights. A misregistered frame is
        // shifted the same against all of them; shading and shadows that move with the light
        // shift it by as many different vectors as the lights differ.
        for (std::size_t n = 0; n < k; ++n) {
            cv::matchTemplate(crops[by_light[n].second], crops[i](interior), score,
                              cv::TM_CCOEFF_NORMED);
            cv::Point best;
            double top = 0;
            cv::minMaxLoc(score, nullptr, &top, nullptr, &best);
            gain[n] = top - double(score.at<float>(reach, reach));
            // Where the frame's content lies in the neighbour, minus where it would lie.
            shifts[n] = cv::Point(reach - best.x, reach - best.y);
        }
        // ... and undoing the shift must match every neighbour clearly better than the frame
        // as it is (a shadow edge that moved pulls the peak off zero for little gain).
        bool agree = true;
        for (std::size_t n = 0; n < k; ++n)
            agree = agree &&
                    std::max(std::abs(shifts[n].x - shifts[0].x),
                             std::abs(shifts[n].y - shifts[0].y)) <= o.max_shift_spread &&
                    gain[n] > o.min_ncc_gain;
        if (agree) r.shift[i] = std::hypot(double(shifts[0].x), double(shifts[0].y));
    }
    return r;
}

}  // namespace

OutlierScreen screen_outlier_samples(const btf::SampleSource& source,
                                     const OutlierScreenOptions& o, Progress* progress) {
    const auto t0 = Clock::now();
    OutlierScreen out;
    const std::size_t n = source.size();
    if (n == 0) return out;
    const auto groups = group_by_view(source);
    std::vector<double> log_mean(n, 0.0), shift(n, 0.0);
    std::atomic<std::size_t> done{0};
    if (progress) progress->begin("outlier screen", double(n));
    parallel_for(groups.size(), o.threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t g = b; g < e; ++g) {
            const ViewResult r = screen_view(source, groups[g], o);
            for (std::size_t i = 0; i < groups[g].size(); ++i) {
                log_mean[groups[g][i]] = r.log_mean[i];
                shift[groups[g][i]] = r.shift[i];
            }
            const std::size_t now = done += groups[g].size();
            if (progress) progress->update(double(now));
        }
    });

    // Brightness against the direction-space neighbours (the sample itself excluded).
    std::vector<double> deviation(n, 0.0);
    if (n > 2) {
        KnnOptions ko;
        ko.k = std::min<int>(o.neighbours + 1, static_cast<int>(n));
        ko.exact_d2 = -1.0;  // the sample itself is a neighbour like any other, dropped below
        const DirectionKnn knn(source.directions, ko);
        parallel_for(n, o.threads, 256, [&](std::size_t b, std::size_t e) {
            std::vector<double> v;
            for (std::size_t i = b; i < e; ++i) {
                v.clear();
                for (const DirectionKnn::Neighbour& nb : knn.query(source.directions[i]))
                    if (nb.index != i) v.push_back(log_mean[nb.index]);
                deviation[i] = v.empty() ? 0.0 : log_mean[i] - median_of(v);
            }
        });
    }
    std::vector<double> magnitude(n);
    for (std::size_t i = 0; i < n; ++i) magnitude[i] = std::abs(deviation[i]);
    const double sigma = 1.4826 * median_of(magnitude);
    const double brightness_limit =
        std::max(std::log(o.min_brightness_ratio), o.robust_sigmas * sigma);

    std::size_t bright = 0, dark = 0, shifted = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (std::abs(deviation[i]) > brightness_limit) {
            out.rejected.push_back({i, RejectedSample::Reason::Brightness, std::exp(deviation[i])});
            (deviation[i] > 0 ? bright : dark)++;
        } else if (shift[i] > o.max_shift_texels) {
            out.rejected.push_back({i, RejectedSample::Reason::Registration, shift[i]});
            ++shifted;
        } else {
            out.kept.push_back(i);
            out.kept_max_brightness_factor =
                std::max(out.kept_max_brightness_factor, std::exp(std::abs(deviation[i])));
            out.kept_max_shift = std::max(out.kept_max_shift, shift[i]);
        }
    }
    out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string tests =
        "brightness against the " + std::to_string(o.neighbours) +
        " nearest directions beyond x" + format_text("%.2f", std::exp(brightness_limit)) +
        ", shift against the " + std::to_string(o.registration_neighbours) +
        " nearest lights of the view beyond " + format_text("%.1f", o.max_shift_texels) +
        " texels; the kept differ from their neighbours by at most x" +
        format_text("%.2f", out.kept_max_brightness_factor) +
        (out.kept_max_shift > 0 ? ", a frame shifted alike by " +
                                      format_text("%.1f", out.kept_max_shift) + " texels"
                                : ", none shifted alike against its neighbours");
    if (out.rejected.empty()) {
        out.explanation = "none among " + std::to_string(n) + " samples (" + tests + "; " +
                          format_text("%.1f", out.seconds) + " s)";
    } else {
        out.explanation = std::to_string(out.rejected.size()) + " of " + std::to_string(n) +
                          " samples left out of the fit: " + std::to_string(bright) +
                          " brighter, " + std::to_string(dark) + " darker than their neighbours, " +
                          std::to_string(shifted) + " shifted (" + tests + "; " +
                          format_text("%.1f", out.seconds) + " s)";
    }
    if (progress) progress->end();
    return out;
}

}  // namespace lvst::fit
