#include <lvst/fit/baselines.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SVD>

// FLANN 1.9.2's tree-copy code trips GCC's -Wnull-dereference (placement new into its pool);
// the warning is about the library's header, not this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#pragma GCC diagnostic pop

#include <lvst/fit/fitter.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::fit {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

// `ids`, or every index of a source of `count` samples when `ids` is empty.
std::vector<std::size_t> resolve_ids(std::span<const std::size_t> ids, std::size_t count,
                                     const std::string& name) {
    std::vector<std::size_t> out(ids.begin(), ids.end());
    if (out.empty()) {
        out.resize(count);
        std::iota(out.begin(), out.end(), std::size_t{0});
    }
    for (std::size_t k : out)
        if (k >= count) throw InputError(name, "sample index out of range");
    if (out.empty()) throw InputError(name, "no training samples");
    return out;
}

void check_same_size(const btf::SampleSource& train, const btf::SampleSource& eval) {
    if (train.width != eval.width || train.height != eval.height)
        throw InputError(eval.name, "evaluation images are " + std::to_string(eval.width) + "x" +
                                        std::to_string(eval.height) + " but the training set " +
                                        train.name + " is " + std::to_string(train.width) + "x" +
                                        std::to_string(train.height));
}

std::vector<DirectionPair> directions_of(const btf::SampleSource& s,
                                         const std::vector<std::size_t>& ids) {
    std::vector<DirectionPair> d;
    d.reserve(ids.size());
    for (std::size_t k : ids) d.push_back(s.directions[k]);
    return d;
}

}  // namespace

// ----- kNN -----

struct DirectionKnn::Impl {
    std::vector<float> points;  // size x 6, row-major; FLANN keeps a pointer into it
    std::unique_ptr<flann::KDTreeSingleIndex<flann::L2<float>>> index;
};

std::array<float, 6> DirectionKnn::point(const DirectionPair& d) {
    return {d.wi.x, d.wi.y, d.wi.z, d.wo.x, d.wo.y, d.wo.z};
}

DirectionKnn::DirectionKnn(std::span<const DirectionPair> dirs, const KnnOptions& options)
    : impl_(std::make_unique<Impl>()), size_(dirs.size()), options_(options) {
    if (dirs.empty()) throw InputError("kNN: no training directions");
    if (options.k < 1) throw InputError("kNN: k must be at least 1");
    impl_->points.reserve(dirs.size() * 6);
    for (const DirectionPair& d : dirs) {
        const auto p = point(d);
        impl_->points.insert(impl_->points.end(), p.begin(), p.end());
    }
    // A single k-d tree searched exhaustively (FLANN_CHECKS_UNLIMITED below) is exact, and its
    // build splits deterministically (unlike the randomised kd-forest, which seeds itself from
    // std::random_device): the same training set always gives the same neighbours.
    impl_->index = std::make_unique<flann::KDTreeSingleIndex<flann::L2<float>>>(
        flann::Matrix<float>(impl_->points.data(), dirs.size(), 6),
        flann::KDTreeSingleIndexParams(8, false));
    impl_->index->buildIndex();
}

DirectionKnn::~DirectionKnn() = default;
DirectionKnn::DirectionKnn(DirectionKnn&&) noexcept = default;
DirectionKnn& DirectionKnn::operator=(DirectionKnn&&) noexcept = default;

std::vector<DirectionKnn::Neighbour> DirectionKnn::query(const DirectionPair& d) const {
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(options_.k), size_);
    auto q = point(d);
    std::vector<std::size_t> ids(k);
    std::vector<float> dist(k);
    flann::Matrix<float> qm(q.data(), 1, 6);
    flann::Matrix<std::size_t> im(ids.data(), 1, k);
    flann::Matrix<float> dm(dist.data(), 1, k);
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0.f, true);
    impl_->index->knnSearch(qm, im, dm, k, params);

    // Distances again in double from the stored points (FLANN's are float squared distances):
    // the weights then depend only on the points, and ties are ordered by index.
    std::vector<std::pair<double, std::size_t>> found;
    found.reserve(k);
    for (std::size_t id : ids) {
        double d2 = 0.0;
        for (int c = 0; c < 6; ++c) {
            const double diff = double(impl_->points[id * 6 + c]) - double(q[c]);
            d2 += diff * diff;
        }
        found.emplace_back(d2, id);
    }
    std::sort(found.begin(), found.end());
    std::vector<Neighbour> out;
    if (found.front().first < options_.exact_d2) {
        out.push_back({found.front().second, 1.0});
        return out;
    }
    double total = 0.0;
    for (const auto& [d2, id] : found) {
        const double w = 1.0 / std::pow(d2, 0.5 * options_.power);
        out.push_back({id, w});
        total += w;
    }
    for (Neighbour& n : out) n.weight /= total;
    return out;
}

BaselineReport evaluate_knn(const btf::SampleSource& train, std::span<const std::size_t> train_ids,
                            const btf::SampleSource& eval, std::span<const std::size_t> eval_ids,
                            const KnnOptions& options, int threads, Progress* progress) {
    check_same_size(train, eval);
    const std::vector<std::size_t> ids = resolve_ids(train_ids, train.size(), train.name);
    const auto start = Clock::now();
    const std::vector<DirectionPair> dirs = directions_of(train, ids);
    const DirectionKnn knn(dirs, options);
    BaselineReport r;
    r.method = "knn";
    r.label = "kNN (k=" + std::to_string(options.k) + ")";
    r.build_seconds = seconds_since(start);
    const std::size_t values = static_cast<std::size_t>(train.width) * train.height * 3;
    r.floats = values * ids.size();

    const ImagePredictor predict = [&](std::size_t k, std::span<float> rgb, ValidityMask*) {
        // Each query decodes its (at most k) neighbours: the store keeps them compact, and a
        // decode costs less than the blend.
        thread_local std::vector<float> image;
        image.resize(values);
        std::fill(rgb.begin(), rgb.end(), 0.f);
        for (const DirectionKnn::Neighbour& n : knn.query(eval.directions[k])) {
            train.decode(ids[n.index], image);
            const float w = static_cast<float>(n.weight);
            for (std::size_t v = 0; v < values; ++v) rgb[v] += w * image[v];
        }
    };
    r.error = evaluate_predictor(predict, eval, eval_ids, threads, progress, "kNN");
    r.eval_seconds = r.error.seconds;
    return r;
}

// ----- PCA -----

std::size_t pca_stored_floats(int components, std::size_t pixels, std::size_t samples) {
    return 3 * (static_cast<std::size_t>(components) * (pixels + samples) + pixels);
}

int pca_components_for_budget(std::size_t budget_floats, std::size_t pixels, std::size_t samples) {
    const std::size_t per_channel = budget_floats / 3;
    if (per_channel <= pixels) return 0;
    const std::size_t c = (per_channel - pixels) / (pixels + samples);
    return static_cast<int>(std::min({c, pixels, samples}));
}

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix = Eigen::MatrixXf;

// The matrix products of the subspace iteration, split into fixed blocks over the output rows
// (each block one Eigen product): no reduction crosses blocks, so the result is the same for
// any thread count.
constexpr std::size_t kRowBlock = 128;

// Y = X A (X: samples x pixels, A: pixels x l).
Matrix times(const RowMatrix& x, const Matrix& a, int threads) {
    Matrix y(x.rows(), a.cols());
    const std::size_t blocks = (static_cast<std::size_t>(x.rows()) + kRowBlock - 1) / kRowBlock;
    parallel_for(blocks, threads, 1, [&](std::size_t b0, std::size_t b1) {
        for (std::size_t b = b0; b < b1; ++b) {
            const Eigen::Index r0 = static_cast<Eigen::Index>(b * kRowBlock);
            const Eigen::Index n = std::min<Eigen::Index>(kRowBlock, x.rows() - r0);
            y.middleRows(r0, n).noalias() = x.middleRows(r0, n) * a;
        }
    });
    return y;
}

// Z = X^T B (B: samples x l).
Matrix transpose_times(const RowMatrix& x, const Matrix& b, int threads) {
    Matrix z(x.cols(), b.cols());
    const std::size_t blocks = (static_cast<std::size_t>(x.cols()) + kRowBlock - 1) / kRowBlock;
    parallel_for(blocks, threads, 1, [&](std::size_t b0, std::size_t b1) {
        for (std::size_t blk = b0; blk < b1; ++blk) {
            const Eigen::Index c0 = static_cast<Eigen::Index>(blk * kRowBlock);
            const Eigen::Index n = std::min<Eigen::Index>(kRowBlock, x.cols() - c0);
            z.middleRows(c0, n).noalias() = x.middleCols(c0, n).transpose() * b;
        }
    });
    return z;
}

// An orthonormal basis of the columns of `m` (thin Q of a Householder QR).
Matrix orthonormalize(const Matrix& m) {
    const Eigen::HouseholderQR<Matrix> qr(m);
    return qr.householderQ() * Matrix::Identity(m.rows(), m.cols());
}

}  // namespace

PcaModel PcaModel::build(const btf::SampleSource& train, std::span<const std::size_t> train_ids,
                         const PcaOptions& options, int threads) {
    const auto start = Clock::now();
    const std::vector<std::size_t> ids = resolve_ids(train_ids, train.size(), train.name);
    const std::size_t samples = ids.size();
    const std::size_t pixels = static_cast<std::size_t>(train.width) * train.height;
    const std::size_t bytes = samples * pixels * sizeof(float);
    if (bytes > options.max_matrix_bytes)
        throw InputError(train.name, "PCA needs a " + std::to_string(samples) + " x " +
                                         std::to_string(pixels) + " float matrix per channel (" +
                                         std::to_string(bytes >> 20) +
                                         " MiB), above its limit of " +
                                         std::to_string(options.max_matrix_bytes >> 20) + " MiB");
    PcaModel model;
    model.samples_ = samples;
    model.pixels_ = pixels;
    model.components_ =
        options.components >= 0
            ? static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(options.components),
                                                     std::min(samples, pixels)))
            : pca_components_for_budget(options.budget_floats, pixels, samples);
    const Eigen::Index c = model.components_;
    model.knn_ = std::make_shared<DirectionKnn>(directions_of(train, ids), options.knn);

    // One channel at a time: the samples x pixels matrix is the memory peak, three at once
    // would triple it. Each channel decodes the training images again (cheap from the store).
    RowMatrix x(static_cast<Eigen::Index>(samples), static_cast<Eigen::Index>(pixels));
    for (int ch = 0; ch < 3; ++ch) {
        parallel_for(samples, threads, 16, [&](std::size_t b, std::size_t e) {
            std::vector<float> rgb(pixels * 3);
            for (std::size_t i = b; i < e; ++i) {
                train.decode(ids[i], rgb);
                float* row = x.row(static_cast<Eigen::Index>(i)).data();
                for (std::size_t p = 0; p < pixels; ++p) row[p] = rgb[p * 3 + ch];
            }
        });
        // Mean image (summed in double, in sample order), removed from every row.
        std::vector<float>& mean = model.mean_[ch];
        mean.assign(pixels, 0.f);
        parallel_for(pixels, threads, 256, [&](std::size_t p0, std::size_t p1) {
            std::vector<double> sum(p1 - p0, 0.0);
            for (std::size_t i = 0; i < samples; ++i) {
                const float* row = x.row(static_cast<Eigen::Index>(i)).data();
                for (std::size_t p = p0; p < p1; ++p) sum[p - p0] += row[p];
            }
            for (std::size_t p = p0; p < p1; ++p) mean[p] = float(sum[p - p0] / double(samples));
        });
        parallel_for(samples, threads, 64, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                float* row = x.row(static_cast<Eigen::Index>(i)).data();
                for (std::size_t p = 0; p < pixels; ++p) row[p] -= mean[p];
            }
        });
        if (c == 0) continue;

        // Randomized subspace iteration for the leading right singular vectors of X: a
        // Gaussian start, then X^T X applied power_iterations times, re-orthonormalised at
        // every half step so the small singular directions do not drown in rounding.
        const Eigen::Index l =
            std::min<Eigen::Index>(c + std::max(0, options.oversample),
                                   static_cast<Eigen::Index>(std::min(samples, pixels)));
        std::mt19937_64 rng(options.seed * 3 + static_cast<std::uint64_t>(ch));
        std::normal_distribution<float> gauss(0.f, 1.f);
        Matrix omega(static_cast<Eigen::Index>(pixels), l);
        for (Eigen::Index j = 0; j < l; ++j)
            for (Eigen::Index p = 0; p < omega.rows(); ++p) omega(p, j) = gauss(rng);
        Matrix q = orthonormalize(times(x, omega, threads));
        for (int it = 0; it < options.power_iterations; ++it) {
            const Matrix z = orthonormalize(transpose_times(x, q, threads));
            q = orthonormalize(times(x, z, threads));
        }
        // X ~ Q Q^T X; the right singular vectors of Q^T X are the left ones of X^T Q
        // (pixels x l, small enough for a direct SVD in double).
        const Eigen::MatrixXd zt = transpose_times(x, q, threads).cast<double>();
        const Eigen::BDCSVD<Eigen::MatrixXd> svd(zt, Eigen::ComputeThinU);
        const Matrix v = svd.matrixU().leftCols(c).cast<float>();  // pixels x c
        // Coefficients by projection of the centred samples onto the basis (exact least
        // squares for an orthonormal basis, whatever the iteration left of the spectrum).
        const Matrix coef = times(x, v, threads);  // samples x c
        model.basis_[ch].resize(static_cast<std::size_t>(c) * pixels);
        for (Eigen::Index j = 0; j < c; ++j)
            for (std::size_t p = 0; p < pixels; ++p)
                model.basis_[ch][static_cast<std::size_t>(j) * pixels + p] =
                    v(static_cast<Eigen::Index>(p), j);
        model.coefficients_[ch].resize(samples * static_cast<std::size_t>(c));
        for (std::size_t i = 0; i < samples; ++i)
            for (Eigen::Index j = 0; j < c; ++j)
                model.coefficients_[ch]
                                   [i * static_cast<std::size_t>(c) + static_cast<std::size_t>(j)] =
                    coef(static_cast<Eigen::Index>(i), j);
    }
    model.build_seconds_ = seconds_since(start);
    return model;
}

void PcaModel::predict(const DirectionPair& d, std::span<float> rgb) const {
    const std::vector<DirectionKnn::Neighbour> nb = knn_->query(d);
    const std::size_t c = static_cast<std::size_t>(components_);
    std::vector<float> blend(c);
    for (int ch = 0; ch < 3; ++ch) {
        std::fill(blend.begin(), blend.end(), 0.f);
        for (const DirectionKnn::Neighbour& n : nb)
            for (std::size_t j = 0; j < c; ++j)
                blend[j] += float(n.weight) * coefficients_[ch][n.index * c + j];
        const std::vector<float>& mean = mean_[ch];
        for (std::size_t p = 0; p < pixels_; ++p) rgb[p * 3 + ch] = mean[p];
        for (std::size_t j = 0; j < c; ++j) {
            const float w = blend[j];
            const float* basis = basis_[ch].data() + j * pixels_;
            for (std::size_t p = 0; p < pixels_; ++p) rgb[p * 3 + ch] += w * basis[p];
        }
    }
}

BaselineReport evaluate_pca(const btf::SampleSource& train, std::span<const std::size_t> train_ids,
                            const btf::SampleSource& eval, std::span<const std::size_t> eval_ids,
                            const PcaOptions& options, int threads, Progress* progress) {
    check_same_size(train, eval);
    if (progress) progress->note("PCA: building the basis of the training BTF");
    const PcaModel model = PcaModel::build(train, train_ids, options, threads);
    BaselineReport r;
    r.method = "pca";
    r.components = model.components();
    r.label = "PCA (" + std::to_string(model.components()) + " comp.)";
    r.floats = model.stored_floats();
    r.build_seconds = model.build_seconds();
    const ImagePredictor predict = [&](std::size_t k, std::span<float> rgb, ValidityMask*) {
        model.predict(eval.directions[k], rgb);
    };
    r.error = evaluate_predictor(predict, eval, eval_ids, threads, progress, "PCA");
    r.eval_seconds = r.error.seconds;
    return r;
}

// ----- one layer -----

BaselineReport evaluate_one_layer(const btf::SampleSource& train,
                                  std::span<const std::size_t> train_ids,
                                  const btf::SampleSource& eval,
                                  std::span<const std::size_t> eval_ids, float height,
                                  const EvalOptions& eval_options, int threads, std::uint64_t seed,
                                  Progress* progress) {
    check_same_size(train, eval);
    const std::vector<std::size_t> ids = resolve_ids(train_ids, train.size(), train.name);
    // A plain BRDF texture with normals: the paper's reading, with nothing material-wide fitted.
    FitOptions fo;
    fo.use_paper_reading();
    fo.brdf = BrdfModel::Diffuse;
    fo.heights = {height};
    fo.threads = threads;
    fo.seed = seed;
    fo.theta_cap_deg = eval_options.theta_cap_deg;
    FitResult fit = fit_material(train, ids, fo, progress);
    // As `lvst fit` writes it: the LVST it is compared with was read back from half floats.
    quantize_to_half(fit.material);
    BaselineReport r;
    r.method = "one_layer";
    r.label = "one layer";
    r.height = height;
    r.floats = stored_floats(fit.material);
    r.build_seconds = fit.seconds;
    r.error = evaluate_material(fit.material, eval, eval_ids, eval_options, threads, progress);
    r.eval_seconds = r.error.seconds;
    return r;
}

// ----- all of them -----

std::vector<BaselineReport> evaluate_with_baselines(
    const Material& m, const btf::SampleSource& train, std::span<const std::size_t> train_ids,
    const btf::SampleSource& eval, std::span<const std::size_t> eval_ids,
    const BaselineOptions& options, int threads, Progress* progress) {
    check_same_size(train, eval);
    if (m.layers.empty()) throw InputError("material has no layers");
    const std::vector<std::size_t> ids = resolve_ids(train_ids, train.size(), train.name);
    // The PCA limit is checked before any work, so that a set too large for it fails at once.
    const std::size_t pixels = static_cast<std::size_t>(train.width) * train.height;
    if (options.pca && ids.size() * pixels * sizeof(float) > options.pca_options.max_matrix_bytes)
        throw InputError(train.name,
                         "PCA needs a " + std::to_string(ids.size()) + " x " +
                             std::to_string(pixels) +
                             " float matrix per channel, above its limit of " +
                             std::to_string(options.pca_options.max_matrix_bytes >> 20) + " MiB");

    std::vector<BaselineReport> out;
    BaselineReport own;
    own.method = "lvst";
    own.label = "LVST (" + std::to_string(m.layer_count()) + " layer" +
                (m.layer_count() > 1 ? "s" : "") + ")";
    own.floats = stored_floats(m);
    own.build_seconds = m.fit.seconds >= 0.0 ? m.fit.seconds : -1.0;
    own.error = evaluate_material(m, eval, eval_ids, options.eval, threads, progress);
    own.eval_seconds = own.error.seconds;
    out.push_back(std::move(own));

    if (options.knn)
        out.push_back(
            evaluate_knn(train, ids, eval, eval_ids, options.knn_options, threads, progress));
    if (options.pca) {
        PcaOptions po = options.pca_options;
        po.seed = options.seed;
        po.knn = options.knn_options;  // the same weights as the kNN row
        if (po.components < 0) po.budget_floats = stored_floats(m);
        out.push_back(evaluate_pca(train, ids, eval, eval_ids, po, threads, progress));
    }
    if (options.one_layer) {
        // Between the top layer and the mesh surface: the visible range, without a ground
        // layer the fitter may have put further down (place_layers_over_ground).
        const float middle = 0.5f * (m.layers.front().height + mesh_surface_height(m));
        out.push_back(evaluate_one_layer(train, ids, eval, eval_ids, middle, options.eval, threads,
                                         options.seed, progress));
    }
    return out;
}

}  // namespace lvst::fit
