#include <lvst/fit/evaluation.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>
#include <string>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/parallel.hpp>

namespace lvst::fit {

EvaluationReport evaluate_material(const Material& m, const btf::SampleSource& source,
                                   std::span<const std::size_t> subset, const EvalOptions& options,
                                   int threads, Progress* progress) {
    if (m.width != source.width || m.height != source.height)
        throw InputError(source.name, "material is " + std::to_string(m.width) + "x" +
                                          std::to_string(m.height) + " but the samples are " +
                                          std::to_string(source.width) + "x" +
                                          std::to_string(source.height));
    std::vector<std::size_t> all;
    if (subset.empty()) {
        all.assign(source.size(), 0);
        std::iota(all.begin(), all.end(), std::size_t{0});
        subset = all;
    }
    for (std::size_t k : subset)
        if (k >= source.size()) throw InputError(source.name, "sample index out of range");

    // One ErrorStats per sample, filled in parallel over samples (each render is single
    // threaded), then summed in sample order: the result does not depend on the thread count.
    std::vector<ErrorStats> per_sample(subset.size());
    if (progress) progress->begin("evaluate", double(subset.size()));
    std::size_t done = 0;
    std::mutex mutex;
    const std::size_t texels = source.width * static_cast<std::size_t>(source.height);
    parallel_for(subset.size(), threads, 1, [&](std::size_t b, std::size_t e) {
        std::vector<float> measured(texels * 3);
        ValidityMask valid;
        for (std::size_t i = b; i < e; ++i) {
            const std::size_t k = subset[i];
            source.decode(k, measured);
            const RgbImage rendered = render_rectified(m, source.directions[k], options, 1, &valid);
            const ValidityMask* mask = source.masks.empty() ? nullptr : &source.masks[k];
            ErrorStats s;
            for (std::size_t t = 0; t < texels; ++t) {
                if (!valid[t] || (mask && !(*mask)[t])) continue;
                for (int c = 0; c < 3; ++c) {
                    const float r = rendered.rgb[t * 3 + c], g = measured[t * 3 + c];
                    const double d = double(r) - double(g);
                    s.sum_sq_linear += d * d;
                    const double d8 = double(linear_to_srgb8(r)) - double(linear_to_srgb8(g));
                    s.sum_sq_srgb8 += d8 * d8;
                }
                s.values += 3;
            }
            s.samples = s.values ? 1 : 0;
            per_sample[i] = s;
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
        const int theta = static_cast<int>(std::lround(source.view_theta_deg[subset[i]]));
        bins[theta].add(per_sample[i]);
    }
    for (const auto& [theta, stats] : bins) report.by_view_theta.push_back({theta, stats});
    if (progress) progress->end();
    return report;
}

}  // namespace lvst::fit
