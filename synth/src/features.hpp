#pragma once
// Per-texel synthesis features: every plane scaled by its RMS neighbour difference, or the
// concatenated attenuation and Kd of every layer; optionally projected onto their principal
// components (appearance-space synthesis, Lefebvre & Hoppe 2006), so that distances between
// texels and between neighbourhoods are cheap and dominated by the directions in which the
// exemplar actually varies.
#include <vector>

#include <Eigen/Core>

#include <lvst/runtime/material.hpp>

namespace lvst::synth::detail {

// What goes into the per-texel features and with what weight (applied after standardization).
struct FeatureWeights {
    float attenuation = 1.f;
    float kd = 1.f;
    float normal = 0.f;  // 0: normals are not features
};

// Raw features, texel-major: for every layer (top first) a, Kd.R, Kd.G, Kd.B and, when the
// normal weight is non-zero, N.x, N.y.
std::vector<float> raw_features(const Material& m, const FeatureWeights& w);
inline int features_per_layer(const FeatureWeights& w) { return w.normal != 0.f ? 6 : 4; }
inline int raw_feature_dims(const Material& m, const FeatureWeights& w) {
    return features_per_layer(w) * m.layer_count();
}
// The weight of every raw feature, in raw_features() order.
std::vector<float> feature_weight_vector(const Material& m, const FeatureWeights& w);

// Every plane of every layer that is not constant, texel-major, each divided by its RMS
// neighbour difference (the square root of its mean squared gradient over horizontal and
// vertical neighbour pairs, wrapping where the exemplar tiles). A squared difference of 1 in a
// plane is then a step as large as its typical step between neighbouring texels, whatever
// the plane's range or sparsity: a seam through flat ground of a sparse plane (discs on a
// background) or across a smooth one counts as much as in a busy one, which is what a seam
// shows relative to the material. `dims` receives the number of planes kept.
std::vector<float> gradient_scaled_planes(const Material& m, int& dims);

// A linear map raw -> reduced features: subtract `mean`, multiply by `basis` (raw x dims).
struct FeatureSpace {
    Eigen::VectorXf mean;
    Eigen::MatrixXf basis;
    double variance_kept = 1.0;
    int dims() const { return static_cast<int>(basis.cols()); }
};

// PCA of the exemplar's raw features keeping `dims` components (dims <= 0 or >= the raw
// dimension: no reduction), after scaling every feature to unit variance when `standardize`
// and then by its weight.
// Deterministic: a fixed-order covariance sum and a sign convention on each eigenvector.
FeatureSpace fit_feature_space(const std::vector<float>& raw, int raw_dims, int dims,
                               bool standardize, const std::vector<float>& weights);

// Projects texel-major raw features into the space (texel-major result, space.dims() each).
std::vector<float> project(const FeatureSpace& space, const std::vector<float>& raw, int raw_dims,
                           int threads);

// Principal components of the rows of `x` (n x d, row-major copy in an Eigen matrix): the
// `keep` leading eigenvectors of the covariance, as columns, each signed so that its largest
// component is positive (eigen solvers leave the sign open), and the fraction of variance kept.
void principal_components(const Eigen::MatrixXf& x, int keep, Eigen::VectorXf& mean,
                          Eigen::MatrixXf& basis, double& variance_kept);

}  // namespace lvst::synth::detail
