#include <lvst/fit/evaluation.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>
#include <string>

#include <lvst/io/parallel.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::fit {

void compare_images(std::span<const float> predicted, std::span<const float> measured, int width,
                    int height, const ValidityMask* measured_mask,
                    const ValidityMask* predicted_valid, ErrorStats& all, ErrorStats& valid_only) {
    all = {};
    valid_only = {};
    const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
    auto is_measured = [&](std::size_t t) { return !measured_mask || (*measured_mask)[t]; };
    auto is_valid = [&](std::size_t t) {
        return !predicted_valid || predicted_valid->empty() || (*predicted_valid)[t];
    };

    for (std::size_t t = 0; t < w * h; ++t) {
        if (!is_measured(t)) continue;
        const bool valid = is_valid(t);
        double lin = 0.0, s8 = 0.0;
        for (int c = 0; c < 3; ++c) {
            const float r = predicted[t * 3 + c], g = measured[t * 3 + c];
            const double d = double(r) - double(g);
            lin += d * d;
            const double d8 = double(linear_to_srgb8(r)) - double(linear_to_srgb8(g));
            s8 += d8 * d8;
        }
        all.sum_sq_linear += lin;
        all.sum_sq_srgb8 += s8;
        all.values += 3;
        ++all.pixels;
        if (valid) {
            ++all.valid_pixels;
            valid_only.sum_sq_linear += lin;
            valid_only.sum_sq_srgb8 += s8;
            valid_only.values += 3;
            ++valid_only.pixels;
            ++valid_only.valid_pixels;
        }
    }

    // Half resolution: the box filter averages linear radiance (what a camera at half the
    // resolution would integrate), then both averages go to 8-bit sRGB like the full figure.
    for (std::size_t by = 0; by < h; by += 2)
        for (std::size_t bx = 0; bx < w; bx += 2) {
            double p[3] = {0, 0, 0}, g[3] = {0, 0, 0};
            int n = 0;
            bool valid = true;
            for (std::size_t y = by; y < std::min(by + 2, h); ++y)
                for (std::size_t x = bx; x < std::min(bx + 2, w); ++x) {
                    const std::size_t t = y * w + x;
                    if (!is_measured(t)) continue;
                    valid = valid && is_valid(t);
                    for (int c = 0; c < 3; ++c) {
                        p[c] += predicted[t * 3 + c];
                        g[c] += measured[t * 3 + c];
                    }
                    ++n;
                }
            if (n == 0) continue;
            double s8 = 0.0;
            for (int c = 0; c < 3; ++c) {
                const double d8 = double(linear_to_srgb8(float(p[c] / n))) -
                                  double(linear_to_srgb8(float(g[c] / n)));
                s8 += d8 * d8;
            }
            all.sum_sq_srgb8_half += s8;
            all.values_half += 3;
            if (valid) {
                valid_only.sum_sq_srgb8_half += s8;
                valid_only.values_half += 3;
            }
        }
    all.samples = all.values ? 1 : 0;
    valid_only.samples = valid_only.values ? 1 : 0;
}

EvaluationReport evaluate_predictor(const ImagePredictor& predict, const btf::SampleSource& source,
                                    std::span<const std::size_t> subset, int threads,
                                    Progress* progress, const char* stage) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::size_t> all;
    if (subset.empty()) {
        all.assign(source.size(), 0);
        std::iota(all.begin(), all.end(), std::size_t{0});
        subset = all;
    }
    for (std::size_t k : subset)
        if (k >= source.size()) throw InputError(source.name, "sample index out of range");

    // One ErrorStats per sample, filled in parallel over samples (each prediction is single
    // threaded), then summed in sample order: the result does not depend on the thread count.
    std::vector<ErrorStats> per_sample(subset.size()), per_sample_valid(subset.size());
    if (progress) progress->begin(stage, double(subset.size()));
    std::size_t done = 0;
    std::mutex mutex;
    const std::size_t texels = source.width * static_cast<std::size_t>(source.height);
    parallel_for(subset.size(), threads, 1, [&](std::size_t b, std::size_t e) {
        std::vector<float> measured(texels * 3), predicted(texels * 3);
        ValidityMask valid;
        for (std::size_t i = b; i < e; ++i) {
            const std::size_t k = subset[i];
            source.decode(k, measured);
            valid.clear();
            predict(k, predicted, &valid);
            const ValidityMask* mask = source.masks.empty() ? nullptr : &source.masks[k];
            compare_images(predicted, measured, source.width, source.height, mask,
                           valid.empty() ? nullptr : &valid, per_sample[i], per_sample_valid[i]);
        }
        if (progress) {
            std::lock_guard<std::mutex> lock(mutex);
            done += e - b;
            progress->update(double(done));
        }
    });

    EvaluationReport report;
    std::map<int, ErrorStats> bins;
    for (std::size_t i = 0; i < subset.size(); ++i) {
        report.overall.add(per_sample[i]);
        report.valid_only.add(per_sample_valid[i]);
        const int theta = static_cast<int>(std::lround(source.view_theta_deg[subset[i]]));
        bins[theta].add(per_sample[i]);
    }
    for (const auto& [theta, stats] : bins) report.by_view_theta.push_back({theta, stats});
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (progress) progress->end();
    return report;
}

EvaluationReport evaluate_material(const Material& m, const btf::SampleSource& source,
                                   std::span<const std::size_t> subset, const EvalOptions& options,
                                   int threads, Progress* progress) {
    if (m.width != source.width || m.height != source.height)
        throw InputError(source.name, "material is " + std::to_string(m.width) + "x" +
                                          std::to_string(m.height) + " but the samples are " +
                                          std::to_string(source.width) + "x" +
                                          std::to_string(source.height));
    const ImagePredictor render = [&](std::size_t k, std::span<float> rgb, ValidityMask* valid) {
        const RgbImage image = render_rectified(m, source.directions[k], options, {}, valid);
        std::copy(image.rgb.begin(), image.rgb.end(), rgb.begin());
    };
    return evaluate_predictor(render, source, subset, threads, progress, "evaluate");
}

std::size_t stored_floats(const Material& m) {
    std::size_t n = 0;
    for (const Layer& layer : m.layers)
        for (const auto& plane : layer.planes) n += plane.size();
    return n;
}

}  // namespace lvst::fit
