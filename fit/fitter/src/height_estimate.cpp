#include <lvst/fit/height_estimate.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <glm/geometric.hpp>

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
    int group = 0;
};

struct Pair {
    std::size_t reference = 0;  // index into the references
    std::size_t view = 0;       // index into the luminance cache
    glm::vec2 d{0.f};           // t(wo_view) - t(wo_reference): pixels per texel of height
    float length = 0.f;         // |d|
    float view_theta = 0.f;
    int view_id = 0;            // pairs of the same view direction (other lights) share it
    int group = 0;              // the reference view (pixels are compared within a group only)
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

    // Reference views. A point at height h seen at pixel q of a reference view r appears in
    // view k under the same light at q - h (t(wo_k) - t(wo_r)), whatever r is; so pairs can
    // measure the heights any view sees. The view nearest the normal sees the tops of standing
    // fibres and stalks; their shafts and the ground between them are what the oblique views
    // see, and the layers must hold those too. So besides the near-normal reference, views near
    // each `oblique_reference_thetas` at four azimuths are references, each paired with views
    // within `oblique_pair_angle` of it (appearance and occlusion change less between them).
    // Pixels are compared only within a reference view's group: only its pairs see the same
    // point at the same pixel.
    auto key_of = [](const glm::vec3& v) {
        return std::make_tuple(int(std::lround(v.x * 1000)), int(std::lround(v.y * 1000)),
                               int(std::lround(v.z * 1000)));
    };
    std::map<std::tuple<int, int, int>, glm::vec3> view_dirs;
    for (std::size_t k = 0; k < source.size(); ++k)
        view_dirs.emplace(key_of(source.directions[k].wo), source.directions[k].wo);
    struct ReferenceView {
        glm::vec3 wo;
        float max_angle_cos;  // pairs with views at most this far from it (cosine)
        int max_pairs;
    };
    std::vector<ReferenceView> groups;
    {
        glm::vec3 normal_most(0.f, 0.f, -1.f);
        for (const auto& [key, v] : view_dirs)
            if (v.z > normal_most.z) normal_most = v;
        if (normal_most.z >= std::cos(o.max_reference_theta * kDegToRad))
            groups.push_back({normal_most, -1.f, o.max_pairs});
        for (float theta : o.oblique_reference_thetas)
            for (int quadrant = 0; quadrant < 4; ++quadrant) {
                const float phi = (45.f + 90.f * float(quadrant)) * kDegToRad;
                const glm::vec3 target(std::sin(theta * kDegToRad) * std::cos(phi),
                                       std::sin(theta * kDegToRad) * std::sin(phi),
                                       std::cos(theta * kDegToRad));
                glm::vec3 best(0.f);
                float best_cos = -2.f;
                for (const auto& [key, v] : view_dirs)
                    if (glm::dot(v, target) > best_cos) best_cos = glm::dot(v, target), best = v;
                // Only a view near the aim (the sampling may not reach that far), and one view
                // per group.
                if (best_cos < std::cos(15.f * kDegToRad)) continue;
                bool taken = false;
                for (const ReferenceView& g : groups)
                    taken |= glm::dot(g.wo, best) > std::cos(5.f * kDegToRad);
                if (!taken)
                    groups.push_back(
                        {best, std::cos(o.oblique_pair_angle * kDegToRad), o.max_oblique_pairs});
            }
    }
    const float min_length = std::tan(o.min_view_theta * kDegToRad);
    struct Candidate {
        std::size_t ref, view;
        glm::vec2 d;
        float length;
        int group;
    };
    std::vector<Candidate> chosen;
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const ReferenceView& G = groups[g];
        const auto ref_key = key_of(G.wo);
        // The reference sample of each light under which the reference view was taken.
        std::map<std::tuple<int, int, int>, std::size_t> reference_of_light;
        for (std::size_t k = 0; k < source.size(); ++k)
            if (key_of(source.directions[k].wo) == ref_key)
                reference_of_light.emplace(key_of(source.directions[k].wi), k);
        std::vector<Candidate> all;
        for (std::size_t k = 0; k < source.size(); ++k) {
            const auto it = reference_of_light.find(key_of(source.directions[k].wi));
            if (it == reference_of_light.end() || it->second == k) continue;
            const std::size_t r = it->second;
            if (glm::dot(source.directions[k].wo, G.wo) < G.max_angle_cos) continue;
            const glm::vec2 d =
                shift_of(source.directions[k].wo) - shift_of(source.directions[r].wo);
            const float len = std::sqrt(d.x * d.x + d.y * d.y);
            if (len < min_length) continue;
            all.push_back({r, k, d, len, int(g)});
        }
        // Pairs spread over the amount of parallax (half-octave bins of |d|), then evenly over
        // each bin (views and lights): every depth needs pairs whose shift suits it, so no bin
        // may crowd out another.
        std::map<int, std::vector<std::size_t>> bins;
        for (std::size_t i = 0; i < all.size(); ++i)
            bins[static_cast<int>(std::floor(2.f * std::log2(all[i].length)))].push_back(i);
        std::map<int, std::size_t> quota;
        for (std::size_t total = 0, level = 1; total < std::size_t(G.max_pairs); ++level) {
            bool grew = false;
            for (auto& [b, members] : bins)
                if (quota[b] < members.size() && quota[b] < level &&
                    total < std::size_t(G.max_pairs)) {
                    ++quota[b];
                    ++total;
                    grew = true;
                }
            if (!grew) break;
        }
        for (auto& [b, members] : bins)
            for (std::size_t i = 0; i < quota[b]; ++i)
                chosen.push_back(all[members[(2 * i + 1) * members.size() / (2 * quota[b])]]);
    }
    if (chosen.empty()) {
        est.explanation = fmt("no pair of views under the same light with parallax (a view within "
                              "%.0f deg of the normal and another %.0f deg or more from it)",
                              o.max_reference_theta, o.min_view_theta);
        return est;
    }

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
            r.group = c.group;
            refs.push_back(std::move(r));
        }
        pairs.push_back({it->second, slot[c.view], c.d, c.length,
                         std::acos(std::clamp(source.directions[c.view].wo.z, -1.f, 1.f)) /
                             kDegToRad,
                         0, c.group});
    }
    {
        std::map<std::tuple<int, int, int>, int> ids;
        for (Pair& p : pairs)
            p.view_id = ids.emplace(std::make_tuple(p.group, int(std::lround(p.d.x * 1000)),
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
    // there. Each pair is scored on its own
    // curve only, so pairs of different obliquity (whose NCC levels differ: appearance changes
    // more with a larger angle) are never compared with each other; they meet in the per-pixel
    // consensus below.
    struct PairPeak {
        cv::Mat height;  // CV_32F, NaN where the pair found no interior peak
    };
    std::vector<float> pair_reach(pairs.size(), 0.f);  // the deepest |h| each pair tests
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const int border = tileable ? cv::BORDER_WRAP : cv::BORDER_CONSTANT;
    // `band_lo`/`band_hi` (CV_32F, empty: no band) bound the candidates per pixel; a peak on a
    // band's edge is no measurement, like one at the end of what the pair could test.
    // Only the pairs `selected` says, and only candidates within [z_min, z_max]; the others'
    // peaks stay empty.
    // First pass, on `win` windows: the references' window statistics and the map of whole
    // windows were made with them above.
    cv::Mat window_ok_f;
    window_ok.convertTo(window_ok_f, CV_32F, 1.0 / 255.0);
    auto pair_peaks = [&](const std::function<bool(const Pair&)>& selected, float z_min,
                          float z_max, std::vector<PairPeak>& peaks) {
        const int window = win;
        std::vector<std::size_t> todo;
        for (std::size_t i = 0; i < pairs.size(); ++i)
            if (selected(pairs[i])) todo.push_back(i);
        parallel_for(todo.size(), o.threads, 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t j = b; j < e; ++j) {
                const std::size_t i = todo[j];
                const Pair& p = pairs[i];
                const cv::Mat& r_lum = refs[p.reference].lum;
                const cv::Mat& r_mean = refs[p.reference].mean;
                const cv::Mat& r_var = refs[p.reference].var;
                cv::Mat best_s(h, w, CV_32F, cv::Scalar(-2.f));
                cv::Mat best_c(h, w, CV_32S, cv::Scalar(-1));
                cv::Mat left_ok = cv::Mat::zeros(h, w, CV_8U), right_ok = cv::Mat::zeros(h, w, CV_8U);
                cv::Mat prev_ok = cv::Mat::zeros(h, w, CV_8U);
                for (int c = 0; c < count; ++c) {
                    const float z = heights[static_cast<std::size_t>(c)];
                    if (!overlaps(p, z) || z < z_min || z > z_max) {
                        prev_ok.setTo(0);
                        continue;
                    }
                    pair_reach[i] = std::max(pair_reach[i], std::abs(z));
                    // warped(q) = view(q - z d): the view's pixel that sees what the reference
                    // sees at q, if that point lies at height z.
                    const cv::Matx23f m(1.f, 0.f, -z * p.d.x, 0.f, 1.f, -z * p.d.y);
                    cv::Mat warped, reach_ok;
                    cv::warpAffine(lum[p.view], warped, m, lum[p.view].size(),
                                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
                    // The shifted window must lie inside the view's valid pixels too: the
                    // bilinear lookup of the 0/1 window map is 1 only where every pixel it
                    // reads is.
                    cv::warpAffine(window_ok_f, reach_ok, m, window_ok_f.size(),
                                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, border);
                    const cv::Mat ok = (reach_ok > 1.f - 1e-4f) & window_ok;
                    const cv::Mat mean = box_mean(warped, window, tileable);
                    const cv::Mat var =
                        box_mean(warped.mul(warped), window, tileable) - mean.mul(mean);
                    const cv::Mat cross =
                        box_mean(warped.mul(r_lum), window, tileable) - mean.mul(r_mean);
                    cv::Mat den;
                    cv::sqrt(cv::max(var.mul(r_var), 1e-12), den);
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
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        const int c = best_c.at<int>(y, x);
                        if (c > 0 && c < count - 1 && left_ok.at<std::uint8_t>(y, x) &&
                            right_ok.at<std::uint8_t>(y, x) && best_s.at<float>(y, x) >= o.min_score)
                            out.height.at<float>(y, x) = heights[static_cast<std::size_t>(c)];
                    }
            }
        });
    };

    // Textured reference pixels: parallax cannot be seen on flat ones. Averaged over the
    // references (one per light) so that a shadow in one does not decide.
    std::vector<cv::Mat> contrast(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g) {
        contrast[g] = cv::Mat::zeros(h, w, CV_32F);
        int n = 0;
        for (const Reference& r : refs)
            if (r.group == int(g)) {
                cv::Mat sd;
                cv::sqrt(cv::max(r.var, 0.0), sd);
                contrast[g] += sd / cv::max(r.mean, 1e-6);
                ++n;
            }
        if (n > 0) contrast[g] /= double(n);
    }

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
    struct Peak {
        float z, tol, weight;
        int view;
        glm::vec2 dir;
    };
    const float min_sin = std::sin(o.min_direction_spread * kDegToRad);
    // The consensus height per pixel, NaN where no group of `min_pairs` views agrees.
    auto consensus = [&](const std::vector<PairPeak>& peaks, int group) {
        cv::Mat out(h, w, CV_32F, cv::Scalar(nan));
        std::vector<Peak> found;
        std::vector<int> views;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (!window_ok.at<std::uint8_t>(y, x)) continue;
                if (contrast[group].at<float>(y, x) < o.min_contrast) continue;
                found.clear();
                for (std::size_t i = 0; i < pairs.size(); ++i) {
                    if (pairs[i].group != group) continue;
                    const float z = peaks[i].height.at<float>(y, x);
                    if (std::isnan(z)) continue;
                    found.push_back({z, std::max(spacing_at(z), o.agree_shift / pairs[i].length),
                                     pairs[i].length * pairs[i].length, pairs[i].view_id,
                                     pairs[i].d / pairs[i].length});
                }
                if (found.size() < std::size_t(o.min_pairs)) continue;
                // Agreement counts distinct views, and needs shifts in different directions:
                // pairs of one view under several lights share its ambiguities (a repetitive
                // pile matches at a wrong shift in every light alike), and shifts along one
                // line cannot tell the right match from one along an edge or a row of fibres.
                std::size_t best_n = 0;
                float best_z = 0.f;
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
                            spread =
                                std::max(spread, std::abs(a.dir.x * b.dir.y - a.dir.y * b.dir.x));
                        }
                    if (spread < min_sin) continue;
                    if (views.size() > best_n) best_n = views.size(), best_z = float(sz / sw);
                }
                if (best_n >= std::size_t(o.min_pairs)) out.at<float>(y, x) = best_z;
            }
        return out;
    };

    // Pass 1, windows of `window` pixels over every candidate: robust, but a window's best
    // match is the height that dominates it, so thin crowns and the ground seen through narrow
    // gaps are pulled towards the window's bulk.
    // Pass 2, windows of `refine_window` pixels, each pixel searched only within
    // `refine_band` of its pass-1 height: small windows follow the local relief, and the band
    // keeps them from the false matches they make over the whole search.
    // The near-normal group searches every candidate; the oblique groups see the same surface
    // from aside, so they search only the heights it found (its 1%-99% votes, widened by
    // `oblique_search_margin` of their spread): a third of the candidates on a 192x192 window
    // of 48 texels of relief, searched to +-138.
    std::vector<PairPeak> coarse_peaks(pairs.size());
    const float inf = std::numeric_limits<float>::infinity();
    const bool have_normal = !groups.empty() && groups.front().max_angle_cos <= -1.f;
    std::vector<cv::Mat> maps(groups.size());
    float oblique_min = -inf, oblique_max = inf;
    if (have_normal) {
        pair_peaks([](const Pair& p) { return p.group == 0; }, -inf, inf, coarse_peaks);
        maps[0] = consensus(coarse_peaks, 0);
        std::vector<float> found_heights;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (!std::isnan(maps[0].at<float>(y, x))) found_heights.push_back(maps[0].at<float>(y, x));
        if (found_heights.size() >= 16) {
            std::sort(found_heights.begin(), found_heights.end());
            const float lo = found_heights[found_heights.size() / 100];
            const float hi = found_heights[found_heights.size() - 1 - found_heights.size() / 100];
            const float widen = std::max(2.f, o.oblique_search_margin * (hi - lo));
            oblique_min = lo - widen;
            oblique_max = hi + widen;
        }
    }
    pair_peaks([](const Pair& p) { return p.group != 0; }, oblique_min, oblique_max, coarse_peaks);
    for (std::size_t g = have_normal ? 1 : 0; g < groups.size(); ++g)
        maps[g] = consensus(coarse_peaks, int(g));
    const int fine_win = std::max(3, o.refine_window | 1);
    const bool refine = o.refine_window > 0 && fine_win < win;
    if (refine) {
        // Pixel by pixel: each tests only the ~10 candidates of its band, so NCC is computed
        // directly on its fine_win x fine_win window (a pass over whole images per candidate,
        // as above, would cost as much as the first pass for a tenth of the candidates).
        const int r = fine_win / 2;
        const int n_px = fine_win * fine_win;
        const cv::Mat inside = box_mean(valid, fine_win, tileable) > 1.f - 1e-4f;
        cv::Mat inside_f;
        inside.convertTo(inside_f, CV_32F, 1.0 / 255.0);
        auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
        // Bilinear lookup at (x, y); false where a tap falls outside a non-tileable image.
        auto bilinear = [&](const cv::Mat& img, float x, float y, float& out) {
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
        };
        std::vector<PairPeak> fine_peaks(pairs.size());
        parallel_for(pairs.size(), o.threads, 1, [&](std::size_t b, std::size_t e) {
            std::vector<float> ref_px(static_cast<std::size_t>(n_px)), view_px(ref_px.size());
            for (std::size_t i = b; i < e; ++i) {
                const Pair& p = pairs[i];
                const cv::Mat& band_of = maps[static_cast<std::size_t>(p.group)];
                const cv::Mat& ref = refs[p.reference].lum;
                const cv::Mat& view = lum[p.view];
                cv::Mat out(h, w, CV_32F, cv::Scalar(nan));
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        const float z0 = band_of.at<float>(y, x);
                        if (std::isnan(z0) || !inside.at<std::uint8_t>(y, x)) continue;
                        const float half = std::max(o.refine_band, o.refine_relative_band * std::abs(z0));
                        double rs = 0.0, rss = 0.0;
                        for (int k = 0, dy = -r; dy <= r; ++dy)
                            for (int dx = -r; dx <= r; ++dx, ++k) {
                                const int yy = tileable ? wrap(y + dy, h) : y + dy;
                                const int xx = tileable ? wrap(x + dx, w) : x + dx;
                                ref_px[std::size_t(k)] = ref.at<float>(yy, xx);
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
                            bool ok = overlaps(p, z);
                            const float sx = float(x) - z * p.d.x, sy = float(y) - z * p.d.y;
                            float in_view = 0.f;
                            ok = ok && bilinear(inside_f, sx, sy, in_view) && in_view > 1.f - 1e-4f;
                            double vs = 0.0, vss = 0.0, cross = 0.0;
                            for (int k = 0, dy = -r; ok && dy <= r; ++dy)
                                for (int dx = -r; ok && dx <= r; ++dx, ++k) {
                                    float v = 0.f;
                                    ok = bilinear(view, sx + float(dx), sy + float(dy), v);
                                    view_px[std::size_t(k)] = v;
                                    vs += v;
                                    vss += double(v) * v;
                                    cross += double(v) * ref_px[std::size_t(k)];
                                }
                            if (best_c == c - 1 && c > 0) best_right = ok;
                            if (ok) {
                                const double vmean = vs / n_px, vvar = vss / n_px - vmean * vmean;
                                const double ncc = (cross / n_px - vmean * rmean) /
                                                   std::sqrt(std::max(vvar * rvar, 1e-12));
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
                            out.at<float>(y, x) = heights[static_cast<std::size_t>(best_c)];
                    }
                fine_peaks[i].height = std::move(out);
            }
        });
        for (std::size_t g = 0; g < groups.size(); ++g) {
            const cv::Mat fine = consensus(fine_peaks, int(g));
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    if (!std::isnan(fine.at<float>(y, x))) maps[g].at<float>(y, x) = fine.at<float>(y, x);
        }
    }
    // Votes: every pixel of every reference view with a height.
    std::vector<std::pair<float, float>> votes;  // height, half its candidate spacing
    std::size_t considered = 0;
    for (std::size_t g = 0; g < groups.size(); ++g)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (!window_ok.at<std::uint8_t>(y, x)) continue;
                ++considered;
                const float z = maps[g].at<float>(y, x);
                if (!std::isnan(z)) votes.emplace_back(z, 0.5f * spacing_at(z));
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
            100.0 * o.min_overlap, largest_shift) +
        fmt(", %.0f reference view(s) (%.0f oblique), %.0fx%.0f windows", double(groups.size()),
            double(std::count_if(groups.begin(), groups.end(),
                                 [](const ReferenceView& g) { return g.max_angle_cos > -1.f; })),
            win, win) +
        (refine ? fmt(" refined with %.0fx%.0f", fine_win, fine_win) : std::string());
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
                      fmt(" (%.0f%%-%.0f%% percentiles); the layers reach %.2f texels above it",
                          100.0 * o.percentile, 100.0 * (1.0 - o.percentile), o.margin) +
                      fmt(" and %.2f below it", std::max(o.margin, o.depth_share * (high - low)));
    est.bottom = low - std::max(o.margin, o.depth_share * (high - low));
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
        // A range that stops less than the margin above the plane the sample lies on ends on
        // it: what lies there (a carpet's backing, the ground under a pile) is that plane.
        if (est.bottom > 0.f && est.bottom < o.margin && est.top > o.margin) {
            est.bottom = 0.f;
            est.explanation += ", down to the reference plane h = 0 less than that below it";
        }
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
