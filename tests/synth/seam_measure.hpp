#pragma once
// The seam measure of the tileable-output acceptance figures, shared by the tests and the
// benchmark's seam survey: mean squared differences between neighbouring output texels across
// the wrap seam and across the interior patch seams, per parameter plane, against the
// exemplar's own mean squared gradient.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/synth/synthesize.hpp>

namespace lvst::synth::testing {

struct SeamGradients {
    double wrap = 0.0;      // mean squared difference across the wrap seams
    double interior = 0.0;  // ... across the interior patch seams
    std::size_t wrap_h = 0, wrap_v = 0, interior_h = 0, interior_v = 0;  // pair counts
};

// Mean squared differences of a W x H image `v` (`components` values per texel, `stride`
// apart) across the seam bands of the patch grid: for every band of overlap columns
// [x_j, x_j + overlap), the horizontal pairs from x_j - 1 to x_j + overlap (every pair a cut
// through that band can separate), and the same for rows. The band of x_0 = 0 straddles the
// output's edge: it is the wrap seam. Pairs are counted in the direction across the seam, so
// that anisotropic structure is compared like with like.
inline SeamGradients seam_gradients(const PatchGrid& grid, int w, int h, const float* v, int stride,
                                    int components) {
    SeamGradients g;
    auto sq = [&](int xa, int ya, int xb, int yb) {
        const std::size_t a = static_cast<std::size_t>((ya % h + h) % h) * w + (xa % w + w) % w;
        const std::size_t b = static_cast<std::size_t>((yb % h + h) % h) * w + (xb % w + w) % w;
        double s = 0.0;
        for (int c = 0; c < components; ++c) {
            const double d = double(v[a * stride + c]) - double(v[b * stride + c]);
            s += d * d;
        }
        return s;
    };
    for (std::size_t j = 0; j < grid.x.size(); ++j)
        for (int x = grid.x[j] - 1; x < grid.x[j] + grid.overlap_x; ++x)
            for (int y = 0; y < h; ++y) {
                if (j == 0) g.wrap += sq(x, y, x + 1, y), ++g.wrap_h;
                else g.interior += sq(x, y, x + 1, y), ++g.interior_h;
            }
    for (std::size_t i = 0; i < grid.y.size(); ++i)
        for (int y = grid.y[i] - 1; y < grid.y[i] + grid.overlap_y; ++y)
            for (int x = 0; x < w; ++x) {
                if (i == 0) g.wrap += sq(x, y, x, y + 1), ++g.wrap_v;
                else g.interior += sq(x, y, x, y + 1), ++g.interior_v;
            }
    g.wrap /= double(std::max<std::size_t>(1, g.wrap_h + g.wrap_v));
    g.interior /= double(std::max<std::size_t>(1, g.interior_h + g.interior_v));
    return g;
}

// Mean squared gradient of an exemplar plane over its (non-wrapping) horizontal and vertical
// neighbour pairs, mixed in the proportions `nh` : `nv` of the seam measure it is compared with.
inline double mean_squared_gradient(const std::vector<float>& p, int w, int h, std::size_t nh,
                                    std::size_t nv) {
    double sh = 0.0, sv = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t a = static_cast<std::size_t>(y) * w + x;
            if (x + 1 < w) sh += std::pow(double(p[a + 1]) - p[a], 2.0);
            if (y + 1 < h) sv += std::pow(double(p[a + w]) - p[a], 2.0);
        }
    sh /= double((w - 1) * h);
    sv /= double(w * (h - 1));
    return (double(nh) * sh + double(nv) * sv) / double(std::max<std::size_t>(1, nh + nv));
}

// Per-plane figures of one exemplar, pooled over several tileable outputs.
struct PlaneSeams {
    int layer = 0;
    Channel channel = Channel::A;
    double wrap = 0.0, interior = 0.0, exemplar = 0.0;  // mean squared differences
};

// Synthesizes `outputs` tileable outputs with `options` and seeds options.seed,
// options.seed + 1, ..., and pools, per plane, the pairs across their wrap seams and across
// their interior seams. A single output has one wrap band per axis against a dozen interior
// bands, so on a single output the comparison is dominated by what happens to lie in that one
// band (an interior band taken as if it were the wrap band differs from the others by 0.5x to
// 1.6x on sparse planes); pooling outputs measures the seams, not the luck of one band.
inline std::vector<PlaneSeams> pooled_plane_seams(const Material& ex, SynthOptions options,
                                                  int outputs) {
    const int planes = ex.layer_count() * ex.channels();
    std::vector<double> ws(static_cast<std::size_t>(planes), 0.0), is(ws), wn(ws), in(ws);
    std::vector<PlaneSeams> out(static_cast<std::size_t>(planes));
    const std::uint64_t seed0 = options.seed;
    NullProgress quiet;
    for (int k = 0; k < outputs; ++k) {
        options.seed = seed0 + static_cast<std::uint64_t>(k);
        options.tileable = true;
        const SynthResult r = synthesize(ex, options, quiet);
        for (int l = 0; l < ex.layer_count(); ++l)
            for (int c = 0; c < ex.channels(); ++c) {
                const std::size_t p = static_cast<std::size_t>(l * ex.channels() + c);
                const auto& plane = r.material.layers[static_cast<std::size_t>(l)].planes[static_cast<std::size_t>(c)];
                const SeamGradients g = seam_gradients(r.stats.grid, r.map.width, r.map.height, plane.data(), 1, 1);
                const double nw = double(g.wrap_h + g.wrap_v), ni = double(g.interior_h + g.interior_v);
                ws[p] += g.wrap * nw;
                wn[p] += nw;
                is[p] += g.interior * ni;
                in[p] += ni;
                out[p].layer = l;
                out[p].channel = static_cast<Channel>(c);
                out[p].exemplar = mean_squared_gradient(ex.layers[static_cast<std::size_t>(l)].planes[static_cast<std::size_t>(c)],
                                                        ex.width, ex.height, g.interior_h, g.interior_v);
            }
    }
    for (std::size_t p = 0; p < out.size(); ++p) {
        out[p].wrap = ws[p] / std::max(1.0, wn[p]);
        out[p].interior = is[p] / std::max(1.0, in[p]);
    }
    return out;
}

}  // namespace lvst::synth::testing
