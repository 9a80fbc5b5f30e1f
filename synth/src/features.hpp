#pragma once
// Per-texel synthesis features: the concatenated attenuation and Kd of every layer, optionally
// projected onto their principal components (appearance-space synthesis, Lefebvre & Hoppe
// 2006), so that distances between texels and between neighbourhoods are cheap and dominated
// by the directions in which the exemplar actually varies.
#include <vector>

#include <Eigen/Core>

#include <lvst/runtime/material.hpp>

namespace lvst::synth::detail {

// Raw features, texel-major: texel t has 4 * layer_count() values (a, Kd.R, Kd.G, Kd.B of each
// layer, top first), a scaled by `attenuation_weight`.
std::vector<float> raw_features(const Material& m, float attenuation_weight);
inline int raw_feature_dims(const Material& m) { return 4 * m.layer_count(); }

// A linear map raw -> reduced features: subtract `mean`, multiply by `basis` (raw x dims).
struct FeatureSpace {
    Eigen::VectorXf mean;
    Eigen::MatrixXf basis;
    double variance_kept = 1.0;
    int dims() const { return static_cast<int>(basis.cols()); }
};

// PCA of the exemplar's raw features keeping `dims` components (dims <= 0 or >= the raw
// dimension: no reduction), after scaling every feature to unit variance when `standardize`.
// Deterministic: a fixed-order covariance sum and a sign convention on each eigenvector.
FeatureSpace fit_feature_space(const std::vector<float>& raw, int raw_dims, int dims,
                               bool standardize);

// Projects texel-major raw features into the space (texel-major result, space.dims() each).
std::vector<float> project(const FeatureSpace& space, const std::vector<float>& raw, int raw_dims,
                           int threads);

// Principal components of the rows of `x` (n x d, row-major copy in an Eigen matrix): the
// `keep` leading eigenvectors of the covariance, as columns, each signed so that its largest
// component is positive (eigen solvers leave the sign open), and the fraction of variance kept.
void principal_components(const Eigen::MatrixXf& x, int keep, Eigen::VectorXf& mean,
                          Eigen::MatrixXf& basis, double& variance_kept);

}  // namespace lvst::synth::detail
