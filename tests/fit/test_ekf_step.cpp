// The per-texel EKF step of lvst/fit/ekf_step.hpp on its own: the Sherman-Morrison update
// against an explicit inverse, the step against the normal equations' solution.
#include <catch2/catch.hpp>

#include <random>

#include <Eigen/Dense>

// The fitter's internal header (not installed: it needs Eigen).
#include "../fit/fitter/src/ekf_step.hpp"

using namespace lvst::fit;

namespace {
using Mat = Eigen::Matrix<double, 6, 6>;
using Vec = Eigen::Matrix<double, 6, 1>;

Vec random_vec(std::mt19937& rng) {
    std::normal_distribution<double> n(0.0, 1.0);
    Vec v;
    for (int i = 0; i < 6; ++i) v[i] = n(rng);
    return v;
}
}  // namespace

TEST_CASE(
    "rank-one updates of P equal the inverse of the gathered information, forgetting "
    "included",
    "[fit][ekf]") {
    std::mt19937 rng(3);
    Mat C = Mat::Identity() * 4.0;  // the prior's information
    std::vector<double> storage(36);
    Eigen::Map<Mat> P(storage.data());  // as the fitter holds it: a map into a texel's block
    P = C.inverse();
    for (int k = 0; k < 40; ++k) {
        const double lambda = 0.95 + 0.001 * k;
        ekf::forget(P, lambda);
        C *= lambda;
        const Vec h = random_vec(rng);
        ekf::add_curvature(P, h);
        C += h * h.transpose();
        if (k % 8 == 7) ekf::symmetrize(P);
    }
    // Relative to |C^-1|: 40 rank-one updates in double precision, condition number below 1e3
    // here, stay within 1e-10 of the explicit inverse.
    const Mat exact = C.inverse();
    CHECK((Mat(P) - exact).norm() <= 1e-10 * exact.norm());
    ekf::symmetrize(P);
    CHECK((Mat(P) - Mat(P).transpose()).norm() == 0.0);
}

TEST_CASE("the Gauss-Newton step solves the normal equations and clears the gradient sum",
          "[fit][ekf]") {
    std::mt19937 rng(5);
    Mat C = Mat::Identity();
    Eigen::Matrix<double, 6, 6> P = C.inverse();
    Vec gsum = Vec::Zero();
    for (int k = 0; k < 12; ++k) {
        const Vec g = random_vec(rng);
        const double r = random_vec(rng)[0];
        ekf::add_curvature(P, g);
        C += g * g.transpose();
        gsum += g * r;
    }
    const Vec expected = C.ldlt().solve(gsum);
    std::vector<double> gs(gsum.data(), gsum.data() + 6);
    Eigen::Map<Vec> mapped(gs.data());
    const Vec step = ekf::gauss_newton_step(P, mapped);
    // Same 1e-10 relative bound as above (12 updates of a well-conditioned matrix).
    CHECK((step - expected).norm() <= 1e-10 * expected.norm());
    CHECK(mapped.isZero());
}
