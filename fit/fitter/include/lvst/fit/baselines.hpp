#pragma once
// What an LVST is measured against (`lvst eval --baselines`; docs/fitting.md,
// "Evaluation and baselines"): on the same evaluation images and with the same whole-image
// error figures as evaluate_material(),
//   kNN       the raw training BTF, interpolated between directions: the k nearest training
//             samples in 6-D direction space (wi, wo concatenated, both unit vectors) under
//             inverse-distance weights 1/d^4 (an exact match returns that sample alone);
//   PCA       a full-matrix PCA of the training BTF per colour channel (samples x pixels, mean
//             image removed) with as many components as fit in the LVST's storage, the
//             coefficients of a new direction blended from the training samples' by the kNN
//             weights;
//   one layer fit_material() with one diffuse layer at the middle of the LVST's height range,
//             on the same training samples.
// "Floats stored" counts every value a method keeps to answer a query: for an LVST the sizes of
// its layers' planes; for kNN every training value (3 per pixel per sample, whatever its bit
// depth); for PCA components x (pixels + samples) + pixels per channel.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::fit {

struct BaselineReport {
    std::string method;  // "lvst", "knn", "pca", "one_layer" (the JSON key)
    std::string label;   // for tables, e.g. "PCA (7 comp.)"
    EvaluationReport error;
    std::size_t floats = 0;      // values stored, see the header comment
    double build_seconds = 0.0;  // fit / PCA / k-d tree build; -1: unknown (an LVST without
                                 // fit information)
    double eval_seconds = 0.0;   // predicting and comparing every evaluation image
    int components = 0;          // PCA only
    float height = 0.f;          // one layer only: its height
};

// ----- kNN in direction space -----

struct KnnOptions {
    int k = 4;           // neighbours (fewer when the training set is smaller)
    double power = 4.0;  // weights 1 / d^power, d the 6-D Euclidean distance
    // Squared 6-D distance below which a query is an exact match of a training direction
    // (1e-8: about 0.006 degrees, far below any capture's angular resolution).
    double exact_d2 = 1e-8;
};

// An exact k-d tree (FLANN, a single tree searched without a check limit) over the training
// directions. Deterministic: the same query always gives the same neighbours and weights.
class DirectionKnn {
public:
    struct Neighbour {
        std::size_t index = 0;  // into the direction list given to the constructor
        double weight = 0.0;    // weights of one query sum to 1
    };

    // `dirs` must not be empty (InputError otherwise). options.k >= 1.
    explicit DirectionKnn(std::span<const DirectionPair> dirs, const KnnOptions& options = {});
    ~DirectionKnn();
    DirectionKnn(DirectionKnn&&) noexcept;
    DirectionKnn& operator=(DirectionKnn&&) noexcept;

    // The neighbours of `d` and their normalised weights, nearest first. Thread safe.
    std::vector<Neighbour> query(const DirectionPair& d) const;
    std::size_t size() const { return size_; }

    // The 6-D point of a direction pair: (wi.x, wi.y, wi.z, wo.x, wo.y, wo.z).
    static std::array<float, 6> point(const DirectionPair& d);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::size_t size_ = 0;
    KnnOptions options_;
};

// kNN interpolation of the training samples `train_ids` of `train` (all when empty), evaluated
// on the samples `eval_ids` of `eval` (all when empty). Sizes must agree (InputError naming
// the evaluation source otherwise).
BaselineReport evaluate_knn(const btf::SampleSource& train, std::span<const std::size_t> train_ids,
                            const btf::SampleSource& eval, std::span<const std::size_t> eval_ids,
                            const KnnOptions& options = {}, int threads = 0,
                            Progress* progress = nullptr);

// ----- PCA -----

struct PcaOptions {
    // Components per channel; -1: the most whose storage stays within `budget_floats`.
    int components = -1;
    std::size_t budget_floats = 0;  // total over the three channels (used when components < 0)
    // Randomized subspace iteration (Halko, Martinsson & Tropp, Finding structure with
    // randomness, 2011): a Gaussian start of components + oversample columns, then
    // power_iterations rounds of X X^T with re-orthonormalisation. 4 rounds bring the leading
    // components to the accuracy of a full SVD on BTF matrices, whose spectra fall fast.
    int oversample = 10;
    int power_iterations = 4;
    std::uint64_t seed = 1;  // of the Gaussian start: the result is deterministic for a seed
    // The training matrix of one channel (samples x pixels floats) must stay below this:
    // 6561 samples of 64x64 take 107 MB, of 192x192 967 MB. Above it: InputError.
    std::size_t max_matrix_bytes = std::size_t{2} << 30;
    KnnOptions knn;  // how coefficients of a new direction are blended
};

// Components per channel whose storage 3 (c (pixels + samples) + pixels) is the largest not
// above `budget_floats`, at most min(samples, pixels); 0 (the mean image alone) when even one
// component does not fit.
int pca_components_for_budget(std::size_t budget_floats, std::size_t pixels, std::size_t samples);
// 3 (components (pixels + samples) + pixels).
std::size_t pca_stored_floats(int components, std::size_t pixels, std::size_t samples);

class PcaModel {
public:
    // Builds the PCA of the samples `train_ids` of `train` (all when empty), `threads` for the
    // matrix products (the result does not depend on it). Throws InputError naming the source
    // when the matrix exceeds options.max_matrix_bytes or there are no samples.
    static PcaModel build(const btf::SampleSource& train, std::span<const std::size_t> train_ids,
                          const PcaOptions& options, int threads = 0);

    int components() const { return components_; }
    std::size_t samples() const { return samples_; }
    std::size_t pixels() const { return pixels_; }
    std::size_t stored_floats() const { return pca_stored_floats(components_, pixels_, samples_); }
    double build_seconds() const { return build_seconds_; }

    // The image (pixels * 3 linear floats) for the direction `d`: the mean plus the components
    // weighted by the kNN blend of the training coefficients.
    void predict(const DirectionPair& d, std::span<float> rgb) const;

private:
    int components_ = 0;
    std::size_t samples_ = 0, pixels_ = 0;
    double build_seconds_ = 0.0;
    std::array<std::vector<float>, 3> mean_;          // per channel: pixels
    std::array<std::vector<float>, 3> basis_;         // per channel: components x pixels
    std::array<std::vector<float>, 3> coefficients_;  // per channel: samples x components
    std::shared_ptr<const DirectionKnn> knn_;
};

BaselineReport evaluate_pca(const btf::SampleSource& train, std::span<const std::size_t> train_ids,
                            const btf::SampleSource& eval, std::span<const std::size_t> eval_ids,
                            const PcaOptions& options, int threads = 0,
                            Progress* progress = nullptr);

// ----- one layer -----

// fit_material() with one diffuse layer at `height` on the training samples (default fitter
// options, `seed` for the sample order), quantised to half floats as `lvst fit` stores it, then
// evaluated with `eval_options`.
BaselineReport evaluate_one_layer(const btf::SampleSource& train,
                                  std::span<const std::size_t> train_ids,
                                  const btf::SampleSource& eval,
                                  std::span<const std::size_t> eval_ids, float height,
                                  const EvalOptions& eval_options = {}, int threads = 0,
                                  std::uint64_t seed = 1, Progress* progress = nullptr);

// ----- all of them -----

struct BaselineOptions {
    bool knn = true, pca = true, one_layer = true;
    KnnOptions knn_options;
    PcaOptions pca_options;  // budget_floats is set from the LVST when components < 0
    EvalOptions eval;        // renders of the LVST and the one-layer fit
    std::uint64_t seed = 1;  // PCA start and the one-layer fit's sample order
};

// The LVST's own row (error over eval_ids, its stored floats, build_seconds from m.fit.seconds)
// followed by the selected baselines, in the order lvst, knn, pca, one_layer. The one-layer
// height is the middle of m's range (mean of its top and bottom layer heights).
std::vector<BaselineReport> evaluate_with_baselines(
    const Material& m, const btf::SampleSource& train, std::span<const std::size_t> train_ids,
    const btf::SampleSource& eval, std::span<const std::size_t> eval_ids,
    const BaselineOptions& options = {}, int threads = 0, Progress* progress = nullptr);

}  // namespace lvst::fit
