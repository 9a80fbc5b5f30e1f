#pragma once
// The state the synthesis stages share (private to lvst::synth). One Synthesizer makes one map:
// it holds the exemplar's features, the patch grid, the output's source texels as they are
// placed and the search index of every overlap shape met so far. Its stages live by concept:
//   synthesize.cpp        features, patch size and grid, the raster loop, the map, the API
//   patch_grid.cpp        patch starts and sizes along one output axis
//   place_patch.cpp       one patch: its overlap, the shortlist, the choice, writing it
//   candidate_search.cpp  candidate positions, overlap descriptors, FLANN and exhaustive search
//   seam_cut.cpp          minimum-error boundary cuts through the overlap
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/synth/coord_map.hpp>
#include <lvst/synth/synthesize.hpp>

#include "knn_index.hpp"
#include "tuning.hpp"

namespace lvst::synth::detail {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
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

// Takes the output extent along the axis, the patch side and overlap and whether the axis wraps;
// gives the layout (its overlap may shrink on a small wrapping axis). Throws InputError for a
// wrapping axis too small for two patches.
AxisLayout layout_axis(int extent, int patch, int overlap, bool wrap);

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
                         std::vector<std::int32_t>& v);

// A rectangle of a patch, patch-local, half-open.
struct Cell {
    int x0, y0, x1, y1;
};

// An overlap shape: which direct neighbours are placed, and the patch size.
struct ShapeKey {
    bool left, top, right, bottom;
    int pw, ph;
    auto tie() const { return std::tuple(left, top, right, bottom, pw, ph); }
    bool operator<(const ShapeKey& o) const { return tie() < o.tie(); }
};

// FLANN index over the overlap descriptors of every candidate, for one shape.
struct ShapeIndex {
    std::vector<Cell> cells;
    std::vector<std::int32_t> cu, cv;
    Eigen::VectorXf mean;
    Eigen::MatrixXf basis;  // raw descriptor -> reduced
    int dims = 0;
    std::unique_ptr<KnnIndex> index;

    std::size_t count() const { return cu.size(); }
};

// Takes the exemplar, a shape, the overlaps along x and y and the descriptor dimensions; gives
// the shape's candidate positions, their PCA-reduced cell means and the k-d tree over them.
std::unique_ptr<ShapeIndex> build_shape_index(const Exemplar& ex, const ShapeKey& key, int ox,
                                              int oy, int descriptor_dims, int threads);

// A candidate (an index into a list of positions) and its cost; ordered by cost, then index,
// so that sorting is a function of the costs only.
struct Choice {
    double cost;
    std::uint32_t candidate;
    bool operator<(const Choice& o) const {
        return cost != o.cost ? cost < o.cost : candidate < o.candidate;
    }
};

// A placed output texel under the patch footprint: patch-local position and its features.
struct Constraint {
    int dx, dy;
    const float* old;
};

// The candidates that would continue a placed neighbour's source (within `jump` texels of the
// position that continues the exemplar across the seam): choosing one would copy the exemplar
// verbatim, so the search skips them.
struct ContinuationFilter {
    const Exemplar* ex = nullptr;
    std::vector<std::pair<int, int>> continuations;
    int jump = 1;

    bool excludes(int u, int v) const;
};

// A boundary cut through a patch's overlap.
struct Cut {
    std::vector<std::uint8_t> keep;  // patch-local: 1 keeps the placed texel
    double cost = 0.0;               // summed squared feature difference across the cut
    int texels = 0;                  // path length
};

// Where a patch goes in the output: grid row and column, footprint, index and overlap shape.
struct PatchSite {
    int row = 0, column = 0;
    int x0 = 0, y0 = 0, pw = 0, ph = 0;
    std::size_t index = 0;
    ShapeKey key{};
};

// What is already placed under a patch's footprint.
struct Overlap {
    std::vector<Constraint> constraints;
    std::vector<std::uint8_t> written;  // patch-local: 1 where an output texel is placed
};

// The candidates of a constrained patch, best overlap error first. Their positions are the
// shape index's when the search used one, otherwise `u`, `v`.
struct Shortlist {
    std::vector<Choice> choices;
    const ShapeIndex* shape = nullptr;
    std::vector<std::int32_t> u, v;

    int u_of(std::uint32_t c) const { return shape ? shape->cu[c] : u[c]; }
    int v_of(std::uint32_t c) const { return shape ? shape->cv[c] : v[c]; }
};

// The source position chosen for a patch and the cut that joins it to what is placed.
struct Placement {
    int u = 0, v = 0;
    double overlap_cost = 0.0;  // summed over the overlap texels
    Cut cut;
};

// What placing one patch measured, for SynthStats.
struct PatchOutcome {
    bool constrained = false;
    double overlap_error = 0.0;  // mean per texel
    double cut_error = 0.0;      // sum along the cut
    int cut_texels = 0;
    bool recall_checked = false, recall_hit = false;
    double exact_best = 0.0, found_best = 0.0;
};

class Synthesizer {
public:
    // Takes the exemplar (cropped to its window) and the checked options; computes the
    // features and the patch grid. Throws InputError for a patch or overlap that does not fit.
    Synthesizer(const Material& exemplar, const SynthOptions& o, SynthStats& stats);

    // Places every patch in raster order; gives the exemplar-coordinate map.
    CoordMap run(Progress& progress);

    // Time spent building shape indices while placing (they are built lazily).
    double index_seconds() const { return index_seconds_; }

private:
    // synthesize.cpp
    void choose_patch_size();
    void lay_out_grid();
    void place_all(Progress& progress);
    CoordMap coord_map() const;

    // place_patch.cpp
    PatchOutcome place(int i, int j, int nx, int ny);
    PatchSite patch_site(int i, int j, int nx, int ny) const;
    Overlap placed_under(const PatchSite& site) const;
    ContinuationFilter continuation_filter(const PatchSite& site, int nx, int ny) const;
    Placement unconstrained_placement(const PatchSite& site, std::mt19937_64& rng) const;
    Shortlist shortlist(const PatchSite& site, const std::vector<Constraint>& cons,
                        const ContinuationFilter& excluded, bool closing, PatchOutcome& r);
    Placement choose_by_cut(const PatchSite& site, const Shortlist& list, bool closing,
                            std::mt19937_64& rng) const;
    void write_patch(const PatchSite& site, const Overlap& overlap, const Placement& p);

    // candidate_search.cpp
    ShapeIndex& shape_index(const ShapeKey& key);
    double exact_cost(const std::vector<Constraint>& cons, int u, int v) const;
    std::vector<Choice> brute_force(const std::vector<Constraint>& cons,
                                    const std::vector<std::int32_t>& cu,
                                    const std::vector<std::int32_t>& cv,
                                    const ContinuationFilter& excluded) const;
    std::vector<Choice> flann_candidates(const ShapeIndex& s, const std::vector<Constraint>& cons,
                                         int x0, int y0, const ContinuationFilter& excluded,
                                         int widen) const;
    void check_recall(const ShapeIndex& s, const std::vector<Constraint>& cons,
                      const ContinuationFilter& excluded, const std::vector<Choice>& found,
                      PatchOutcome& r) const;

    // seam_cut.cpp
    std::vector<const float*> placed_features(int x0, int y0, int pw, int ph) const;
    Cut boundary_cut(const ShapeKey& key, const std::vector<const float*>& placed, int u,
                     int v) const;

    int out_x(int x) const { return x >= opt_.width ? x - opt_.width : x; }
    int out_y(int y) const { return y >= opt_.height ? y - opt_.height : y; }

    SynthOptions opt_;
    SynthTuning tune_;
    SynthStats& stats_;
    Exemplar ex_;
    int patch_ = 0, overlap_ = 0;
    AxisLayout xs_, ys_;
    std::vector<std::int32_t> src_;  // exemplar texel index of every output texel, -1: not yet
    std::vector<int> placed_u_, placed_v_;
    std::map<ShapeKey, std::unique_ptr<ShapeIndex>> indices_;
    double index_seconds_ = 0.0;
};

}  // namespace lvst::synth::detail
