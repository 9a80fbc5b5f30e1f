#pragma once
// Error of a material against a set of BTF samples: every sample is rendered with the
// runtime's render_rectified() and compared over the pixels valid in both (SPEC §2: a footprint
// that leaves a non-tileable material is invalid and counts nowhere). RMSE in linear units,
// PSNR on 8-bit sRGB codes, overall and per view theta.
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/progress.hpp>

namespace lvst::fit {

struct ErrorStats {
    double sum_sq_linear = 0.0;  // sum of squared linear differences over channel values
    double sum_sq_srgb8 = 0.0;   // same on 8-bit sRGB codes (0..255)
    std::size_t values = 0;      // channel values compared (3 per pixel)
    std::size_t samples = 0;     // BTF samples that contributed

    void add(const ErrorStats& o) {
        sum_sq_linear += o.sum_sq_linear;
        sum_sq_srgb8 += o.sum_sq_srgb8;
        values += o.values;
        samples += o.samples;
    }
    double rmse() const { return values ? std::sqrt(sum_sq_linear / double(values)) : 0.0; }
    // 10 log10(255^2 / MSE); capped at 99 dB for an exact match.
    double psnr_srgb() const {
        if (!values) return 0.0;
        const double mse = sum_sq_srgb8 / double(values);
        return mse > 0.0 ? std::fmin(99.0, 10.0 * std::log10(255.0 * 255.0 / mse)) : 99.0;
    }
};

struct ViewThetaError {
    int view_theta_deg = 0;  // rounded to the nearest degree
    ErrorStats stats;
};

struct EvaluationReport {
    ErrorStats overall;
    std::vector<ViewThetaError> by_view_theta;  // ascending theta
};

// Evaluates `m` against the samples of `source` listed in `subset` (all when empty). The sizes
// must agree (InputError naming the source otherwise). Deterministic for any thread count.
EvaluationReport evaluate_material(const Material& m, const btf::SampleSource& source,
                                   std::span<const std::size_t> subset,
                                   const EvalOptions& options = {}, int threads = 0,
                                   Progress* progress = nullptr);

}  // namespace lvst::fit
