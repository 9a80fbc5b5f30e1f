#pragma once
// One texel's incremental Gauss-Newton step, the extended Kalman filter form of Bertsekas
// (docs/model.md, Eq. 11-12), as the fitter runs it for every texel of a layer. The state is P,
// the inverse of the information matrix C = sum_k lambda^(K-k) h_k h_k^T gathered from the
// residuals seen so far (forgotten by lambda <= 1 per sample), and the batch's gradient sum
// sum_k g_k r_k. Keeping P rather than C makes each residual O(n^2) (a rank-one update) and
// each step a matrix-vector product, with n <= 13 parameters per texel. Eigen matrices or maps
// of fixed size; header only, so the fitter's inner loop inlines it. Internal to lvst::fit (it
// needs Eigen, which the library does not export); tests/fit/test_ekf_step.cpp checks it.
#include <Eigen/Core>

namespace lvst::fit::ekf {

// Eq. 11's forgetting: C <- lambda C, so P <- P / lambda.
template <class MatP>
void forget(MatP& P, double lambda) {
    P /= lambda;
}

// One residual's curvature joins the information: C <- C + h h^T, i.e. by Sherman-Morrison
// P <- P - (P h)(P h)^T / (1 + h^T P h). P stays positive definite for any h when it was.
template <class MatP, class VecH>
void add_curvature(MatP& P, const VecH& h) {
    const typename VecH::PlainObject ph = P * h;
    const double denom = 1.0 + h.dot(ph);
    P.noalias() -= (ph / denom) * ph.transpose();
}

// Eq. 12: the Gauss-Newton step P sum_k g_k r_k for the batch's gradient sum, which then starts
// over (the parameters move by minus the step).
template <class MatP, class VecG>
typename VecG::PlainObject gauss_newton_step(const MatP& P, VecG& gradient_sum) {
    const typename VecG::PlainObject step = P * gradient_sum;
    gradient_sum.setZero();
    return step;
}

// Rank-one updates in floating point drift P off symmetric; its mean with its transpose puts
// it back (once per step, not per residual).
template <class MatP>
void symmetrize(MatP& P) {
    P = 0.5 * (P + P.transpose()).eval();
}

}  // namespace lvst::fit::ekf
