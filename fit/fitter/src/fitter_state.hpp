#pragma once
// Internal to lvst::fit: the state one fit carries through its schedule (fit_schedule.hpp),
// shared by the files that hold its solves, one concept each:
//   fitter.cpp             the schedule run, its notes and progress, fit_material()
//   brdf_solve.cpp         Eq. 11-12: a layer's BRDF and normal (and a) by the EKF
//   attenuation_solve.cpp  Eq. 13: a layer's attenuation, discrete and slab
//   view_constants.cpp     the reading's phase weight, slope variance and shadow correlation
//   diffuse_radiance.cpp   Eq. 14: a layer's Ld
//   rarely_seen_texels.cpp texels beyond the window that few samples saw
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/fit_schedule.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

#include "layer_context.hpp"
#include "sample_stream.hpp"

namespace lvst::fit::detail {

// What a BRDF solve did, for its note.
struct SolveStats {
    std::size_t texels = 0;  // of the layer solved
    std::size_t drawn = 0;
    std::size_t converged = 0;
    std::size_t updates = 0;
};

// The material-wide constants of the reading that a view-constant search chooses.
struct ViewConstants {
    float phase_weight;
    float slope_variance;
    float shadow_correlation;
};

class Fitter {
public:
    Fitter(const btf::SampleSource& source, std::vector<std::size_t> train,
           const FitOptions& options, Progress* progress);

    // Runs the schedule plan_fit() gives for the options and hands over the material.
    FitResult run();

private:
    // The forward model's options for the fit's samples, with or without shadows.
    static EvalOptions eval_options(const FitOptions& o, bool shadows);

    // ---- Notes and progress (fitter.cpp) ----
    std::string describe(const SolveStats& s) const;
    std::string sweep_heading(const FitStep& step, int layers) const;
    void note(const std::string& line);
    void advance(double samples);

    // ---- The sample stream, a block at a time ----
    // The one way a layer's solve reads the stream: `budget` samples drawn in blocks of
    // SolverTuning::block (the last one shorter). Each block goes to on_block(block, offsets)
    // with the per-sample offsets that reject the texels of layer n it cannot see, and counts
    // towards the progress once on_block returns; on_block returns false to stop before the
    // budget is drawn. Gives the samples drawn.
    template <class OnBlock>
    std::size_t stream_blocks(int n, const EvalOptions& eval, std::size_t budget,
                              OnBlock&& on_block) {
        std::size_t drawn = 0;
        while (drawn < budget) {
            const SampleStream::Block& block =
                stream_.next(std::min(options_.tuning.block, budget - drawn));
            const ContextBuilder::BlockOffsets offsets =
                ContextBuilder(m_, source_, n, eval).block_offsets(block.geometry);
            const bool more = on_block(block, offsets);
            drawn += block.ids.size();
            advance(double(block.ids.size()));
            if (!more) break;
        }
        return drawn;
    }

    // Streams `budget` samples and calls visit(t, context, geometry) for every texel t of
    // layer n and every sample whose context is valid (the layers below included). Texels are
    // split over threads (each texel on one thread, samples in stream order), so visit may
    // update per-texel state without locks and the result does not depend on the thread count.
    template <class Visit>
    void for_each_valid_sample(int n, const EvalOptions& eval, std::size_t budget, Visit&& visit) {
        const std::size_t texels = m_.layers[n].texel_count();
        const std::size_t image_size = pixels_ * 3;
        stream_blocks(n, eval, budget,
                      [&](const SampleStream::Block& block,
                          const ContextBuilder::BlockOffsets& offsets) {
            parallel_for(texels, options_.threads, 64, [&](std::size_t b, std::size_t e) {
                ContextBuilder ctx(m_, source_, n, eval);
                LayerContext c;
                for (std::size_t t = b; t < e; ++t) {
                    const glm::ivec2 q = ctx.texel_position(t);
                    for (std::size_t s = 0; s < block.ids.size(); ++s) {
                        if (!ctx.may_see(offsets, q, s)) continue;
                        const RayGeometry& g = block.geometry[s];
                        if (ctx.build(t, block.ids[s], g, block.pixels.data() + s * image_size,
                                      true, options_.tuning.min_visibility, c))
                            visit(t, c, g);
                    }
                }
            });
            return true;
        });
    }

    // ---- The solves, one file each ----
    // brdf_solve.cpp. The step says which layer, under shadows or not, from the prior or the
    // current estimate, opaque or not, with the attenuation in the EKF's vector (`joint`) or
    // not, and whether a Lafortune lobe stays as it is (`diffuse_only`: Kd and N alone).
    SolveStats solve_brdf(const FitStep& step);
    template <int NB, bool JointA>
    SolveStats solve_brdf_impl(const FitStep& step);
    // attenuation_solve.cpp: Eq. 13 for layer n; gives the layer's mean a.
    double solve_attenuation(int n, bool shadows);
    double solve_attenuation_slab(int n, bool shadows);
    // view_constants.cpp: the reading's constants that are fitted, the others as they are.
    ViewConstants solve_view_constants();
    // diffuse_radiance.cpp: Eq. 14 for layer n.
    void solve_diffuse_radiance(int n);
    // rarely_seen_texels.cpp: every layer's texels that few samples saw.
    void fill_rarely_seen_texels();

    const btf::SampleSource& source_;
    FitOptions options_;
    Progress* progress_;
    SampleStream stream_;
    Material m_;
    std::size_t pixels_ = 0;  // of one measured image (the window)
    std::size_t updates_ = 0;
    std::vector<std::vector<std::uint32_t>> seen_;  // per layer: samples of its last solve
    double planned_ = 1.0;
    int sweep_ = 0;
    double done_ = 0.0;
};

}  // namespace lvst::fit::detail
