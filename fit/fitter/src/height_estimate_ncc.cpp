// The height estimate's two NCC passes: every pair's best candidate per reference pixel, first
// on `window` windows over every candidate, then on small windows within a band.
#include "height_estimate_stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include <lvst/io/parallel.hpp>

namespace lvst::fit::height_search {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// A pair's running best candidate per pixel over the candidates tested so far, and whether the
// candidates on both sides of it could be tested (a peak on the edge is no measurement).
struct BestCandidate {
    cv::Mat score;              // CV_32F, -2 before any candidate
    cv::Mat index;              // CV_32S, -1 before any candidate
    cv::Mat left_ok, right_ok;  // CV_8U
    cv::Mat prev_ok;            // CV_8U: the previous candidate was tested
    BestCandidate(int h, int w)
        : score(h, w, CV_32F, cv::Scalar(-2.f)),
          index(h, w, CV_32S, cv::Scalar(-1)),
          left_ok(cv::Mat::zeros(h, w, CV_8U)),
          right_ok(cv::Mat::zeros(h, w, CV_8U)),
          prev_ok(cv::Mat::zeros(h, w, CV_8U)) {}
};

// Takes pair p and candidate z; gives the NCC of the reference's windows with the view shifted
// back by z d, and `ok` (CV_8U) where both windows lie inside the valid pixels.
cv::Mat window_ncc(const HeightSearch& search, const Pair& p, float z, cv::Mat& ok) {
    const ValidRegion& region = search.region;
    const Reference& ref = search.refs[p.reference];
    const cv::Mat& view = search.lum[p.view];
    const int border = region.tileable ? cv::BORDER_WRAP : cv::BORDER_CONSTANT;
    // warped(q) = view(q - z d): the view's pixel that sees what the reference sees at q, if
    // that point lies at height z.
    const cv::Matx23f m(1.f, 0.f, -z * p.d.x, 0.f, 1.f, -z * p.d.y);
    cv::Mat warped, reach_ok;
    cv::warpAffine(view, warped, m, view.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
    // The shifted window must lie inside the view's valid pixels too: the bilinear lookup of
    // the 0/1 window map is 1 only where every pixel it reads is.
    cv::warpAffine(region.window_ok_f, reach_ok, m, region.window_ok_f.size(),
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
    ok = (reach_ok > 1.f - 1e-4f) & region.window_ok;
    const int window = search.win;
    const cv::Mat mean = box_mean(warped, window, region.tileable);
    const cv::Mat var = box_mean(warped.mul(warped), window, region.tileable) - mean.mul(mean);
    const cv::Mat cross =
        box_mean(warped.mul(ref.lum), window, region.tileable) - mean.mul(ref.mean);
    cv::Mat den;
    cv::sqrt(cv::max(var.mul(ref.var), 1e-12), den);
    return cross / den;
}

// Takes candidate c's NCC and where it was tested; updates the running best per pixel.
void keep_best(BestCandidate& best, const cv::Mat& ncc, const cv::Mat& ok, int c) {
    for (int y = 0; y < ncc.rows; ++y) {
        const float* s = ncc.ptr<float>(y);
        const std::uint8_t* v = ok.ptr<std::uint8_t>(y);
        float* bs = best.score.ptr<float>(y);
        int* bc = best.index.ptr<int>(y);
        std::uint8_t* lo = best.left_ok.ptr<std::uint8_t>(y);
        std::uint8_t* ro = best.right_ok.ptr<std::uint8_t>(y);
        std::uint8_t* po = best.prev_ok.ptr<std::uint8_t>(y);
        for (int x = 0; x < ncc.cols; ++x) {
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

// Takes pair i; gives its interior peaks of NCC >= `min_score` over the candidates it can test
// within [z_min, z_max], and raises pair_reach to the deepest |h| it tested.
PairPeak best_window_heights(const HeightSearch& search, std::size_t i, float z_min, float z_max,
                             float& pair_reach) {
    const HeightSearchTuning& o = *search.tuning;
    const int w = search.region.w, h = search.region.h;
    const int count = static_cast<int>(search.heights.size());
    const Pair& p = search.pairs[i];
    BestCandidate best(h, w);
    for (int c = 0; c < count; ++c) {
        const float z = search.heights[static_cast<std::size_t>(c)];
        if (!pair_can_test(p, z, search.region, search.win, o.min_overlap) || z < z_min ||
            z > z_max) {
            best.prev_ok.setTo(0);
            continue;
        }
        pair_reach = std::max(pair_reach, std::abs(z));
        cv::Mat ok;
        const cv::Mat ncc = window_ncc(search, p, z, ok);
        keep_best(best, ncc, ok, c);
    }
    // A peak at the end of what the pair could test there is no measurement.
    PairPeak out;
    out.height = cv::Mat(h, w, CV_32F, cv::Scalar(kNaN));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int c = best.index.at<int>(y, x);
            if (c > 0 && c < count - 1 && best.left_ok.at<std::uint8_t>(y, x) &&
                best.right_ok.at<std::uint8_t>(y, x) && best.score.at<float>(y, x) >= o.min_score)
                out.height.at<float>(y, x) = search.heights[static_cast<std::size_t>(c)];
        }
    return out;
}

// Takes the pairs of the near-normal group (or of the others); fills their peaks over the
// candidates within [z_min, z_max]. Each pair is judged on its own NCC curve: pairs of
// different obliquity have different NCC levels.
void window_peaks(const HeightSearch& search, bool near_normal_group, float z_min, float z_max,
                  std::vector<PairPeak>& peaks, std::vector<float>& pair_reach) {
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < search.pairs.size(); ++i)
        if ((search.pairs[i].group == 0) == near_normal_group) todo.push_back(i);
    parallel_for(todo.size(), search.threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t j = b; j < e; ++j) {
            const std::size_t i = todo[j];
            peaks[i] = best_window_heights(search, i, z_min, z_max, pair_reach[i]);
        }
    });
}

// Takes the near-normal group's map; widens its 1%-99% heights by `oblique_search_margin` of
// their spread (at least 2 texels), or leaves [z_min, z_max] open with fewer than 16 heights.
void oblique_search_band(const cv::Mat& near_normal, float margin, float& z_min, float& z_max) {
    std::vector<float> found_heights;
    for (int y = 0; y < near_normal.rows; ++y)
        for (int x = 0; x < near_normal.cols; ++x)
            if (!std::isnan(near_normal.at<float>(y, x)))
                found_heights.push_back(near_normal.at<float>(y, x));
    if (found_heights.size() < 16) return;
    std::sort(found_heights.begin(), found_heights.end());
    const float lo = found_heights[found_heights.size() / 100];
    const float hi = found_heights[found_heights.size() - 1 - found_heights.size() / 100];
    const float widen = std::max(2.f, margin * (hi - lo));
    z_min = lo - widen;
    z_max = hi + widen;
}

int wrap(int i, int n) { return ((i % n) + n) % n; }

// Bilinear lookup at (x, y); false where a tap falls outside a non-tileable image.
bool bilinear(const cv::Mat& img, float x, float y, bool tileable, int w, int h, float& out) {
    const float fx = std::floor(x), fy = std::floor(y);
    int x0 = int(fx), y0 = int(fy), x1 = x0 + 1, y1 = y0 + 1;
    if (tileable) {
        x0 = wrap(x0, w), x1 = wrap(x1, w), y0 = wrap(y0, h), y1 = wrap(y1, h);
    } else if (x0 < 0 || y0 < 0 || x1 >= w || y1 >= h) {
        return false;
    }
    const float ax = x - fx, ay = y - fy;
    const float top = img.at<float>(y0, x0) + ax * (img.at<float>(y0, x1) - img.at<float>(y0, x0));
    const float bot = img.at<float>(y1, x0) + ax * (img.at<float>(y1, x1) - img.at<float>(y1, x0));
    out = top + ay * (bot - top);
    return true;
}

// What the refining pass reads for one pair.
struct FineWindow {
    const HeightSearch& search;
    const Pair& p;
    const cv::Mat& ref;
    const cv::Mat& view;
    const cv::Mat& inside_f;  // CV_32F 1 where a whole small window of valid pixels is centred
    int r;                    // the small window's half side
    int n_px;                 // its pixel count
};

// Takes pixel (x, y) and its first-pass height z0; gives the interior NCC peak of the pair's
// small windows within the band around z0, NaN where there is none of NCC >= `min_score`.
// `ref_px` and `view_px` are scratch of n_px values.
float fine_match(const FineWindow& f, int x, int y, float z0, std::vector<float>& ref_px,
                 std::vector<float>& view_px) {
    const HeightSearchTuning& o = *f.search.tuning;
    const std::vector<float>& heights = f.search.heights;
    const bool tileable = f.search.region.tileable;
    const int w = f.search.region.w, h = f.search.region.h, r = f.r, n_px = f.n_px;
    const float half = std::max(o.refine_band, o.refine_relative_band * std::abs(z0));
    double rs = 0.0, rss = 0.0;
    for (int k = 0, dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx, ++k) {
            const int yy = tileable ? wrap(y + dy, h) : y + dy;
            const int xx = tileable ? wrap(x + dx, w) : x + dx;
            ref_px[std::size_t(k)] = f.ref.at<float>(yy, xx);
            rs += ref_px[std::size_t(k)];
            rss += double(ref_px[std::size_t(k)]) * ref_px[std::size_t(k)];
        }
    const double rmean = rs / n_px, rvar = rss / n_px - rmean * rmean;
    auto lo_it = std::lower_bound(heights.begin(), heights.end(), z0 - half - 1e-4f);
    auto hi_it = std::upper_bound(heights.begin(), heights.end(), z0 + half + 1e-4f);
    int best_c = -1;
    float best_s = -2.f;
    bool best_left = false, best_right = false, prev_ok = false;
    for (auto it = lo_it; it != hi_it; ++it) {
        const int c = int(it - heights.begin());
        const float z = *it;
        bool ok = pair_can_test(f.p, z, f.search.region, f.search.win, o.min_overlap);
        const float sx = float(x) - z * f.p.d.x, sy = float(y) - z * f.p.d.y;
        float in_view = 0.f;
        ok = ok && bilinear(f.inside_f, sx, sy, tileable, w, h, in_view) && in_view > 1.f - 1e-4f;
        double vs = 0.0, vss = 0.0, cross = 0.0;
        for (int k = 0, dy = -r; ok && dy <= r; ++dy)
            for (int dx = -r; ok && dx <= r; ++dx, ++k) {
                float v = 0.f;
                ok = bilinear(f.view, sx + float(dx), sy + float(dy), tileable, w, h, v);
                view_px[std::size_t(k)] = v;
                vs += v;
                vss += double(v) * v;
                cross += double(v) * ref_px[std::size_t(k)];
            }
        if (best_c == c - 1 && c > 0) best_right = ok;
        if (ok) {
            const double vmean = vs / n_px, vvar = vss / n_px - vmean * vmean;
            const double ncc =
                (cross / n_px - vmean * rmean) / std::sqrt(std::max(vvar * rvar, 1e-12));
            if (float(ncc) > best_s) {
                best_s = float(ncc);
                best_c = c;
                best_left = prev_ok && it != lo_it;
                best_right = false;
            }
        }
        prev_ok = ok;
    }
    // An interior peak of the band, as in the first pass.
    if (best_c > 0 && best_left && best_right && best_s >= o.min_score)
        return heights[static_cast<std::size_t>(best_c)];
    return kNaN;
}

}  // namespace

cv::Mat box_mean(const cv::Mat& src, int window, bool tileable) {
    cv::Mat out;
    if (!tileable) {
        cv::boxFilter(src, out, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true,
                      cv::BORDER_CONSTANT);
        return out;
    }
    // cv::boxFilter has no wrapping border, so the image is padded first.
    const int r = window / 2;
    cv::Mat padded;
    cv::copyMakeBorder(src, padded, r, r, r, r, cv::BORDER_WRAP);
    cv::boxFilter(padded, out, CV_32F, cv::Size(window, window));
    return out(cv::Rect(r, r, src.cols, src.rows)).clone();
}

std::vector<cv::Mat> coarse_height_maps(const HeightSearch& search,
                                        std::vector<float>& pair_reach) {
    // The near-normal group searches every candidate; the oblique groups see the same surface
    // from aside, so they search only the heights it found (docs/fitting.md, Height estimate).
    const std::vector<ReferenceView>& groups = search.groups;
    std::vector<PairPeak> coarse_peaks(search.pairs.size());
    const float inf = std::numeric_limits<float>::infinity();
    const bool have_normal = !groups.empty() && groups.front().max_angle_cos <= -1.f;
    std::vector<cv::Mat> maps(groups.size());
    float oblique_min = -inf, oblique_max = inf;
    if (have_normal) {
        window_peaks(search, true, -inf, inf, coarse_peaks, pair_reach);
        maps[0] = consensus(search, coarse_peaks, 0);
        oblique_search_band(maps[0], search.tuning->oblique_search_margin, oblique_min,
                            oblique_max);
    } else {
        // No view near the normal (a set of random directions): group 0 is an oblique
        // reference with nothing to narrow its search, so its pairs search every candidate.
        window_peaks(search, true, -inf, inf, coarse_peaks, pair_reach);
    }
    window_peaks(search, false, oblique_min, oblique_max, coarse_peaks, pair_reach);
    for (std::size_t g = have_normal ? 1 : 0; g < groups.size(); ++g)
        maps[g] = consensus(search, coarse_peaks, int(g));
    return maps;
}

int refine_window_side(const HeightSearch& search) {
    return std::max(3, search.tuning->refine_window | 1);
}

bool refines(const HeightSearch& search) { return refine_window_side(search) < search.win; }

void refine_height_maps(const HeightSearch& search, std::vector<cv::Mat>& maps) {
    // Pixel by pixel: each tests only the ~10 candidates of its band, so NCC is computed
    // directly on its small window (a pass over whole images per candidate would cost as much
    // as the first pass for a tenth of the candidates).
    const ValidRegion& region = search.region;
    const int w = region.w, h = region.h;
    const int fine_win = refine_window_side(search);
    const cv::Mat inside = box_mean(region.valid, fine_win, region.tileable) > 1.f - 1e-4f;
    cv::Mat inside_f;
    inside.convertTo(inside_f, CV_32F, 1.0 / 255.0);
    std::vector<PairPeak> fine_peaks(search.pairs.size());
    parallel_for(search.pairs.size(), search.threads, 1, [&](std::size_t b, std::size_t e) {
        std::vector<float> ref_px(static_cast<std::size_t>(fine_win * fine_win)),
            view_px(ref_px.size());
        for (std::size_t i = b; i < e; ++i) {
            const Pair& p = search.pairs[i];
            const cv::Mat& band_of = maps[static_cast<std::size_t>(p.group)];
            const FineWindow f{search,
                               p,
                               search.refs[p.reference].lum,
                               search.lum[p.view],
                               inside_f,
                               fine_win / 2,
                               fine_win * fine_win};
            cv::Mat out(h, w, CV_32F, cv::Scalar(kNaN));
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const float z0 = band_of.at<float>(y, x);
                    if (std::isnan(z0) || !inside.at<std::uint8_t>(y, x)) continue;
                    out.at<float>(y, x) = fine_match(f, x, y, z0, ref_px, view_px);
                }
            fine_peaks[i].height = std::move(out);
        }
    });
    for (std::size_t g = 0; g < search.groups.size(); ++g) {
        const cv::Mat fine = consensus(search, fine_peaks, int(g));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (!std::isnan(fine.at<float>(y, x)))
                    maps[g].at<float>(y, x) = fine.at<float>(y, x);
    }
}

}  // namespace lvst::fit::height_search
