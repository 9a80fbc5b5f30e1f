// Which views the height estimate compares: the valid window, the reference views, their pairs
// and the candidate heights those pairs can test.
#include "height_estimate_stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include <glm/geometric.hpp>

#include <lvst/fit/fitter.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/direction.hpp>

namespace lvst::fit::height_search {

namespace {

using DirectionKey = std::tuple<int, int, int>;

// Directions equal to a thousandth are one view (or one light).
DirectionKey direction_key(const glm::vec3& v) {
    return std::make_tuple(int(std::lround(v.x * 1000)), int(std::lround(v.y * 1000)),
                           int(std::lround(v.z * 1000)));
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

// Takes a reference view; gives its pairs under shared lights: every sample under a light the
// reference view was taken under, within the view's pairing angle and with enough parallax.
std::vector<ChosenPair> pairs_under_shared_lights(const btf::SampleSource& source,
                                                  const ReferenceView& G, int g, float min_length) {
    const auto ref_key = direction_key(G.wo);
    // The reference sample of each light under which the reference view was taken.
    std::map<DirectionKey, std::size_t> reference_of_light;
    for (std::size_t k = 0; k < source.size(); ++k)
        if (direction_key(source.directions[k].wo) == ref_key)
            reference_of_light.emplace(direction_key(source.directions[k].wi), k);
    std::vector<ChosenPair> all;
    for (std::size_t k = 0; k < source.size(); ++k) {
        const auto it = reference_of_light.find(direction_key(source.directions[k].wi));
        if (it == reference_of_light.end() || it->second == k) continue;
        const std::size_t r = it->second;
        if (glm::dot(source.directions[k].wo, G.wo) < G.max_angle_cos) continue;
        const glm::vec2 d = shift_of(source.directions[k].wo) - shift_of(source.directions[r].wo);
        const float len = std::sqrt(d.x * d.x + d.y * d.y);
        if (len < min_length) continue;
        all.push_back({r, k, d, len, g});
    }
    return all;
}

// Takes a group's pairs; appends up to `max_pairs` of them to `chosen`, spread over the amount
// of parallax (half-octave bins of |d|) and then evenly within each bin (views and lights):
// every depth needs pairs whose shift suits it, so no bin may crowd out another.
void spread_over_parallax(const std::vector<ChosenPair>& all, int max_pairs,
                          std::vector<ChosenPair>& chosen) {
    std::map<int, std::vector<std::size_t>> bins;
    for (std::size_t i = 0; i < all.size(); ++i)
        bins[static_cast<int>(std::floor(2.f * std::log2(all[i].length)))].push_back(i);
    std::map<int, std::size_t> quota;
    for (std::size_t total = 0, level = 1; total < std::size_t(max_pairs); ++level) {
        bool grew = false;
        for (auto& [b, members] : bins)
            if (quota[b] < members.size() && quota[b] < level && total < std::size_t(max_pairs)) {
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

// Takes the chosen pairs; gives the luminance of every sample they involve, decoded once on
// the region's box, and each sample's slot in it.
std::vector<cv::Mat> decode_luminance(const btf::SampleSource& source,
                                      const std::vector<ChosenPair>& chosen, const cv::Rect& bounds,
                                      int threads, std::map<std::size_t, std::size_t>& slot) {
    std::vector<std::size_t> decode_list;
    for (const ChosenPair& c : chosen)
        for (std::size_t k : {c.ref, c.view})
            if (slot.emplace(k, decode_list.size()).second) decode_list.push_back(k);
    std::vector<cv::Mat> lum(decode_list.size());
    parallel_for(decode_list.size(), threads, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
            lum[i] = luminance(source, decode_list[i])(bounds).clone();
    });
    return lum;
}

// Numbers the pairs' view directions per group: pairs of one view under several lights share
// the number.
void number_view_directions(std::vector<Pair>& pairs) {
    std::map<std::tuple<int, int, int>, int> ids;
    for (Pair& p : pairs)
        p.view_id = ids.emplace(std::make_tuple(p.group, int(std::lround(p.d.x * 1000)),
                                                int(std::lround(p.d.y * 1000))),
                                int(ids.size()))
                        .first->second;
}

}  // namespace

bool find_valid_region(const btf::SampleSource& source, int win, ValidRegion& region,
                       std::string& why) {
    const int full_w = source.width, full_h = source.height;
    // Masks mark what a rectified capture did not see; a window that touches such a pixel in
    // either view is not compared.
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
        why = io::format_text(
            "the valid window (%.0fx%.0f pixels) is too small to compare %.0fx%.0f "
            "pixel windows",
            double(bounds.width), double(bounds.height), double(win), double(win));
        return false;
    }
    // What lies outside the box never enters a computation: the result is the same as for a
    // capture of that box alone. A tileable set with pixels missing cannot wrap.
    region.bounds = bounds;
    region.tileable = source.tileable && bounds == cv::Rect(0, 0, full_w, full_h);
    region.w = bounds.width;
    region.h = bounds.height;
    region.valid = valid_full(bounds).clone();
    // Outside the image counts invalid unless the set wraps.
    region.window_ok = box_mean(region.valid, win, region.tileable) > 1.f - 1e-4f;
    region.window_ok.convertTo(region.window_ok_f, CV_32F, 1.0 / 255.0);
    return true;
}

std::vector<ReferenceView> choose_reference_views(const btf::SampleSource& source,
                                                  const HeightSearchTuning& o) {
    // A point at height h seen at pixel q of a reference view r appears in view k under the
    // same light at q - h (t(wo_k) - t(wo_r)), whatever r is: the oblique references measure
    // the shafts and ground the near-normal one hardly sees.
    std::map<DirectionKey, glm::vec3> view_dirs;
    for (std::size_t k = 0; k < source.size(); ++k)
        view_dirs.emplace(direction_key(source.directions[k].wo), source.directions[k].wo);
    std::vector<ReferenceView> groups;
    glm::vec3 normal_most(0.f, 0.f, -1.f);
    for (const auto& [key, v] : view_dirs)
        if (v.z > normal_most.z) normal_most = v;
    if (normal_most.z >= std::cos(o.max_reference_theta * kDegToRad))
        groups.push_back({normal_most, -1.f, o.max_pairs});
    const float theta = o.oblique_reference_theta;
    for (int quadrant = 0; quadrant < 4; ++quadrant) {
        const float phi = (45.f + 90.f * float(quadrant)) * kDegToRad;
        const glm::vec3 target(std::sin(theta * kDegToRad) * std::cos(phi),
                               std::sin(theta * kDegToRad) * std::sin(phi),
                               std::cos(theta * kDegToRad));
        glm::vec3 best(0.f);
        float best_cos = -2.f;
        for (const auto& [key, v] : view_dirs)
            if (glm::dot(v, target) > best_cos) best_cos = glm::dot(v, target), best = v;
        // Only a view near the aim (the sampling may not reach that far), and one view per group.
        if (best_cos < std::cos(15.f * kDegToRad)) continue;
        bool taken = false;
        for (const ReferenceView& g : groups)
            taken |= glm::dot(g.wo, best) > std::cos(5.f * kDegToRad);
        if (!taken)
            groups.push_back(
                {best, std::cos(o.oblique_pair_angle * kDegToRad), o.max_oblique_pairs});
    }
    return groups;
}

std::vector<ChosenPair> choose_view_pairs(const btf::SampleSource& source,
                                          const std::vector<ReferenceView>& groups,
                                          const HeightSearchTuning& o) {
    const float min_length = std::tan(o.min_view_theta * kDegToRad);
    std::vector<ChosenPair> chosen;
    for (std::size_t g = 0; g < groups.size(); ++g)
        spread_over_parallax(pairs_under_shared_lights(source, groups[g], int(g), min_length),
                             groups[g].max_pairs, chosen);
    return chosen;
}

void load_pairs(const btf::SampleSource& source, const std::vector<ChosenPair>& chosen,
                HeightSearch& search) {
    const bool tileable = search.region.tileable;
    const int win = search.win;
    std::map<std::size_t, std::size_t> slot;
    search.lum = decode_luminance(source, chosen, search.region.bounds, search.threads, slot);
    std::map<std::size_t, std::size_t> ref_slot;
    for (const ChosenPair& c : chosen) {
        auto [it, fresh] = ref_slot.emplace(c.ref, search.refs.size());
        if (fresh) {
            Reference r;
            r.lum = search.lum[slot[c.ref]];
            r.mean = box_mean(r.lum, win, tileable);
            r.var = box_mean(r.lum.mul(r.lum), win, tileable) - r.mean.mul(r.mean);
            r.group = c.group;
            search.refs.push_back(std::move(r));
        }
        search.pairs.push_back(
            {it->second, slot[c.view], c.d, c.length,
             std::acos(std::clamp(source.directions[c.view].wo.z, -1.f, 1.f)) / kDegToRad, 0,
             c.group});
    }
    number_view_directions(search.pairs);
}

bool pair_can_test(const Pair& p, float z, const ValidRegion& region, int win, float min_overlap) {
    const float side_w = float(region.bounds.width), side_h = float(region.bounds.height);
    const float sx = std::abs(z * p.d.x), sy = std::abs(z * p.d.y);
    if (region.tileable) return sx <= 0.5f * float(region.w) && sy <= 0.5f * float(region.h);
    const float ow = side_w - sx, oh = side_h - sy;
    return ow >= float(2 * win) && oh >= float(2 * win) && ow * oh >= min_overlap * side_w * side_h;
}

std::vector<float> candidate_heights(const HeightSearch& search) {
    const HeightSearchTuning& o = *search.tuning;
    const ValidRegion& region = search.region;
    // A quarter texel apart near h = 0, a fixed fraction of |h| further out.
    const float side_w = float(region.bounds.width), side_h = float(region.bounds.height);
    const float limit = o.max_height_fraction * std::min(side_w, side_h);
    std::vector<float> positive{0.f};
    while (true) {
        const float next = positive.back() + std::max(o.step, o.relative_step * positive.back());
        if (next > limit + 1e-4f) break;
        positive.push_back(next);
    }
    auto testable = [&](float z) {
        int n = 0;
        for (const Pair& p : search.pairs)
            n += pair_can_test(p, z, region, search.win, o.min_overlap);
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
    return heights;
}

float local_step(const std::vector<float>& heights, int c) {
    const int count = static_cast<int>(heights.size());
    const int lo = std::max(0, c - 1), hi = std::min(count - 1, c + 1);
    return (heights[hi] - heights[lo]) / float(hi - lo);
}

float spacing_at(const std::vector<float>& heights, float z) {
    const auto it = std::lower_bound(heights.begin(), heights.end(), z - 1e-5f);
    return local_step(heights, static_cast<int>(it - heights.begin()));
}

}  // namespace lvst::fit::height_search
