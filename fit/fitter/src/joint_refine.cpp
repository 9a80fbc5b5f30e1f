// Joint refinement of every layer at once (joint_refine.hpp; docs/fitting.md, Joint refinement).
//
// Adam: D. Kingma and J. Ba, Adam: A Method for Stochastic Optimization, ICLR 2015.
#include <lvst/fit/joint_refine.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include <lvst/fit/fit_gradient.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/ray_gradient.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "sample_stream.hpp"

namespace lvst::fit {

namespace {

using Clock = std::chrono::steady_clock;

// Every batch is split into this many chunks whatever the thread count, each summed into its
// own gradient buffer, so that the sums (and the result) do not depend on the threads.
constexpr std::size_t kChunks = 4;
constexpr float kRelativeFloor = 0.02f;  // see PlaneRule::relative
// How far a height may move from the fit's (texels): a layer spacing or two of a default stack;
// beyond it the layer's extent, sized for its first height, would no longer hold what the
// training views see of it.
constexpr float kHeightReach = 2.f;
// The heights' step in texels per unit of Adam's step (0.015 texels at first, 0.00075 at the
// end): of 0.1 / 0.25 / 0.5 / 1, 0.25 did best over the known stacks of docs/fitting.md
// (larger steps let heights given exactly wander while the texels are still off).
constexpr float kHeightStepScale = 0.25f;
// The least gap kept between neighbouring layers (texels), so that their order stays.
constexpr float kLeastHeightGap = 0.05f;

// The loss's encoding of a linear value and its derivative: sRGB (IEC 61966-2-1) up to 1 and
// its tangent above (renders may exceed 1, and must still be pulled down), or the identity.
struct Encoded {
    float value, slope;
};
inline Encoded encode(RefineLoss loss, float x) {
    if (loss == RefineLoss::Linear) return {x, 1.f};
    if (x <= 0.0031308f) return {12.92f * x, 12.92f};
    if (x >= 1.f) return {1.f + (1.055f / 2.4f) * (x - 1.f), 1.055f / 2.4f};
    const float root = std::pow(x, 1.f / 2.4f);
    return {1.055f * root - 0.055f, (1.055f / 2.4f) * root / x};
}

// How one plane of parameters is bounded and stepped.
struct PlaneRule {
    std::size_t offset = 0, count = 0;
    float low = 0.f, high = 1.f;
    float scale = 1.f;    // the step in this plane's units (the exponent's are 20x larger)
    // Albedos and Ld step in proportion to their value (plus kRelativeFloor, so that 0 can
    // grow): a dark material's texels move by as small a fraction of themselves as a bright
    // one's, where a step in absolute units would be most of their value.
    bool relative = false;
    bool frozen = false;  // the bottom layer's attenuation stays 0
};

std::vector<PlaneRule> plane_rules(const Material& m, const ParameterLayout& layout,
                                   const RefineOptions& o) {
    const ParamBounds b;
    std::vector<PlaneRule> rules;
    for (int n = 0; n < m.layer_count(); ++n)
        for (int c = 0; c < m.channels(); ++c) {
            const Channel ch = static_cast<Channel>(c);
            PlaneRule r;
            r.offset = layout.offset(n, ch);
            r.count = m.layers[n].texel_count();
            switch (ch) {
                case Channel::KdR: case Channel::KdG: case Channel::KdB:
                case Channel::KsR: case Channel::KsG: case Channel::KsB:
                    r.high = b.max_albedo;
                    r.relative = true;
                    break;
                case Channel::A:
                    r.frozen = n + 1 == m.layer_count();
                    break;
                case Channel::Ld:
                    r.relative = true;  // in [0, 1], as Eq. 14 bounds it
                    break;
                case Channel::Nx: case Channel::Ny:
                    r.low = -b.max_normal_xy;
                    r.high = b.max_normal_xy;  // and the disc, below
                    break;
                case Channel::Cx: case Channel::Cy:
                    r.low = -b.max_lobe_coefficient;
                    r.high = b.max_lobe_coefficient;
                    break;
                case Channel::Cz:
                    r.low = 0.01f;
                    r.high = b.max_lobe_coefficient;
                    break;
                case Channel::K:
                    r.low = b.min_exponent;
                    r.high = b.max_exponent;
                    r.scale = 20.f;
                    break;
            }
            rules.push_back(r);
        }
    // The reading's constants, each a plane of one value; the step in their units.
    auto constant = [&](ReadingConstant c, bool free, float high, float scale, float low = 0.f) {
        PlaneRule r;
        r.offset = layout.offset(c);
        r.count = 1;
        r.low = low;
        r.high = high;
        r.scale = scale;
        r.frozen = !free;
        rules.push_back(r);
    };
    constexpr float kLongestCorrelation =
        4.f * *std::max_element(std::begin(kFittedShadowCorrelations), std::end(kFittedShadowCorrelations));
    constant(ReadingConstant::PhaseWeight, o.refine_phase_weight, 1.f, 1.f);
    constant(ReadingConstant::SlopeVariance, o.refine_slope_variance, kMaxFittedSlopeVariance, 0.3f);
    constant(ReadingConstant::ShadowCorrelation,
             o.refine_shadow_correlation && m.shadow_correlation > 0.f, kLongestCorrelation, 10.f);
    // The heights, each within kHeightReach of where the fit put it (their order is kept by
    // keep_height_order()); steps in texels. A layer on the reference plane (h = 0: the ground
    // layer, a flat material's one layer) stays there: that is the plane the images are
    // rectified to, a fact of the data rather than an estimate.
    for (int n = 0; n < m.layer_count(); ++n) {
        PlaneRule r;
        r.offset = layout.height_offset(n);
        r.count = 1;
        r.low = m.layers[n].height - kHeightReach;
        r.high = m.layers[n].height + kHeightReach;
        r.scale = kHeightStepScale;
        r.frozen = !o.refine_heights || m.layers[n].height == 0.f;
        rules.push_back(r);
    }
    return rules;
}

// What the refinement carries from batch to batch: the parameters and Adam's two moment
// estimates of each, one gradient buffer, error and value count per chunk of a batch.
struct RefineState {
    std::vector<float> theta, first, second;
    std::vector<std::vector<float>> gradient;  // kChunks buffers of every parameter
    std::vector<double> chunk_error, chunk_values;
};

// A batch's squared error in the loss's units and the values it is summed over.
struct BatchError {
    double error = 0.0, values = 0.0;
};

// Renders every unmasked pixel of the block's images with the current material and adds the
// gradient of its squared error to the chunks' buffers: the block's (image, row) pairs split
// into kChunks fixed chunks, each summed in order into its own buffer whatever the threads.
// `reading`: the reading's constants are refined (their derivatives are recorded). Gives the
// error and the values, summed over the chunks in chunk order.
BatchError accumulate_gradient(const Material& m, const btf::SampleSource& source,
                               const detail::SampleStream::Block& block, const EvalOptions& eval,
                               const ParameterLayout& layout, RefineLoss loss, bool reading,
                               bool heights, int threads, RefineState& s) {
    const std::size_t width = static_cast<std::size_t>(m.width);
    const std::size_t height = static_cast<std::size_t>(m.height);
    const std::size_t texels = width * height;
    const std::size_t units = block.ids.size() * height;  // (image, row) pairs
    parallel_for(kChunks, threads, 1, [&](std::size_t c0, std::size_t c1) {
        RayTape tape;
        for (std::size_t c = c0; c < c1; ++c) {
            std::vector<float>& g = s.gradient[c];
            std::fill(g.begin(), g.end(), 0.f);
            double error = 0.0, values = 0.0;
            const std::size_t u0 = units * c / kChunks, u1 = units * (c + 1) / kChunks;
            for (std::size_t u = u0; u < u1; ++u) {
                const std::size_t image = u / height, y = u % height;
                const RayGeometry& geometry = block.geometry[image];
                const float* measured = block.pixels.data() + image * texels * 3;
                const ValidityMask* mask =
                    source.masks.empty() ? nullptr : &source.masks[block.ids[image]];
                for (std::size_t x = 0; x < width; ++x) {
                    const std::size_t i = y * width + x;
                    if (mask && !(*mask)[i]) continue;
                    const glm::vec3 lo = record_ray(
                        m, geometry, eval, {static_cast<float>(x), static_cast<float>(y)}, tape, reading,
                        heights);
                    glm::vec3 d{0.f};
                    bool finite = true;
                    for (int ch = 0; ch < 3; ++ch) {
                        const Encoded e = encode(loss, lo[ch]);
                        const float r = e.value - encode(loss, measured[i * 3 + ch]).value;
                        error += double(r) * r;
                        d[ch] = 2.f * r * e.slope;
                        finite = finite && std::isfinite(d[ch]);
                    }
                    values += 3.0;
                    if (finite) backpropagate_ray(m, tape, d, layout, g.data());
                }
            }
            s.chunk_error[c] = error;
            s.chunk_values[c] = values;
        }
    });
    BatchError total;
    for (std::size_t c = 0; c < kChunks; ++c) {
        total.error += s.chunk_error[c];
        total.values += s.chunk_values[c];
    }
    return total;
}

constexpr double kBeta1 = 0.9, kBeta2 = 0.99, kEpsilon = 1e-12;  // Adam's constants

// Adam's step for batch b (0-based) of size `step` in parameter units, with bias correction,
// on the gradient of the chunks scaled by `norm`, then the bounds of every plane. Per
// parameter, so any split of the loop gives the same result.
void adam_step(const std::vector<PlaneRule>& rules, std::size_t b, double step, double norm,
               int threads, RefineState& s) {
    const double correct1 = 1.0 - std::pow(kBeta1, double(b + 1));
    const double correct2 = 1.0 - std::pow(kBeta2, double(b + 1));
    for (const PlaneRule& rule : rules) {
        if (rule.frozen) continue;
        parallel_for(rule.count, threads, 4096, [&](std::size_t t0, std::size_t t1) {
            for (std::size_t t = t0; t < t1; ++t) {
                const std::size_t i = rule.offset + t;
                double g = 0.0;
                for (std::size_t c = 0; c < kChunks; ++c) g += s.gradient[c][i];
                g *= norm;
                if (g == 0.0 && s.first[i] == 0.f) continue;  // never read yet
                const double m1 = kBeta1 * s.first[i] + (1.0 - kBeta1) * g;
                const double m2 = kBeta2 * s.second[i] + (1.0 - kBeta2) * g * g;
                s.first[i] = static_cast<float>(m1);
                s.second[i] = static_cast<float>(m2);
                double move =
                    step * rule.scale * (m1 / correct1) / (std::sqrt(m2 / correct2) + kEpsilon);
                if (rule.relative) move *= std::abs(s.theta[i]) + kRelativeFloor;
                s.theta[i] = std::clamp(static_cast<float>(s.theta[i] - move), rule.low, rule.high);
            }
        });
    }
}

// Layer 0 stays the top: each layer at least kLeastHeightGap above the one below, from the
// bottom up.
void keep_height_order(const Material& m, const ParameterLayout& layout, std::vector<float>& theta) {
    for (int n = m.layer_count() - 2; n >= 0; --n) {
        float& h = theta[layout.height_offset(n)];
        h = std::max(h, theta[layout.height_offset(n + 1)] + kLeastHeightGap);
    }
}

// Normals back inside the disc |N.xy| <= max_normal_xy (the planes' bounds are a square).
void project_normals(const Material& m, const ParameterLayout& layout, std::vector<float>& theta) {
    const float max_xy = ParamBounds{}.max_normal_xy;
    for (int n = 0; n < m.layer_count(); ++n) {
        float* nx = theta.data() + layout.offset(n, Channel::Nx);
        float* ny = theta.data() + layout.offset(n, Channel::Ny);
        for (std::size_t t = 0; t < m.layers[n].texel_count(); ++t) {
            const float r = std::sqrt(nx[t] * nx[t] + ny[t] * ny[t]);
            if (r > max_xy) {
                nx[t] *= max_xy / r;
                ny[t] *= max_xy / r;
            }
        }
    }
}

}  // namespace

RefineResult refine_material(Material& m, const btf::SampleSource& source,
                             std::span<const std::size_t> train, const RefineOptions& options,
                             Progress* progress) {
    const auto start = Clock::now();
    RefineResult result;
    if (m.width != source.width || m.height != source.height || m.tileable != source.tileable)
        throw InputError(source.name, "refinement: the material's window differs from the data's");
    if (options.images == 0) return result;
    if (options.batch == 0) throw InputError("refine options", "batch must be positive");

    std::vector<std::size_t> ids = usable_training_samples(source, train, options.theta_cap_deg);
    if (ids.empty()) throw InputError(source.name, "refinement: no usable samples");

    EvalOptions eval;
    eval.shadows = true;
    eval.theta_cap_deg = options.theta_cap_deg;
    eval.incident_radiance = 1.f;  // samples are decoded divided by Li
    detail::SampleStream stream(source, std::move(ids), options.seed ^ 0x5EF1E5ull, eval,
                                options.threads);

    const ParameterLayout layout(m);
    const std::size_t count = layout.size();
    RefineState state;
    state.theta.resize(count);
    state.first.assign(count, 0.f);
    state.second.assign(count, 0.f);
    gather_parameters(m, layout, state.theta);
    const std::vector<PlaneRule> rules = plane_rules(m, layout, options);
    const auto constants = rules.end() - kReadingConstantCount - m.layer_count();
    const bool reading = std::any_of(constants, constants + kReadingConstantCount,
                                     [](const PlaneRule& r) { return !r.frozen; });
    const bool heights = options.refine_heights;
    state.gradient.assign(kChunks, std::vector<float>(count));
    state.chunk_error.resize(kChunks);
    state.chunk_values.resize(kChunks);

    const std::size_t batches = (options.images + options.batch - 1) / options.batch;
    const double decay =
        batches > 1 ? std::log(double(options.final_step) / options.step) / double(batches - 1) : 0.0;
    if (progress) progress->begin("refine", double(batches * options.batch));

    // The first and last `average` batches' errors, for the result.
    double early = 0.0, late = 0.0;
    std::size_t early_n = 0, late_n = 0, drawn = 0;
    const std::size_t average = std::max<std::size_t>(1, std::min<std::size_t>(8, batches / 4));
    for (std::size_t b = 0; b < batches; ++b) {
        const std::size_t size = std::min(options.batch, options.images - b * options.batch);
        const detail::SampleStream::Block& block = stream.next(size);
        const BatchError sums = accumulate_gradient(m, source, block, eval, layout, options.loss,
                                                    reading, heights, options.threads, state);
        const double batch_error = sums.values > 0.0 ? sums.error / sums.values : 0.0;
        drawn += block.ids.size();
        if (b < average) early += batch_error, ++early_n;
        if (b + average >= batches) late += batch_error, ++late_n;
        if (options.on_batch) options.on_batch(drawn, batch_error);

        const double step = options.step * std::exp(decay * double(b));
        const double norm = sums.values > 0.0 ? 1.0 / sums.values : 0.0;
        adam_step(rules, b, step, norm, options.threads, state);
        project_normals(m, layout, state.theta);
        if (heights) keep_height_order(m, layout, state.theta);
        scatter_parameters(state.theta, layout, m);
        ++result.batches;
        if (progress) progress->update(double(drawn));
    }
    result.first_error = early_n ? early / double(early_n) : 0.0;
    result.last_error = late_n ? late / double(late_n) : 0.0;
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    if (progress) progress->end();
    return result;
}

}  // namespace lvst::fit
