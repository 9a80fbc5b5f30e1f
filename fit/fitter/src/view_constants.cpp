// The material-wide constants of the reading (phase weight, slope variance, shadow correlation)
// over whole rendered samples, after every sweep (fitter_state.hpp; docs/fitting.md, Visible
// normals).
//
// Every valid, unmasked pixel of `attenuation_samples` samples counts, shadows on.
// Phase weight: Ll_n = (1 - w) S_n + w P_n for every layer and no transmittance depends on
// w, so the model's render is Lo(w) = Lo(0) + w (Lo(1) - Lo(0)) and the best w is
// sum (Lo(1) - Lo(0)) (measured - Lo(0)) / sum (Lo(1) - Lo(0))^2, clamped to [0, 1].
// Slope variance and shadow correlation: the render is not linear in them, so the squared
// error (at the current w: one render a sample) is compared on grids over the first
// kSearchSamples samples of the block: the slope variance first (refined by a parabola
// through the best grid point and its neighbours, kept only where it does better), then
// the correlation at that slope variance. w is then solved over the whole block. Fixed
// constants keep their values. The search is coordinate descent across the sweeps: each
// starts from the constants the previous one chose.
#include <algorithm>
#include <array>
#include <cmath>

#include <lvst/fit/evaluation.hpp>
#include <lvst/io/parallel.hpp>

#include "fitter_state.hpp"

namespace lvst::fit::detail {

namespace {

// The error is flat near its minimum, so a sixth of the block places it well (docs/fitting.md,
// Visible normals).
constexpr std::size_t kSearchSamples = 64;

// The constants of one trial and the squared error of the renders there.
struct Trial {
    ViewConstants at;
    double error = 0.0;
};

// Renders one block of samples at trial constants against the measured images. Changes the
// material's constants while it renders; the caller puts them back.
class ConstantSearch {
public:
    ConstantSearch(Material& m, const btf::SampleSource& source, const SampleStream::Block& block,
                   std::size_t pixels, const EvalOptions& eval, int threads)
        : m_(m),
          source_(source),
          block_(block),
          pixels_(pixels),
          eval_(eval),
          parallel_(parallel_over(threads)),
          keep_{m.phase_weight, m.slope_variance, m.shadow_correlation} {}

    const ViewConstants& kept() const { return keep_; }

    // The squared error over the block's first `count` samples at slope variance s and
    // correlation r, with the best w (solve_w) or the current one.
    Trial trial(float s, float r, std::size_t count, bool solve_w) {
        m_.slope_variance = s;
        m_.shadow_correlation = r;
        double r0r0 = 0.0, dr0 = 0.0, dd = 0.0;  // r0 = measured - Lo(0), d = Lo(1) - Lo(0)
        ValidityMask valid0, valid1;
        RgbImage lo1;
        for (std::size_t k = 0; k < count; ++k) {
            const DirectionPair& dirs = block_.geometry[k].dirs;
            m_.phase_weight = solve_w ? 0.f : keep_.phase_weight;
            const RgbImage lo0 = render_rectified(m_, dirs, eval_, parallel_, &valid0);
            if (solve_w) {
                m_.phase_weight = 1.f;
                lo1 = render_rectified(m_, dirs, eval_, parallel_, &valid1);
            }
            const float* measured = block_.pixels.data() + k * pixels_ * 3;
            const ValidityMask* mask =
                source_.masks.empty() ? nullptr : &source_.masks[block_.ids[k]];
            for (std::size_t i = 0; i < pixels_; ++i) {
                if (!valid0[i] || (solve_w && !valid1[i]) || (mask && !(*mask)[i])) continue;
                for (int c = 0; c < 3; ++c) {
                    const double e = double(measured[i * 3 + c]) - lo0.rgb[i * 3 + c];
                    const double d =
                        solve_w ? double(lo1.rgb[i * 3 + c]) - lo0.rgb[i * 3 + c] : 0.0;
                    r0r0 += e * e;
                    dr0 += d * e;
                    dd += d * d;
                }
            }
        }
        Trial t;
        t.at = {keep_.phase_weight, s, r};
        if (solve_w) {
            const double w = dd > 0.0 ? dr0 / dd : double(keep_.phase_weight);
            t.at.phase_weight = static_cast<float>(
                std::clamp(std::isfinite(w) ? w : double(keep_.phase_weight), 0.0, 1.0));
        }
        const double w = t.at.phase_weight;
        t.error = r0r0 - 2.0 * w * dr0 + w * w * dd;
        return t;
    }

    // The best slope variance at correlation r over `search` samples: a grid in geometric
    // steps (the error changes with s on the scale of s itself), then the vertex of the
    // parabola through the best point and its neighbours where it does better.
    Trial best_slope_variance(float r, std::size_t search) {
        constexpr std::array<float, 5> grid{0.f, 0.04f, 0.08f, 0.16f, kMaxFittedSlopeVariance};
        std::array<Trial, grid.size()> trials;
        std::size_t at = 0;
        for (std::size_t g = 0; g < grid.size(); ++g) {
            trials[g] = trial(grid[g], r, search, false);
            if (trials[g].error < trials[at].error) at = g;
        }
        Trial best = trials[at];
        if (at > 0 && at + 1 < grid.size()) {
            // Vertex of the parabola through the three points (unequal spacing).
            const Trial &a = trials[at - 1], &b = trials[at], &c = trials[at + 1];
            const double ba = double(b.at.slope_variance) - a.at.slope_variance;
            const double bc = double(b.at.slope_variance) - c.at.slope_variance;
            const double fa = b.error - a.error, fc = b.error - c.error;
            const double den = ba * fc - bc * fa;
            if (den != 0.0) {
                const double v =
                    double(b.at.slope_variance) - 0.5 * (ba * ba * fc - bc * bc * fa) / den;
                if (v > a.at.slope_variance && v < c.at.slope_variance) {
                    const Trial refined = trial(static_cast<float>(v), r, search, false);
                    if (refined.error < best.error) best = refined;
                }
            }
        }
        return best;
    }

    // The best of kFittedShadowCorrelations at best's slope variance over `search` samples:
    // lengths in texels, 0 (independent lookups, the paper's model) and up to a few layer
    // spacings of the captures' fibres and threads.
    Trial best_correlation(Trial best, std::size_t search) {
        for (const float length : kFittedShadowCorrelations) {
            if (length == best.at.shadow_correlation) continue;
            const Trial t = trial(best.at.slope_variance, length, search, false);
            if (t.error < best.error) best = t;
        }
        return best;
    }

private:
    Material& m_;
    const btf::SampleSource& source_;
    const SampleStream::Block& block_;
    std::size_t pixels_;
    EvalOptions eval_;
    ParallelFor parallel_;
    ViewConstants keep_;
};

}  // namespace

ViewConstants Fitter::solve_view_constants() {
    const SampleStream::Block& block = stream_.next(options_.tuning.attenuation_samples);
    const FitReading& reading = options_.reading;
    ConstantSearch search_at(m_, source_, block, pixels_, eval_options(options_, true),
                             options_.threads);
    const ViewConstants keep = search_at.kept();
    const bool fit_w = reading.fit_phase_weight;
    const std::size_t all = block.ids.size();
    Trial best;
    if (!reading.fit_slope_variance && !reading.fit_shadow_correlation) {
        best = search_at.trial(keep.slope_variance, keep.shadow_correlation, all, fit_w);
    } else {
        const std::size_t search = std::min(all, kSearchSamples);
        const float r = keep.shadow_correlation;
        best = reading.fit_slope_variance ? search_at.best_slope_variance(r, search)
                                          : search_at.trial(keep.slope_variance, r, search, false);
        if (reading.fit_shadow_correlation) best = search_at.best_correlation(best, search);
        if (fit_w)
            best = search_at.trial(best.at.slope_variance, best.at.shadow_correlation, all, true);
    }
    m_.phase_weight = keep.phase_weight;
    m_.slope_variance = keep.slope_variance;
    m_.shadow_correlation = keep.shadow_correlation;
    advance(double(block.ids.size()));
    return best.at;
}

}  // namespace lvst::fit::detail
