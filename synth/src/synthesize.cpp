// Patch-based synthesis (see synthesize.hpp): the pipeline. The exemplar's per-texel features
// and the patch grid are set up once; patches are then placed in raster order (place_patch.cpp,
// candidate_search.cpp, seam_cut.cpp), each overlapping its already-placed neighbours; the
// output's source texels become the exemplar-coordinate map, which synthesize() applies to
// every plane of every layer.
#include <lvst/synth/synthesize.hpp>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include <lvst/runtime/error.hpp>

#include "features.hpp"
#include "synthesizer.hpp"

namespace lvst::synth {

namespace detail {

namespace {

// Takes the exemplar and the options; gives its per-texel features in the reduced space (every
// non-constant plane scaled by its gradient, or a and Kd standardized), and records their
// dimensions and the variance PCA kept.
Exemplar exemplar_features(const Material& exemplar, const SynthOptions& o,
                           const SynthTuning& tune, SynthStats& stats) {
    Exemplar ex;
    ex.width = exemplar.width;
    ex.height = exemplar.height;
    ex.wraps = exemplar.tileable;
    int raw_dims = 0;
    std::vector<float> raw, weights;
    bool standardize = false;
    if (o.features == FeatureSet::AllPlanes) {
        raw = gradient_scaled_planes(exemplar, raw_dims);
        weights.assign(static_cast<std::size_t>(raw_dims), 1.f);
    } else {
        const FeatureWeights fw{tune.attenuation_weight, 1.f, o.normal_weight};
        raw_dims = raw_feature_dims(exemplar, fw);
        raw = raw_features(exemplar, fw);
        weights = feature_weight_vector(exemplar, fw);
        standardize = true;
    }
    const auto space = fit_feature_space(raw, raw_dims, o.pca_dims, standardize, weights);
    ex.features = project(space, raw, raw_dims, o.threads);
    ex.dims = space.dims();
    stats.feature_dims = ex.dims;
    stats.feature_variance_kept = space.variance_kept;
    return ex;
}

}  // namespace

Synthesizer::Synthesizer(const Material& exemplar, const SynthOptions& o, SynthStats& stats)
    : opt_(o), stats_(stats) {
    ex_ = exemplar_features(exemplar, o, tune_, stats_);
    choose_patch_size();
    lay_out_grid();
}

// The patch side and overlap: the options', or defaults from the exemplar's size. Throws
// InputError when they do not fit the exemplar.
void Synthesizer::choose_patch_size() {
    const SynthOptions& o = opt_;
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
}

// The patch grid along both output axes, reported in the stats.
void Synthesizer::lay_out_grid() {
    const SynthOptions& o = opt_;
    xs_ = layout_axis(o.width, patch_, overlap_, o.tileable);
    ys_ = layout_axis(o.height, patch_, overlap_, o.tileable);
    stats_.patch = patch_;
    stats_.overlap = std::min(xs_.overlap, ys_.overlap);
    stats_.grid.x = xs_.start;
    stats_.grid.y = ys_.start;
    stats_.grid.overlap_x = xs_.overlap;
    stats_.grid.overlap_y = ys_.overlap;
}

CoordMap Synthesizer::run(Progress& progress) {
    place_all(progress);
    return coord_map();
}

// Places every patch in raster order, accumulating the stats' error means and recall.
void Synthesizer::place_all(Progress& progress) {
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
}

// The output's source texels as exemplar coordinates.
CoordMap Synthesizer::coord_map() const {
    const std::size_t out_n = static_cast<std::size_t>(opt_.width) * opt_.height;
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

}  // namespace detail

namespace {

void check_options(const Material& exemplar, const SynthOptions& o) {
    validate(exemplar, "exemplar");
    if (o.width <= 0 || o.height <= 0)
        throw InputError("synthesis: output size " + std::to_string(o.width) + "x" +
                         std::to_string(o.height) + " must be positive");
    if (o.patch < 0 || o.overlap < 0)
        throw InputError("synthesis: patch and overlap must be positive (0: automatic)");
    if (!(o.normal_weight >= 0.f)) throw InputError("synthesis: the normal weight must be >= 0");
}

}  // namespace

CoordMap synthesize_map(const Material& exemplar, const SynthOptions& options, Progress& progress,
                        SynthStats* stats) {
    check_options(exemplar, options);
    SynthStats local;
    SynthStats& st = stats ? *stats : local;
    st = SynthStats{};
    const auto t0 = detail::Clock::now();
    // Synthesis draws from the exemplar's window: the region every layer holds (a capture
    // window's layers also hold what oblique rays saw beyond it, which differs per layer).
    std::optional<Material> cropped;
    if (exemplar.extends_beyond_window()) cropped = crop_to_window(exemplar);
    // The feature space (per-layer features, their PCA and projection) grows with the layer
    // count: a stage of its own, so that a deep exemplar does not sit silent before placing.
    progress.begin("synth: features of " + std::to_string(exemplar.layer_count()) + " layer(s)",
                   1.0);
    detail::Synthesizer s(cropped ? *cropped : exemplar, options, st);
    const double setup = detail::seconds_since(t0);
    char summary[128];
    std::snprintf(summary, sizeof summary, "%d feature dimensions (%.0f%% of the variance), %.2f s",
                  st.feature_dims, 100.0 * st.feature_variance_kept, setup);
    progress.end(summary);
    const auto t1 = detail::Clock::now();
    CoordMap map = s.run(progress);
    // Shape indices are built lazily while placing; account them as indexing.
    st.seconds_index = setup + s.index_seconds();
    st.seconds_place = detail::seconds_since(t1) - s.index_seconds();
    return map;
}

SynthResult synthesize(const Material& exemplar, const SynthOptions& options, Progress& progress) {
    SynthResult result;
    result.map = synthesize_map(exemplar, options, progress, &result.stats);
    const auto t0 = detail::Clock::now();
    result.material = apply_coord_map(exemplar, result.map, options.tileable, options.threads,
                                      "synthesized map", &progress);
    result.stats.seconds_apply = detail::seconds_since(t0);
    return result;
}

}  // namespace lvst::synth
