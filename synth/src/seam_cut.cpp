// Minimum-error boundary cuts (image quilting, Efros & Freeman 2001): the overlap of a patch
// with what is placed is cut along one dynamic-programming path per placed side, computed on
// the per-texel features. The cut's cost is what the seam will show.
#include <algorithm>
#include <vector>

#include "synthesizer.hpp"

namespace lvst::synth::detail {

namespace {

// Minimum-error path through a strip (image quilting): one position per line, moving at most
// one texel between lines. `cost(line, pos)` is the cost of the path crossing `line` at `pos`,
// `step(line, from, to)` that of moving between consecutive lines. Ties go to the lower
// position, so the path is a function of the costs only.
template <class Cost, class Step>
std::vector<int> min_error_path(int lines, int width, Cost cost, Step step) {
    std::vector<double> acc(static_cast<std::size_t>(lines) * width);
    std::vector<int> from(acc.size());
    for (int p = 0; p < width; ++p) acc[static_cast<std::size_t>(p)] = cost(0, p);
    for (int l = 1; l < lines; ++l)
        for (int p = 0; p < width; ++p) {
            int best = -1;
            double bv = 0.0;
            for (int q = std::max(0, p - 1); q <= std::min(width - 1, p + 1); ++q) {
                const double v = acc[static_cast<std::size_t>(l - 1) * width + q] +
                                 (q == p ? 0.0 : step(l, q, p));
                if (best < 0 || v < bv) bv = v, best = q;
            }
            acc[static_cast<std::size_t>(l) * width + p] = bv + cost(l, p);
            from[static_cast<std::size_t>(l) * width + p] = best;
        }
    std::vector<int> path(static_cast<std::size_t>(lines));
    int p = 0;
    for (int q = 1; q < width; ++q)
        if (acc[static_cast<std::size_t>(lines - 1) * width + q] <
            acc[static_cast<std::size_t>(lines - 1) * width + p])
            p = q;
    for (int l = lines - 1; l >= 0; --l) {
        path[static_cast<std::size_t>(l)] = p;
        p = from[static_cast<std::size_t>(l) * width + p];
    }
    return path;
}

}  // namespace

// Features of the placed texels under a footprint and one texel around it (null where
// nothing is placed or outside a non-tileable output), looked up once per patch.
std::vector<const float*> Synthesizer::placed_features(int x0, int y0, int pw, int ph) const {
    std::vector<const float*> g(static_cast<std::size_t>(pw + 2) * (ph + 2), nullptr);
    for (int y = -1; y <= ph; ++y)
        for (int x = -1; x <= pw; ++x) {
            if (!opt_.tileable &&
                (x0 + x < 0 || y0 + y < 0 || x0 + x >= opt_.width || y0 + y >= opt_.height))
                continue;
            const int ox = ((x0 + x) % opt_.width + opt_.width) % opt_.width;
            const int oy = ((y0 + y) % opt_.height + opt_.height) % opt_.height;
            const std::int32_t src = src_[static_cast<std::size_t>(oy) * opt_.width + ox];
            if (src >= 0)
                g[static_cast<std::size_t>(y + 1) * (pw + 2) + (x + 1)] =
                    ex_.features.data() + static_cast<std::size_t>(src) * ex_.dims;
        }
    return g;
}

// Takes the overlap shape, the placed features around the footprint (placed_features()) and a
// candidate position; gives the cut: which texels keep what is placed, and the seam's cost.
Cut Synthesizer::boundary_cut(const ShapeKey& key, const std::vector<const float*>& placed, int u,
                              int v) const {
    const int pw = key.pw, ph = key.ph;
    Cut cut;
    // One cut per placed side. The cut's cost is what the seam will show: the squared
    // feature difference of every pair of neighbouring texels it separates (the kept texel
    // on one side, the new one on the other), the objective of graph-cut textures (Kwatra
    // et al. 2003) restricted to the monotone paths dynamic programming can find.
    const int d = ex_.dims;
    auto old_at = [&](int x, int y) {  // placed texel, patch-local, or null
        return placed[static_cast<std::size_t>(y + 1) * (pw + 2) + (x + 1)];
    };
    auto new_at = [&](int x, int y) { return ex_.at(ex_.wrap_x(u + x), ex_.wrap_y(v + y)); };
    auto diff = [&](const float* a, const float* b) {
        if (!a || !b) return 0.0;
        float s2 = 0.f;
        for (int k = 0; k < d; ++k) s2 += (a[k] - b[k]) * (a[k] - b[k]);
        return double(s2);
    };
    cut.keep.assign(static_cast<std::size_t>(pw) * ph, 0);
    auto keep_if = [&](int x, int y) { cut.keep[static_cast<std::size_t>(y) * pw + x] = 1; };
    const int tx = std::min(xs_.overlap, pw), ty = std::min(ys_.overlap, ph);
    auto note_cut = [&](double c) {
        cut.cost += c;
        ++cut.texels;
    };
    if (key.left) {  // kept: x < c(y); pair (c-1 | c) across, and the step between rows
        auto cost = [&](int y, int c) { return diff(old_at(c - 1, y), new_at(c, y)); };
        auto step = [&](int y, int q, int p) {
            return p > q ? diff(new_at(q, y - 1), old_at(q, y)) : diff(old_at(p, y - 1), new_at(p, y));
        };
        const auto path = min_error_path(ph, tx, cost, step);
        for (int y = 0; y < ph; ++y) {
            const int c = path[static_cast<std::size_t>(y)];
            note_cut(cost(y, c));
            for (int x = 0; x < c; ++x) keep_if(x, y);
        }
    }
    if (key.right) {  // kept: x > c(y)
        auto cost = [&](int y, int q) {
            const int c = pw - tx + q;
            return diff(new_at(c, y), old_at(c + 1, y));
        };
        auto step = [&](int y, int qa, int qb) {
            const int a = pw - tx + qa, b = pw - tx + qb;
            return b > a ? diff(old_at(b, y - 1), new_at(b, y)) : diff(new_at(a, y - 1), old_at(a, y));
        };
        const auto path = min_error_path(ph, tx, cost, step);
        for (int y = 0; y < ph; ++y) {
            const int c = pw - tx + path[static_cast<std::size_t>(y)];
            note_cut(cost(y, path[static_cast<std::size_t>(y)]));
            for (int x = c + 1; x < pw; ++x) keep_if(x, y);
        }
    }
    if (key.top) {  // kept: y < r(x)
        auto cost = [&](int x, int c) { return diff(old_at(x, c - 1), new_at(x, c)); };
        auto step = [&](int x, int q, int p) {
            return p > q ? diff(new_at(x - 1, q), old_at(x, q)) : diff(old_at(x - 1, p), new_at(x, p));
        };
        const auto path = min_error_path(pw, ty, cost, step);
        for (int x = 0; x < pw; ++x) {
            const int c = path[static_cast<std::size_t>(x)];
            note_cut(cost(x, c));
            for (int y = 0; y < c; ++y) keep_if(x, y);
        }
    }
    if (key.bottom) {  // kept: y > r(x)
        auto cost = [&](int x, int q) {
            const int c = ph - ty + q;
            return diff(new_at(x, c), old_at(x, c + 1));
        };
        auto step = [&](int x, int qa, int qb) {
            const int a = ph - ty + qa, b = ph - ty + qb;
            return b > a ? diff(old_at(x - 1, b), new_at(x, b)) : diff(new_at(x - 1, a), old_at(x, a));
        };
        const auto path = min_error_path(pw, ty, cost, step);
        for (int x = 0; x < pw; ++x) {
            const int c = ph - ty + path[static_cast<std::size_t>(x)];
            note_cut(cost(x, path[static_cast<std::size_t>(x)]));
            for (int y = c + 1; y < ph; ++y) keep_if(x, y);
        }
    }
    return cut;
}

}  // namespace lvst::synth::detail
