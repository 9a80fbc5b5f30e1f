#include <lvst/synth/quality.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Core>

#include <lvst/io/parallel.hpp>
#include <lvst/runtime/error.hpp>

#include "features.hpp"

namespace lvst::synth {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Neighbourhood vectors centred on the given texels: (2r+1)^2 texels of `dims` raw features.
RowMatrix neighbourhoods(const std::vector<float>& f, int dims, int width, int height, bool wrap,
                         int r, const std::vector<std::pair<int, int>>& centres) {
    const int side = 2 * r + 1;
    RowMatrix m(static_cast<Eigen::Index>(centres.size()), side * side * dims);
    for (std::size_t i = 0; i < centres.size(); ++i) {
        float* row = m.row(static_cast<Eigen::Index>(i)).data();
        for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
                int x = centres[i].first + dx, y = centres[i].second + dy;
                if (wrap) {
                    x = (x % width + width) % width;
                    y = (y % height + height) % height;
                }
                const float* src = f.data() + (static_cast<std::size_t>(y) * width + x) * dims;
                std::copy(src, src + dims, row);
                row += dims;
            }
    }
    return m;
}

std::vector<std::pair<int, int>> centres_of(int width, int height, bool wrap, int r,
                                            std::size_t max_count) {
    const int x0 = wrap ? 0 : r, y0 = wrap ? 0 : r;
    const int x1 = wrap ? width : width - r, y1 = wrap ? height : height - r;
    std::vector<std::pair<int, int>> c;
    if (x1 <= x0 || y1 <= y0) return c;
    const std::size_t nx = static_cast<std::size_t>(x1 - x0);
    const std::size_t total = nx * static_cast<std::size_t>(y1 - y0);
    if (total <= max_count) {
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) c.emplace_back(x, y);
        return c;
    }
    // A fixed pseudo-random subset: a regular lattice could line up with a patch grid and
    // sample only seams (or never).
    std::mt19937_64 rng(0x5eed);
    for (std::size_t i = 0; i < max_count; ++i) {
        const std::size_t t = rng() % total;
        c.emplace_back(x0 + static_cast<int>(t % nx), y0 + static_cast<int>(t / nx));
    }
    return c;
}

}  // namespace

double patch_energy(const Material& exemplar, const Material& output,
                    const PatchEnergyOptions& options) {
    return patch_energy_summary(exemplar, output, options).mean;
}

PatchEnergy patch_energy_summary(const Material& exemplar, const Material& output,
                                 const PatchEnergyOptions& options) {
    if (exemplar.layer_count() != output.layer_count())
        throw InputError("patch energy: exemplar and output have different layer counts");
    const int r = std::max(0, options.radius);
    const detail::FeatureWeights fw{1.f, 1.f, 0.f};
    const int dims = detail::raw_feature_dims(exemplar, fw);
    auto fe = detail::raw_features(exemplar, fw);
    auto fo = detail::raw_features(output, fw);
    // a weighted as asked; Kd as it is (patch energy is in the units of a and Kd).
    for (std::size_t i = 0; i < fe.size(); i += 4) fe[i] *= options.attenuation_weight;
    for (std::size_t i = 0; i < fo.size(); i += 4) fo[i] *= options.attenuation_weight;
    const auto ce = centres_of(exemplar.width, exemplar.height, exemplar.tileable, r,
                               std::numeric_limits<std::size_t>::max());
    const auto co = centres_of(output.width, output.height, output.tileable, r,
                               static_cast<std::size_t>(std::max(1, options.max_queries)));
    if (ce.empty() || co.empty())
        throw InputError("patch energy: materials smaller than one neighbourhood");
    const RowMatrix ex_n = neighbourhoods(fe, dims, exemplar.width, exemplar.height, exemplar.tileable, r, ce);
    const RowMatrix q = neighbourhoods(fo, dims, output.width, output.height, output.tileable, r, co);
    const Eigen::VectorXf e2 = ex_n.rowwise().squaredNorm();
    // Exact nearest neighbours by |q|^2 + |e|^2 - 2 q.e, a matrix product per block of queries.
    std::vector<double> best(co.size());
    parallel_for(co.size(), options.threads, 256, [&](std::size_t b, std::size_t en) {
        const auto qb = q.middleRows(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(en - b));
        const Eigen::MatrixXf dots = qb * ex_n.transpose();
        for (std::size_t i = b; i < en; ++i) {
            const Eigen::Index row = static_cast<Eigen::Index>(i - b);
            Eigen::Index arg = 0;
            (e2.transpose().array() - 2.f * dots.row(row).array()).minCoeff(&arg);
            // The expansion cancels badly near 0; the distance itself is recomputed directly.
            const double d2 = (qb.row(row) - ex_n.row(arg)).cast<double>().squaredNorm();
            best[i] = std::sqrt(d2 / double(q.cols()));
        }
    });
    PatchEnergy e;
    e.neighbourhoods = best.size();
    double sum = 0.0;
    for (double v : best) sum += v;
    e.mean = sum / double(best.size());
    std::sort(best.begin(), best.end());
    auto quantile = [&](double fraction) {
        return best[std::min(best.size() - 1, static_cast<std::size_t>(fraction * double(best.size())))];
    };
    e.p90 = quantile(0.90);
    e.p99 = quantile(0.99);
    e.max = best.back();
    return e;
}

}  // namespace lvst::synth
