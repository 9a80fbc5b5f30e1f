#pragma once
// Error of a material (or of any other predictor of BTF images, see baselines.hpp) against a
// set of BTF samples. docs/model.md, "Layers beyond the window": error figures are over every
// pixel of the images; only pixels the data set itself marks as never measured
// (SampleSource::masks) are left out. A pixel whose render needed a lookup outside what the
// layers hold (a non-tileable material seen obliquely) still counts with the value the runtime
// gives it (clamped to the layer's edge): that is what a user sees. How many pixels were fully
// valid is reported as the coverage, and the figure over those pixels alone is kept apart
// (EvaluationReport::valid_only), named as such.
//
// RMSE in linear units; PSNR on 8-bit sRGB codes at full resolution and at half resolution
// (both images box-filtered 2x2 in linear RGB first, which forgives sub-texel misalignment and
// shows how the error looks from further away); overall and per view theta.
#include <cmath>
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::fit {

struct ErrorStats {
    double sum_sq_linear = 0.0;  // sum of squared linear differences over channel values
    double sum_sq_srgb8 = 0.0;   // same on 8-bit sRGB codes (0..255)
    std::size_t values = 0;      // channel values compared (3 per pixel)
    std::size_t samples = 0;     // BTF samples that contributed
    // Half resolution: 8-bit sRGB codes of the 2x2 box-filtered images (a block at an odd
    // border holds the pixels that exist; a block counts when one of its pixels is measured,
    // and averages its measured pixels only).
    double sum_sq_srgb8_half = 0.0;
    std::size_t values_half = 0;
    // Coverage: pixels compared, and of those the ones whose render was fully valid (every
    // lookup inside what the layers hold). Predictors without such a notion count all valid.
    std::size_t pixels = 0;
    std::size_t valid_pixels = 0;

    void add(const ErrorStats& o) {
        sum_sq_linear += o.sum_sq_linear;
        sum_sq_srgb8 += o.sum_sq_srgb8;
        values += o.values;
        samples += o.samples;
        sum_sq_srgb8_half += o.sum_sq_srgb8_half;
        values_half += o.values_half;
        pixels += o.pixels;
        valid_pixels += o.valid_pixels;
    }
    double rmse() const { return values ? std::sqrt(sum_sq_linear / double(values)) : 0.0; }
    // 10 log10(255^2 / MSE); capped at 99 dB for an exact match.
    double psnr_srgb() const { return psnr(sum_sq_srgb8, values); }
    double psnr_srgb_half() const { return psnr(sum_sq_srgb8_half, values_half); }
    // Fraction of the compared pixels whose render was fully valid (1 when none compared).
    double coverage() const { return pixels ? double(valid_pixels) / double(pixels) : 1.0; }

    static double psnr(double sum_sq, std::size_t n) {
        if (!n) return 0.0;
        const double mse = sum_sq / double(n);
        return mse > 0.0 ? std::fmin(99.0, 10.0 * std::log10(255.0 * 255.0 / mse)) : 99.0;
    }
};

struct ViewThetaError {
    int view_theta_deg = 0;  // rounded to the nearest degree
    ErrorStats stats;
};

struct EvaluationReport {
    ErrorStats overall;                         // every measured pixel of every image
    std::vector<ViewThetaError> by_view_theta;  // ascending theta, every measured pixel
    // The same over the fully valid pixels only (what `lvst eval` reported before whole-image
    // figures): never the headline figure, kept so a user can see what the invalid border costs.
    // Its half-resolution figure uses blocks whose pixels are all valid.
    ErrorStats valid_only;
    double seconds = 0.0;  // wall-clock time of the evaluation (renders and comparisons)
};

// Compares one predicted image with a measured one (both width*height*3 linear floats).
// `measured_mask` (may be null: all measured) excludes pixels the data set never measured;
// `predicted_valid` (may be null: all valid) marks the pixels whose prediction was fully valid.
// Returns the whole-image figures in `all` and the valid-only ones in `valid_only`; samples is
// 1 in each when it compared anything.
void compare_images(std::span<const float> predicted, std::span<const float> measured, int width,
                    int height, const ValidityMask* measured_mask,
                    const ValidityMask* predicted_valid, ErrorStats& all, ErrorStats& valid_only);

// Anything that predicts the image of sample k of the evaluation source: writes width*height*3
// linear floats into `rgb` and, when `valid` is not null, may fill it with a per-pixel validity
// mask (left empty: all valid). Called from several threads at once, each with its own buffers.
using ImagePredictor =
    std::function<void(std::size_t k, std::span<float> rgb, ValidityMask* valid)>;

// Evaluates `predict` against the samples of `source` listed in `subset` (all when empty): one
// prediction and one comparison per sample, in parallel over samples, summed in sample order
// (deterministic for any thread count). Throws InputError naming the source for an index out
// of range.
EvaluationReport evaluate_predictor(const ImagePredictor& predict, const btf::SampleSource& source,
                                    std::span<const std::size_t> subset, int threads = 0,
                                    Progress* progress = nullptr, const char* stage = "evaluate");

// Evaluates `m` against the samples of `source` listed in `subset` (all when empty), each
// rendered with the runtime's render_rectified(). The sizes must agree (InputError naming the
// source otherwise). Deterministic for any thread count.
EvaluationReport evaluate_material(const Material& m, const btf::SampleSource& source,
                                   std::span<const std::size_t> subset,
                                   const EvalOptions& options = {}, int threads = 0,
                                   Progress* progress = nullptr);

// Floats a material stores: the sizes of all its layers' parameter planes (a non-tileable
// layer may hold texels beyond the window, and every Lafortune channel counts).
std::size_t stored_floats(const Material& m);

}  // namespace lvst::fit
