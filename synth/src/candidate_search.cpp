// Candidate search. For every overlap shape (which sides of the patch are already placed, and
// the patch size) the overlap region is cut into a few cells; the descriptor of a candidate is
// the mean feature of each cell, PCA-reduced, indexed by a FLANN k-d tree (in the spirit of
// Magda & Kriegman 2003: each placement costs one query instead of a scan of the exemplar).
// A query returns a short list that is re-ranked by the exact per-texel overlap error.
// FLANN's randomized k-d forest seeds its build from std::random_device (FLANN 1.9.2), so it
// is not reproducible; the single k-d tree (KDTreeSingleIndex) splits deterministically, and
// with eps = 0 its answer is the exact k nearest neighbours in descriptor space, hence a pure
// function of the data. The exhaustive search (BruteForce, torus-closing patches, recall)
// computes the exact overlap error of every candidate position.
#include <algorithm>
#include <cstdlib>
#include <vector>

#include <lvst/io/parallel.hpp>

#include "features.hpp"
#include "synthesizer.hpp"

namespace lvst::synth::detail {

namespace {

// Splits a strip into cells: two across its thickness (one if thin) and about square along it.
void add_strip_cells(std::vector<Cell>& cells, int x0, int y0, int x1, int y1, bool vertical) {
    const int thick = vertical ? x1 - x0 : y1 - y0;
    const int len = vertical ? y1 - y0 : x1 - x0;
    const int across = thick >= 4 ? 2 : 1;
    const int along = std::max(1, (len + thick / 2) / std::max(1, thick));
    for (int a = 0; a < across; ++a)
        for (int b = 0; b < along; ++b) {
            const int t0 = a * thick / across, t1 = (a + 1) * thick / across;
            const int l0 = b * len / along, l1 = (b + 1) * len / along;
            if (vertical)
                cells.push_back({x0 + t0, y0 + l0, x0 + t1, y0 + l1});
            else
                cells.push_back({x0 + l0, y0 + t0, x0 + l1, y0 + t1});
        }
}

// The cells of an overlap shape: strips along every placed side, `ox` / `oy` texels thick.
std::vector<Cell> shape_cells(const ShapeKey& k, int ox, int oy) {
    std::vector<Cell> cells;
    const int tx = std::min(ox, k.pw), ty = std::min(oy, k.ph);
    if (k.left) add_strip_cells(cells, 0, 0, tx, k.ph, true);
    if (k.right) add_strip_cells(cells, k.pw - tx, 0, k.pw, k.ph, true);
    if (k.top) add_strip_cells(cells, 0, 0, k.pw, ty, false);
    if (k.bottom) add_strip_cells(cells, 0, k.ph - ty, k.pw, k.ph, false);
    return cells;
}

// The raw descriptor of the candidate at (u, v): the mean feature of every cell, into `out`.
void candidate_descriptor(const Exemplar& ex, const std::vector<Cell>& cells, int u, int v,
                          float* out) {
    const int d = ex.dims;
    for (std::size_t c = 0; c < cells.size(); ++c) {
        float* o = out + c * static_cast<std::size_t>(d);
        std::fill(o, o + d, 0.f);
        const Cell& cell = cells[c];
        for (int y = cell.y0; y < cell.y1; ++y)
            for (int x = cell.x0; x < cell.x1; ++x) {
                const float* f = ex.at(ex.wrap_x(u + x), ex.wrap_y(v + y));
                for (int k = 0; k < d; ++k) o[k] += f[k];
            }
        const float inv = 1.f / float(std::max(1, (cell.x1 - cell.x0) * (cell.y1 - cell.y0)));
        for (int k = 0; k < d; ++k) o[k] *= inv;
    }
}

}  // namespace

// Candidate top-left corners for a patch of pw x ph: anywhere when the exemplar tiles,
// otherwise only where the patch lies inside it.
void candidate_positions(const Exemplar& ex, int pw, int ph, std::vector<std::int32_t>& u,
                         std::vector<std::int32_t>& v) {
    const int nu = ex.wraps ? ex.width : ex.width - pw + 1;
    const int nv = ex.wraps ? ex.height : ex.height - ph + 1;
    u.clear();
    v.clear();
    for (int y = 0; y < nv; ++y)
        for (int x = 0; x < nu; ++x) {
            u.push_back(x);
            v.push_back(y);
        }
}

std::unique_ptr<ShapeIndex> build_shape_index(const Exemplar& ex, const ShapeKey& key, int ox,
                                              int oy, int descriptor_dims, int threads) {
    auto s = std::make_unique<ShapeIndex>();
    s->cells = shape_cells(key, ox, oy);
    candidate_positions(ex, key.pw, key.ph, s->cu, s->cv);
    const int raw = static_cast<int>(s->cells.size()) * ex.dims;
    const std::size_t n = s->count();
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> desc(
        static_cast<Eigen::Index>(n), raw);
    parallel_for(n, threads, 256, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i)
            candidate_descriptor(ex, s->cells, s->cu[i], s->cv[i], desc.row(static_cast<Eigen::Index>(i)).data());
    });
    if (descriptor_dims <= 0 || descriptor_dims >= raw) {
        s->mean = Eigen::VectorXf::Zero(raw);
        s->basis = Eigen::MatrixXf::Identity(raw, raw);
    } else {
        double kept = 1.0;
        detail::principal_components(desc, descriptor_dims, s->mean, s->basis, kept);
    }
    s->dims = static_cast<int>(s->basis.cols());
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> pts =
        (desc.rowwise() - s->mean.transpose()) * s->basis;
    s->index = std::make_unique<detail::KnnIndex>(pts.data(), n, s->dims);
    return s;
}

namespace {

// Chebyshev distance between exemplar positions, toroidal when the exemplar tiles.
int position_distance(const Exemplar& ex, int u0, int v0, int u1, int v1) {
    int dx = std::abs(u0 - u1), dy = std::abs(v0 - v1);
    if (ex.wraps) {
        dx = std::min(dx, ex.width - dx);
        dy = std::min(dy, ex.height - dy);
    }
    return std::max(dx, dy);
}

}  // namespace

bool ContinuationFilter::excludes(int u, int v) const {
    for (auto [cu, cv] : continuations) {
        if (ex->wraps) {
            cu = (cu % ex->width + ex->width) % ex->width;
            cv = (cv % ex->height + ex->height) % ex->height;
        }
        if (position_distance(*ex, u, v, cu, cv) <= jump) return true;
    }
    return false;
}

// The shape's index, built on first use; its build time counts as indexing.
ShapeIndex& Synthesizer::shape_index(const ShapeKey& key) {
    auto it = indices_.find(key);
    if (it == indices_.end()) {
        const auto t0 = Clock::now();
        it = indices_.emplace(key, build_shape_index(ex_, key, xs_.overlap, ys_.overlap,
                                                     tune_.descriptor_dims, opt_.threads))
                 .first;
        index_seconds_ += seconds_since(t0);
    }
    return *it->second;
}

// The exact overlap error of the candidate at (u, v): summed squared feature differences.
double Synthesizer::exact_cost(const std::vector<Constraint>& cons, int u, int v) const {
    double sum = 0.0;
    const int d = ex_.dims;
    for (const Constraint& c : cons) {
        const float* f = ex_.at(ex_.wrap_x(u + c.dx), ex_.wrap_y(v + c.dy));
        float s = 0.f;
        for (int k = 0; k < d; ++k) {
            const float diff = f[k] - c.old[k];
            s += diff * diff;
        }
        sum += s;
    }
    return sum;
}

// The exact overlap error of every candidate position, best first; the excluded positions
// are left out unless nothing else is left.
std::vector<Choice> Synthesizer::brute_force(const std::vector<Constraint>& cons,
                                             const std::vector<std::int32_t>& cu,
                                             const std::vector<std::int32_t>& cv,
                                             const ContinuationFilter& excluded) const {
    std::vector<double> cost(cu.size());
    parallel_for(cu.size(), opt_.threads, 64, [&](std::size_t b, std::size_t en) {
        for (std::size_t c = b; c < en; ++c) cost[c] = exact_cost(cons, cu[c], cv[c]);
    });
    std::vector<Choice> all, kept;
    for (std::size_t c = 0; c < cu.size(); ++c) {
        all.push_back({cost[c], static_cast<std::uint32_t>(c)});
        if (!excluded.excludes(cu[c], cv[c])) kept.push_back(all.back());
    }
    auto& out = kept.empty() ? all : kept;
    std::sort(out.begin(), out.end());
    return out;
}

// FLANN's shortlist for the patch at output (x0, y0), `widen` times the usual length, each
// with its exact overlap error, best first.
std::vector<Choice> Synthesizer::flann_candidates(const ShapeIndex& s,
                                                  const std::vector<Constraint>& cons, int x0,
                                                  int y0, const ContinuationFilter& excluded,
                                                  int widen) const {
    // The query: the same cell means, over the placed texels of the output.
    const int d = ex_.dims;
    std::vector<float> raw(s.cells.size() * static_cast<std::size_t>(d), 0.f);
    for (std::size_t c = 0; c < s.cells.size(); ++c) {
        const Cell& cell = s.cells[c];
        float* o = raw.data() + c * static_cast<std::size_t>(d);
        int n = 0;
        for (int y = cell.y0; y < cell.y1; ++y)
            for (int x = cell.x0; x < cell.x1; ++x) {
                const std::int32_t src = src_[static_cast<std::size_t>(out_y(y0 + y)) * opt_.width +
                                              out_x(x0 + x)];
                if (src < 0) continue;
                const float* f = ex_.features.data() + static_cast<std::size_t>(src) * d;
                for (int k = 0; k < d; ++k) o[k] += f[k];
                ++n;
            }
        for (int k = 0; k < d; ++k) o[k] /= float(std::max(1, n));
    }
    const Eigen::Map<const Eigen::RowVectorXf> rv(raw.data(), static_cast<Eigen::Index>(raw.size()));
    Eigen::RowVectorXf q = (rv - s.mean.transpose()) * s.basis;
    const std::size_t want = std::min<std::size_t>(
        s.count(), static_cast<std::size_t>(std::max(1, tune_.candidates) * widen) * 2);
    std::vector<std::size_t> idx;
    s.index->knn(q.data(), want, idx);
    // Exact error of the first `candidates` that are not excluded (of all, if none is left).
    const std::size_t keep = static_cast<std::size_t>(std::max(1, tune_.candidates) * widen);
    std::vector<Choice> out;
    for (std::size_t k = 0; k < idx.size() && out.size() < keep; ++k)
        if (idx[k] < s.count() && !excluded.excludes(s.cu[idx[k]], s.cv[idx[k]]))
            out.push_back({exact_cost(cons, s.cu[idx[k]], s.cv[idx[k]]), static_cast<std::uint32_t>(idx[k])});
    if (out.empty())
        for (std::size_t k = 0; k < idx.size() && out.size() < keep; ++k)
            if (idx[k] < s.count())
                out.push_back({exact_cost(cons, s.cu[idx[k]], s.cv[idx[k]]), static_cast<std::uint32_t>(idx[k])});
    std::sort(out.begin(), out.end());
    return out;
}

// measure_recall: compares FLANN's best (`found`) with the exact best over every position.
void Synthesizer::check_recall(const ShapeIndex& s, const std::vector<Constraint>& cons,
                               const ContinuationFilter& excluded,
                               const std::vector<Choice>& found, PatchOutcome& r) const {
    const auto exact = brute_force(cons, s.cu, s.cv, excluded);
    if (!exact.empty() && !found.empty()) {
        r.recall_checked = true;
        r.exact_best = exact.front().cost;
        r.found_best = found.front().cost;
        r.recall_hit = found.front().cost <= exact.front().cost;
    }
}

}  // namespace lvst::synth::detail
