// Patch-based synthesis (see synthesize.hpp). The placement follows image quilting (Efros &
// Freeman 2001): patches on a regular grid in raster order, each overlapping its already-placed
// neighbours. For speed, in the spirit of Magda & Kriegman 2003 (fast synthesis trading some
// quality for speed), the overlap regions of all exemplar patches are indexed in a
// nearest-neighbour structure, so that each placement costs one query instead of a scan of
// the exemplar.
//
// Search. For every overlap shape (which sides of the patch are already placed, and the patch
// size) the overlap region is cut into a few cells; the descriptor of a candidate is the mean
// feature of each cell, PCA-reduced, indexed by a FLANN k-d tree. A query returns a short list
// that is re-ranked by the exact per-texel overlap error. FLANN's randomized k-d forest seeds
// its build from std::random_device (FLANN 1.9.2), so it is not reproducible; the single k-d
// tree (KDTreeSingleIndex) splits deterministically, and with eps = 0 its answer is the exact
// k nearest neighbours in descriptor space, hence a pure function of the data.
//
// Joining. The overlap is cut along minimum-error paths (dynamic programming, one path per
// placed side, as in image quilting) computed on the same per-texel features. The few best
// candidates by overlap error each get their cut, and the patch is drawn among those whose cut
// is nearly the cheapest: the cut's cost is what the seam shows.
#include <lvst/synth/synthesize.hpp>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>

#include <lvst/io/parallel.hpp>
#include <lvst/runtime/error.hpp>

#include "features.hpp"
#include "knn_index.hpp"

namespace lvst::synth {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Patch starts and sizes along one output axis. Patch k covers [start_k, start_{k+1} + overlap)
// (modulo the extent when the axis wraps), so neighbours share exactly `overlap` texels; the
// steps are spread evenly so that any output size is covered without a partial last patch.
struct AxisLayout {
    std::vector<int> start;
    std::vector<int> size;
    int overlap = 0;
};

AxisLayout layout_axis(int extent, int patch, int overlap, bool wrap) {
    AxisLayout a;
    a.overlap = overlap;
    const int step = patch - overlap;
    if (!wrap && extent <= patch) {
        a.start = {0};
        a.size = {extent};
        return a;
    }
    const int span = wrap ? extent : extent - overlap;
    int n = (span + step - 1) / step;
    if (wrap) {
        n = std::max(n, 2);
        // Steps must exceed the overlap so that only neighbouring patches overlap.
        const int min_step = extent / n;
        if (min_step <= a.overlap) a.overlap = min_step - 1;
        if (a.overlap < 1)
            throw InputError("synthesis: a tileable output of " + std::to_string(extent) +
                             " texels is too small (at least 4 per side)");
    }
    std::vector<int> bounds(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k)
        bounds[static_cast<std::size_t>(k)] =
            static_cast<int>((static_cast<long long>(k) * span + n / 2) / n);
    for (int k = 0; k < n; ++k) {
        a.start.push_back(bounds[static_cast<std::size_t>(k)]);
        a.size.push_back(bounds[static_cast<std::size_t>(k) + 1] - bounds[static_cast<std::size_t>(k)] +
                         a.overlap);
    }
    return a;
}

std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

struct Cell {
    int x0, y0, x1, y1;  // patch-local, half-open
};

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

struct ShapeKey {
    bool left, top, right, bottom;
    int pw, ph;
    auto tie() const { return std::tuple(left, top, right, bottom, pw, ph); }
    bool operator<(const ShapeKey& o) const { return tie() < o.tie(); }
};

// Everything the synthesis reads from the exemplar.
struct Exemplar {
    int width = 0, height = 0;
    bool wraps = false;
    int dims = 0;
    std::vector<float> features;  // texel-major, dims each

    const float* at(int x, int y) const {
        return features.data() + (static_cast<std::size_t>(y) * width + x) * static_cast<std::size_t>(dims);
    }
    // Exemplar texel of patch-local (dx, dy) for the candidate at (u, v).
    int wrap_x(int x) const { return x >= width ? x - width : x; }
    int wrap_y(int y) const { return y >= height ? y - height : y; }
};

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

// FLANN index over the overlap descriptors of every candidate, for one shape.
struct ShapeIndex {
    std::vector<Cell> cells;
    std::vector<std::int32_t> cu, cv;
    Eigen::VectorXf mean;
    Eigen::MatrixXf basis;  // raw descriptor -> reduced
    int dims = 0;
    std::unique_ptr<detail::KnnIndex> index;

    std::size_t count() const { return cu.size(); }
};

std::vector<Cell> shape_cells(const ShapeKey& k, int ox, int oy) {
    std::vector<Cell> cells;
    const int tx = std::min(ox, k.pw), ty = std::min(oy, k.ph);
    if (k.left) add_strip_cells(cells, 0, 0, tx, k.ph, true);
    if (k.right) add_strip_cells(cells, k.pw - tx, 0, k.pw, k.ph, true);
    if (k.top) add_strip_cells(cells, 0, 0, k.pw, ty, false);
    if (k.bottom) add_strip_cells(cells, 0, k.ph - ty, k.pw, k.ph, false);
    return cells;
}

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

struct Choice {
    double cost;
    std::uint32_t candidate;
    bool operator<(const Choice& o) const {
        return cost != o.cost ? cost < o.cost : candidate < o.candidate;
    }
};

class Synthesizer {
public:
    Synthesizer(const Material& exemplar, const SynthOptions& o, SynthStats& stats)
        : opt_(o), stats_(stats) {
        ex_.width = exemplar.width;
        ex_.height = exemplar.height;
        ex_.wraps = exemplar.tileable;
        int raw_dims = 0;
        std::vector<float> raw, weights;
        bool standardize = false;
        if (o.features == FeatureSet::AllPlanes) {
            raw = detail::gradient_scaled_planes(exemplar, raw_dims);
            weights.assign(static_cast<std::size_t>(raw_dims), 1.f);
        } else {
            const detail::FeatureWeights fw{o.attenuation_weight, 1.f, o.normal_weight};
            raw_dims = detail::raw_feature_dims(exemplar, fw);
            raw = detail::raw_features(exemplar, fw);
            weights = detail::feature_weight_vector(exemplar, fw);
            standardize = o.standardize_features;
        }
        const auto space = detail::fit_feature_space(raw, raw_dims, o.pca_dims, standardize, weights);
        ex_.features = detail::project(space, raw, raw_dims, o.threads);
        ex_.dims = space.dims();
        stats_.feature_dims = ex_.dims;
        stats_.feature_variance_kept = space.variance_kept;

        const int small = std::min(ex_.width, ex_.height);
        patch_ = o.patch > 0 ? o.patch : std::min(small, std::clamp(small / 2, 8, 32));
        overlap_ = o.overlap > 0 ? o.overlap : std::max(2, patch_ / 4);
        if (o.overlap <= 0 && 2 * overlap_ >= patch_) overlap_ = std::max(1, (patch_ - 1) / 2);
        if (patch_ > small)
            throw InputError("synthesis: patch " + std::to_string(patch_) + " exceeds the " +
                             std::to_string(ex_.width) + "x" + std::to_string(ex_.height) +
                             " exemplar");
        if (patch_ < 3 || overlap_ < 1 || 2 * overlap_ >= patch_)
            throw InputError("synthesis: overlap " + std::to_string(overlap_) +
                             " must be at least 1 and less than half the patch (" +
                             std::to_string(patch_) + ")");
        xs_ = layout_axis(o.width, patch_, overlap_, o.tileable);
        ys_ = layout_axis(o.height, patch_, overlap_, o.tileable);
        stats_.patch = patch_;
        stats_.overlap = std::min(xs_.overlap, ys_.overlap);
        stats_.grid.x = xs_.start;
        stats_.grid.y = ys_.start;
        stats_.grid.overlap_x = xs_.overlap;
        stats_.grid.overlap_y = ys_.overlap;
    }

    CoordMap run(Progress& progress) {
        const int nx = static_cast<int>(xs_.start.size()), ny = static_cast<int>(ys_.start.size());
        const std::size_t out_n = static_cast<std::size_t>(opt_.width) * opt_.height;
        src_.assign(out_n, -1);
        placed_u_.assign(static_cast<std::size_t>(nx) * ny, -1);
        placed_v_.assign(placed_u_.size(), -1);
        progress.begin("synth: placing patches", double(nx) * ny);
        double sum_overlap = 0.0, sum_cut = 0.0, sum_ratio = 0.0;
        int n_overlap = 0, n_cut = 0, n_ratio = 0;
        int done = 0;
        for (int i = 0; i < ny; ++i)
            for (int j = 0; j < nx; ++j) {
                const PatchOutcome r = place(i, j, nx, ny);
                if (r.constrained) {
                    sum_overlap += r.overlap_error;
                    ++n_overlap;
                    sum_cut += r.cut_error;
                    n_cut += r.cut_texels;
                }
                if (r.recall_checked) {
                    ++stats_.recall_queries;
                    stats_.recall_hits += r.recall_hit ? 1 : 0;
                    if (r.exact_best > 0.0) {
                        sum_ratio += r.found_best / r.exact_best;
                        ++n_ratio;
                    }
                }
                progress.update(double(++done));
            }
        stats_.patches = nx * ny;
        stats_.mean_overlap_error = n_overlap ? sum_overlap / n_overlap : 0.0;
        stats_.mean_cut_error = n_cut ? sum_cut / n_cut : 0.0;
        stats_.recall_error_ratio = n_ratio ? sum_ratio / n_ratio : 1.0;
        progress.end(std::to_string(nx * ny) + " patches of " + std::to_string(patch_) +
                     " (overlap " + std::to_string(stats_.overlap) + ")");

        CoordMap map;
        map.width = opt_.width;
        map.height = opt_.height;
        map.exemplar_width = ex_.width;
        map.exemplar_height = ex_.height;
        map.x.resize(out_n);
        map.y.resize(out_n);
        for (std::size_t t = 0; t < out_n; ++t) {
            map.x[t] = src_[t] % ex_.width;
            map.y[t] = src_[t] / ex_.width;
        }
        return map;
    }

    double index_seconds() const { return index_seconds_; }

private:
    struct PatchOutcome {
        bool constrained = false;
        double overlap_error = 0.0;  // mean per texel
        double cut_error = 0.0;      // sum along the cut
        int cut_texels = 0;
        bool recall_checked = false, recall_hit = false;
        double exact_best = 0.0, found_best = 0.0;
    };
    struct Constraint {
        int dx, dy;
        const float* old;
    };

    int out_x(int x) const { return x >= opt_.width ? x - opt_.width : x; }
    int out_y(int y) const { return y >= opt_.height ? y - opt_.height : y; }

    ShapeIndex& shape_index(const ShapeKey& key) {
        auto it = indices_.find(key);
        if (it == indices_.end()) {
            const auto t0 = Clock::now();
            it = indices_.emplace(key, build_shape_index(ex_, key, xs_.overlap, ys_.overlap,
                                                         opt_.descriptor_dims, opt_.threads))
                     .first;
            index_seconds_ += seconds_since(t0);
        }
        return *it->second;
    }

    double exact_cost(const std::vector<Constraint>& cons, int u, int v) const {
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

    // Chebyshev distance between exemplar positions, toroidal when the exemplar tiles.
    int position_distance(int u0, int v0, int u1, int v1) const {
        int dx = std::abs(u0 - u1), dy = std::abs(v0 - v1);
        if (ex_.wraps) {
            dx = std::min(dx, ex_.width - dx);
            dy = std::min(dy, ex_.height - dy);
        }
        return std::max(dx, dy);
    }

    PatchOutcome place(int i, int j, int nx, int ny) {
        PatchOutcome r;
        const int x0 = xs_.start[static_cast<std::size_t>(j)], y0 = ys_.start[static_cast<std::size_t>(i)];
        const int pw = xs_.size[static_cast<std::size_t>(j)], ph = ys_.size[static_cast<std::size_t>(i)];
        const std::size_t pidx = static_cast<std::size_t>(i) * nx + j;
        std::mt19937_64 rng(splitmix64(opt_.seed ^ splitmix64(pidx + 1)));
        // Which direct neighbours are placed decides the overlap shape.
        auto placed = [&](int ii, int jj) {
            if (!opt_.tileable && (ii < 0 || jj < 0 || ii >= ny || jj >= nx)) return false;
            ii = (ii + ny) % ny;
            jj = (jj + nx) % nx;
            const std::size_t n = static_cast<std::size_t>(ii) * nx + jj;
            return n != pidx && placed_u_[n] >= 0;
        };
        const ShapeKey key{placed(i, j - 1), placed(i - 1, j), placed(i, j + 1), placed(i + 1, j), pw, ph};

        // What is already placed under the footprint.
        std::vector<Constraint> cons;
        std::vector<std::uint8_t> written(static_cast<std::size_t>(pw) * ph, 0);
        for (int dy = 0; dy < ph; ++dy)
            for (int dx = 0; dx < pw; ++dx) {
                const std::int32_t s = src_[static_cast<std::size_t>(out_y(y0 + dy)) * opt_.width +
                                            out_x(x0 + dx)];
                if (s < 0) continue;
                written[static_cast<std::size_t>(dy) * pw + dx] = 1;
                cons.push_back({dx, dy, ex_.features.data() + static_cast<std::size_t>(s) * ex_.dims});
            }

        // Continuations of the placed neighbours: choosing one would copy the exemplar verbatim.
        std::vector<std::pair<int, int>> continuations;
        if (!opt_.allow_verbatim)
            for (int di = -1; di <= 1; ++di)
                for (int dj = -1; dj <= 1; ++dj) {
                    if (di == 0 && dj == 0) continue;
                    int ii = i + di, jj = j + dj, sx = 0, sy = 0;
                    if (jj < 0 || jj >= nx) {
                        if (!opt_.tileable) continue;
                        sx = jj < 0 ? -opt_.width : opt_.width;
                        jj = (jj + nx) % nx;
                    }
                    if (ii < 0 || ii >= ny) {
                        if (!opt_.tileable) continue;
                        sy = ii < 0 ? -opt_.height : opt_.height;
                        ii = (ii + ny) % ny;
                    }
                    const std::size_t nidx = static_cast<std::size_t>(ii) * nx + jj;
                    if (nidx == pidx || placed_u_[nidx] < 0) continue;
                    const int ddx = x0 - (xs_.start[static_cast<std::size_t>(jj)] + sx);
                    const int ddy = y0 - (ys_.start[static_cast<std::size_t>(ii)] + sy);
                    continuations.emplace_back(placed_u_[nidx] + ddx, placed_v_[nidx] + ddy);
                }
        const int jump = std::max(1, std::min(xs_.overlap, ys_.overlap) / 2);
        auto excluded = [&](int u, int v) {
            for (auto [cu, cv] : continuations) {
                if (ex_.wraps) {
                    cu = (cu % ex_.width + ex_.width) % ex_.width;
                    cv = (cv % ex_.height + ex_.height) % ex_.height;
                }
                if (position_distance(u, v, cu, cv) <= jump) return true;
            }
            return false;
        };

        std::vector<std::int32_t> cu, cv;
        int u = 0, v = 0;
        Cut chosen_cut;
        if (cons.empty()) {
            candidate_positions(ex_, pw, ph, cu, cv);
            const std::size_t pick = rng() % cu.size();
            u = cu[pick];
            v = cv[pick];
            chosen_cut.keep.assign(static_cast<std::size_t>(pw) * ph, 0);
        } else {
            r.constrained = true;
            std::vector<Choice> choices;
            const ShapeIndex* shape = nullptr;
            const bool closing = key.right || key.bottom;
            // A patch that closes the torus (placed sides on the right or below) must match three
            // or four sides; its seams are the output's wrap seams. There are only about
            // nx + ny of them, so they afford the exact error of every candidate position, up
            // to a bound on the work (candidate positions x overlap texels; a 64x64 exemplar
            // with 32x32 patches needs under 1 M): beyond it (large tileable exemplars) they
            // take FLANN's 16x wider shortlist.
            const std::size_t positions =
                ex_.wraps ? std::size_t(ex_.width) * ex_.height
                          : std::size_t(ex_.width - pw + 1) * std::size_t(ex_.height - ph + 1);
            const bool exhaustive = closing && opt_.closing_exhaustive &&
                                    positions * cons.size() <= kExhaustiveWork;
            if (opt_.search == CandidateSearch::BruteForce || exhaustive) {
                candidate_positions(ex_, pw, ph, cu, cv);
                choices = brute_force(cons, cu, cv, excluded);
            } else {
                shape = &shape_index(key);
                choices = flann_candidates(*shape, cons, x0, y0, excluded,
                                           closing ? (opt_.closing_exhaustive ? 16 : 4) : 1);
                if (opt_.measure_recall) {
                    const auto exact = brute_force(cons, shape->cu, shape->cv, excluded);
                    if (!exact.empty() && !choices.empty()) {
                        r.recall_checked = true;
                        r.exact_best = exact.front().cost;
                        r.found_best = choices.front().cost;
                        r.recall_hit = choices.front().cost <= exact.front().cost;
                    }
                }
            }
            const auto& pu = shape ? shape->cu : cu;
            const auto& pv = shape ? shape->cv : cv;
            std::sort(choices.begin(), choices.end());
            // A closing patch has the hardest match to make; it takes the best candidate rather
            // than a near-best one, and compares the cuts of many more candidates.
            const double tol = closing ? 0.0 : double(opt_.tolerance);
            // The shortlist by overlap error is re-ranked by the cost of its best boundary cut:
            // what the seam will show, not the error the cut will hide.
            const std::size_t n_cut = std::min<std::size_t>(
                choices.size(), static_cast<std::size_t>(std::max(1, closing ? opt_.closing_cut_candidates : opt_.cut_candidates)));
            if (n_cut == 0) throw std::logic_error("synthesis: no candidate patch");
            std::vector<Cut> cuts(n_cut);
            const auto placed_here = placed_features(x0, y0, pw, ph);
            parallel_for(n_cut, opt_.threads, 1, [&](std::size_t b, std::size_t en) {
                for (std::size_t c = b; c < en; ++c)
                    cuts[c] = boundary_cut(key, placed_here, pu[choices[c].candidate], pv[choices[c].candidate]);
            });
            std::vector<Choice> by_cut(n_cut);
            for (std::size_t c = 0; c < n_cut; ++c) by_cut[c] = {cuts[c].cost, static_cast<std::uint32_t>(c)};
            std::sort(by_cut.begin(), by_cut.end());
            const double threshold = by_cut[0].cost * (1.0 + tol);
            std::size_t near = 1;
            while (near < by_cut.size() && by_cut[near].cost <= threshold) ++near;
            const std::size_t pick = by_cut[rng() % near].candidate;
            u = pu[choices[pick].candidate];
            v = pv[choices[pick].candidate];
            r.overlap_error = choices[pick].cost / double(cons.size());
            chosen_cut = std::move(cuts[pick]);
        }
        placed_u_[pidx] = u;
        placed_v_[pidx] = v;

        // The cut of the chosen candidate was computed while choosing it.
        const Cut& cut = chosen_cut;
        r.cut_error = cut.cost;
        r.cut_texels = cut.texels;
        const auto& keep = cut.keep;
        for (int dy = 0; dy < ph; ++dy)
            for (int dx = 0; dx < pw; ++dx) {
                const std::size_t l = static_cast<std::size_t>(dy) * pw + dx;
                if (written[l] && keep[l]) continue;
                const int sx = ex_.wrap_x(u + dx), sy = ex_.wrap_y(v + dy);
                src_[static_cast<std::size_t>(out_y(y0 + dy)) * opt_.width + out_x(x0 + dx)] =
                    sy * ex_.width + sx;
            }
        return r;
    }

    struct Cut {
        std::vector<std::uint8_t> keep;  // patch-local: 1 keeps the placed texel
        double cost = 0.0;               // summed squared feature difference across the cut
        int texels = 0;                  // path length
    };

    // Features of the placed texels under a footprint and one texel around it (null where
    // nothing is placed or outside a non-tileable output), looked up once per patch.
    std::vector<const float*> placed_features(int x0, int y0, int pw, int ph) const {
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

    Cut boundary_cut(const ShapeKey& key, const std::vector<const float*>& placed, int u,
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

    template <class Excluded>
    std::vector<Choice> brute_force(const std::vector<Constraint>& cons,
                                    const std::vector<std::int32_t>& cu,
                                    const std::vector<std::int32_t>& cv, Excluded excluded) const {
        std::vector<double> cost(cu.size());
        parallel_for(cu.size(), opt_.threads, 64, [&](std::size_t b, std::size_t en) {
            for (std::size_t c = b; c < en; ++c) cost[c] = exact_cost(cons, cu[c], cv[c]);
        });
        std::vector<Choice> all, kept;
        for (std::size_t c = 0; c < cu.size(); ++c) {
            all.push_back({cost[c], static_cast<std::uint32_t>(c)});
            if (!excluded(cu[c], cv[c])) kept.push_back(all.back());
        }
        auto& out = kept.empty() ? all : kept;
        std::sort(out.begin(), out.end());
        return out;
    }

    template <class Excluded>
    std::vector<Choice> flann_candidates(const ShapeIndex& s, const std::vector<Constraint>& cons,
                                         int x0, int y0, Excluded excluded, int widen) const {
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
            s.count(), static_cast<std::size_t>(std::max(1, opt_.candidates) * widen) *
                           (opt_.allow_verbatim ? 1 : 2));
        std::vector<std::size_t> idx;
        s.index->knn(q.data(), want, idx);
        // Exact error of the first `candidates` that are not excluded (of all, if none is left).
        const std::size_t keep = static_cast<std::size_t>(std::max(1, opt_.candidates) * widen);
        std::vector<Choice> out;
        for (std::size_t k = 0; k < idx.size() && out.size() < keep; ++k)
            if (idx[k] < s.count() && !excluded(s.cu[idx[k]], s.cv[idx[k]]))
                out.push_back({exact_cost(cons, s.cu[idx[k]], s.cv[idx[k]]), static_cast<std::uint32_t>(idx[k])});
        if (out.empty())
            for (std::size_t k = 0; k < idx.size() && out.size() < keep; ++k)
                if (idx[k] < s.count())
                    out.push_back({exact_cost(cons, s.cu[idx[k]], s.cv[idx[k]]), static_cast<std::uint32_t>(idx[k])});
        std::sort(out.begin(), out.end());
        return out;
    }

    SynthOptions opt_;
    SynthStats& stats_;
    Exemplar ex_;
    int patch_ = 0, overlap_ = 0;
    AxisLayout xs_, ys_;
    std::vector<std::int32_t> src_;  // exemplar texel index of every output texel, -1: not yet
    std::vector<int> placed_u_, placed_v_;
    std::map<ShapeKey, std::unique_ptr<ShapeIndex>> indices_;
    double index_seconds_ = 0.0;
    static constexpr std::size_t kExhaustiveWork = std::size_t(8) << 20;
};

void check_options(const Material& exemplar, const SynthOptions& o) {
    validate(exemplar, "exemplar");
    if (o.width <= 0 || o.height <= 0)
        throw InputError("synthesis: output size " + std::to_string(o.width) + "x" +
                         std::to_string(o.height) + " must be positive");
    if (o.patch < 0 || o.overlap < 0)
        throw InputError("synthesis: patch and overlap must be positive (0: automatic)");
    if (!(o.tolerance >= 0.f) || !(o.attenuation_weight >= 0.f) || !(o.normal_weight >= 0.f))
        throw InputError("synthesis: tolerance and feature weights must be >= 0");
    if (o.candidates < 1) throw InputError("synthesis: at least one candidate is needed");
}

}  // namespace

CoordMap synthesize_map(const Material& exemplar, const SynthOptions& options, Progress& progress,
                        SynthStats* stats) {
    check_options(exemplar, options);
    SynthStats local;
    SynthStats& st = stats ? *stats : local;
    st = SynthStats{};
    const auto t0 = Clock::now();
    // Synthesis draws from the exemplar's window: the region every layer holds (a capture
    // window's layers also hold what oblique rays saw beyond it, which differs per layer).
    std::optional<Material> cropped;
    if (exemplar.extends_beyond_window()) cropped = crop_to_window(exemplar);
    // The feature space (per-layer features, their PCA and projection) grows with the layer
    // count: a stage of its own, so that a deep exemplar does not sit silent before placing.
    progress.begin("synth: features of " + std::to_string(exemplar.layer_count()) + " layer(s)",
                   1.0);
    Synthesizer s(cropped ? *cropped : exemplar, options, st);
    const double setup = seconds_since(t0);
    char summary[128];
    std::snprintf(summary, sizeof summary, "%d feature dimensions (%.0f%% of the variance), %.2f s",
                  st.feature_dims, 100.0 * st.feature_variance_kept, setup);
    progress.end(summary);
    const auto t1 = Clock::now();
    CoordMap map = s.run(progress);
    // Shape indices are built lazily while placing; account them as indexing.
    st.seconds_index = setup + s.index_seconds();
    st.seconds_place = seconds_since(t1) - s.index_seconds();
    return map;
}

SynthResult synthesize(const Material& exemplar, const SynthOptions& options, Progress& progress) {
    SynthResult result;
    result.map = synthesize_map(exemplar, options, progress, &result.stats);
    const auto t0 = Clock::now();
    result.material = apply_coord_map(exemplar, result.map, options.tileable, options.threads,
                                      "synthesized map", &progress);
    result.stats.seconds_apply = seconds_since(t0);
    return result;
}

}  // namespace lvst::synth
