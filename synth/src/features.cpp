#include "features.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include <lvst/io/parallel.hpp>

namespace lvst::synth::detail {

std::vector<float> raw_features(const Material& m, const FeatureWeights& w) {
    const int per = features_per_layer(w);
    const int dims = raw_feature_dims(m, w);
    const std::size_t n = m.texel_count();
    std::vector<float> out(n * static_cast<std::size_t>(dims));
    for (int l = 0; l < m.layer_count(); ++l) {
        const Layer& layer = m.layers[static_cast<std::size_t>(l)];
        const Channel channels[] = {Channel::A, Channel::KdR, Channel::KdG, Channel::KdB, Channel::Nx, Channel::Ny};
        for (int k = 0; k < per; ++k) {
            const auto plane = layer.plane(channels[k]);
            for (std::size_t t = 0; t < n; ++t)
                out[t * static_cast<std::size_t>(dims) + static_cast<std::size_t>(per * l + k)] = plane[t];
        }
    }
    return out;
}

std::vector<float> feature_weight_vector(const Material& m, const FeatureWeights& w) {
    const int per = features_per_layer(w);
    std::vector<float> out;
    for (int l = 0; l < m.layer_count(); ++l)
        for (int k = 0; k < per; ++k)
            out.push_back(k == 0 ? w.attenuation : (k < 4 ? w.kd : w.normal));
    return out;
}

std::vector<float> gradient_scaled_planes(const Material& m, int& dims) {
    const int w = m.width, h = m.height;
    const std::size_t n = m.texel_count();
    std::vector<std::pair<const float*, float>> kept;  // plane, scale
    for (const Layer& layer : m.layers)
        for (int c = 0; c < m.channels(); ++c) {
            const auto plane = layer.plane(static_cast<Channel>(c));
            const float* p = plane.data();
            double sum = 0.0;
            std::size_t pairs = 0;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const std::size_t t = static_cast<std::size_t>(y) * w + x;
                    if (x + 1 < w || m.tileable) {
                        const double d = double(p[t]) - p[static_cast<std::size_t>(y) * w + (x + 1) % w];
                        sum += d * d;
                        ++pairs;
                    }
                    if (y + 1 < h || m.tileable) {
                        const double d = double(p[t]) - p[static_cast<std::size_t>((y + 1) % h) * w + x];
                        sum += d * d;
                        ++pairs;
                    }
                }
            const double g = pairs ? sum / double(pairs) : 0.0;
            // Planes without steps between neighbours are constant: nothing can show a seam.
            if (g > 1e-12) kept.emplace_back(p, static_cast<float>(1.0 / std::sqrt(g)));
        }
    // A uniform material still needs one (constant) feature.
    if (kept.empty()) kept.emplace_back(m.layers.front().plane(Channel::A).data(), 1.f);
    dims = static_cast<int>(kept.size());
    std::vector<float> out(n * kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k)
        for (std::size_t t = 0; t < n; ++t) out[t * kept.size() + k] = kept[k].first[t] * kept[k].second;
    return out;
}

void principal_components(const Eigen::MatrixXf& x, int keep, Eigen::VectorXf& mean,
                          Eigen::MatrixXf& basis, double& variance_kept) {
    const Eigen::Index d = x.cols();
    mean = x.colwise().mean().transpose();
    // Covariance in double: the sums run over thousands of rows.
    const Eigen::MatrixXd centred = (x.rowwise() - mean.transpose()).cast<double>();
    const Eigen::MatrixXd cov = (centred.transpose() * centred) / std::max<double>(1.0, double(x.rows()));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov);
    const Eigen::VectorXd values = solver.eigenvalues();   // ascending
    const Eigen::MatrixXd vectors = solver.eigenvectors();
    keep = static_cast<int>(std::clamp<Eigen::Index>(keep, 1, d));
    basis.resize(d, keep);
    double total = 0.0, kept = 0.0;
    for (Eigen::Index i = 0; i < d; ++i) total += std::max(0.0, values(i));
    for (int k = 0; k < keep; ++k) {
        const Eigen::Index src = d - 1 - k;
        Eigen::VectorXd v = vectors.col(src);
        Eigen::Index arg = 0;
        v.cwiseAbs().maxCoeff(&arg);
        if (v(arg) < 0.0) v = -v;
        basis.col(k) = v.cast<float>();
        kept += std::max(0.0, values(src));
    }
    variance_kept = total > 0.0 ? kept / total : 1.0;
}

FeatureSpace fit_feature_space(const std::vector<float>& raw, int raw_dims, int dims,
                               bool standardize, const std::vector<float>& weights) {
    FeatureSpace space;
    const Eigen::Index n = static_cast<Eigen::Index>(raw.size() / static_cast<std::size_t>(raw_dims));
    const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(
        raw.data(), n, raw_dims);
    // Per-feature scale: 1, or 1 / standard deviation so that a plane with little contrast
    // (a dim colour channel) weighs as much as a contrasty one; constant features keep 1.
    Eigen::VectorXf scale = Eigen::VectorXf::Ones(raw_dims);
    if (standardize) {
        const Eigen::VectorXf mu = x.colwise().mean().transpose();
        for (Eigen::Index k = 0; k < raw_dims; ++k) {
            const double var = (x.col(k).array() - mu(k)).square().cast<double>().mean();
            if (var > 1e-10) scale(k) = static_cast<float>(1.0 / std::sqrt(var));
        }
    }
    for (Eigen::Index k = 0; k < raw_dims; ++k) scale(k) *= weights[static_cast<std::size_t>(k)];
    const Eigen::MatrixXf scaled = x * scale.asDiagonal();
    if (dims <= 0 || dims >= raw_dims) {
        space.mean = x.colwise().mean().transpose();
        space.basis = scale.asDiagonal();
        space.variance_kept = 1.0;
        return space;
    }
    Eigen::VectorXf scaled_mean;
    Eigen::MatrixXf basis;
    principal_components(scaled, dims, scaled_mean, basis, space.variance_kept);
    // (x - mean) * S * B == ((x S) - mean S) * B
    space.mean = x.colwise().mean().transpose();
    space.basis = scale.asDiagonal() * basis;
    return space;
}

std::vector<float> project(const FeatureSpace& space, const std::vector<float>& raw, int raw_dims,
                           int threads) {
    const std::size_t n = raw.size() / static_cast<std::size_t>(raw_dims);
    const int d = space.dims();
    std::vector<float> out(n * static_cast<std::size_t>(d));
    parallel_for(n, threads, 4096, [&](std::size_t begin, std::size_t end) {
        const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
            x(raw.data() + begin * static_cast<std::size_t>(raw_dims),
              static_cast<Eigen::Index>(end - begin), raw_dims);
        Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> y(
            out.data() + begin * static_cast<std::size_t>(d), static_cast<Eigen::Index>(end - begin), d);
        y.noalias() = (x.rowwise() - space.mean.transpose()) * space.basis;
    });
    return out;
}

}  // namespace lvst::synth::detail
