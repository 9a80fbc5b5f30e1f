#include <lvst/fit/model_choice.hpp>

#include <algorithm>
#include <chrono>
#include <string>
#include <utility>

#include <lvst/fit/evaluation.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::fit {

using io::format_text;

std::vector<int> auto_layer_candidates(int estimated, bool have_range) {
    std::vector<int> c = {1};
    if (have_range && estimated >= 4) c.push_back((estimated + 1) / 2);
    if (have_range && estimated > 1) c.push_back(estimated);
    return c;
}

namespace {

constexpr double kTolerance = 0.1;  // dB: below what the held-out part resolves

// The 90% of the training samples the candidates are fitted on and the (at most 256) others
// they are judged on.
struct JudgingSplit {
    std::vector<std::size_t> fit_ids, judge_ids;
};

JudgingSplit split_for_judging(const btf::SampleSource& source,
                               const std::vector<std::size_t>& train_ids, std::uint64_t seed) {
    const btf::SampleSplit split = btf::split_samples(train_ids.size(), 0.1, seed ^ 0xA5A5u);
    JudgingSplit j;
    for (std::size_t i : split.train) j.fit_ids.push_back(train_ids[i]);
    const std::size_t judged = std::min<std::size_t>(split.holdout.size(), 256);
    for (std::size_t i = 0; i < judged; ++i)
        j.judge_ids.push_back(train_ids[split.holdout[i * split.holdout.size() / judged]]);
    if (j.fit_ids.empty() || j.judge_ids.empty())
        throw InputError(source.name, "too few samples to choose a model automatically (" +
                                          std::to_string(train_ids.size()) + ")");
    return j;
}

struct Candidate {
    ModelChoice fit;
    double psnr = 0, seconds = 0;
    std::size_t bytes = 0;
};

// Fits one candidate and judges it as it will be stored (half floats); says what it scored.
Candidate fit_candidate(const btf::SampleSource& source, const JudgingSplit& j, int layers,
                        BrdfModel model, const LayerPlan& plan, const FitOptions& base,
                        Progress& progress) {
    Candidate c;
    c.fit.layers = layers;
    c.fit.brdf = model;
    c.fit.placement = plan.place(layers);
    const auto t0 = std::chrono::steady_clock::now();
    FitOptions options = base;
    options.brdf = model;
    options.heights = c.fit.placement.heights;
    c.fit.result = fit_material(source, j.fit_ids, options, &progress);
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Material m = c.fit.result.material;
    quantize_to_half(m);
    c.psnr = evaluate_material(m, source, j.judge_ids, {}, base.threads).overall.psnr_srgb();
    c.bytes = material_parameter_bytes(m);
    const auto texels = double(source.width) * source.height;
    progress.note("auto: " + std::to_string(layers) + " " + std::string(brdf_model_name(model)) +
                  " layer(s): " + format_text("%.2f", c.psnr) + " dB on " +
                  std::to_string(j.judge_ids.size()) + " held-out training samples, " +
                  format_text("%.1f", c.seconds) + " s, " +
                  format_text("%.0f", double(m.stored_floats()) / texels) + " values per texel, " +
                  format_text("%.0f", double(c.bytes) / 1024.0) + " KiB");
    return c;
}

// The layer count among fitted `candidates` (ascending counts): the fewest that reach the
// target; the best within the byte budget; or the fewest within kTolerance of the best. Gives
// its index and why.
std::pair<std::size_t, std::string> pick_layer_count(const std::vector<Candidate>& candidates,
                                                     const ModelRequest& r) {
    std::size_t pick = 0;
    if (r.target_psnr > 0) {
        pick = candidates.size();
        for (std::size_t i = 0; i < candidates.size() && pick == candidates.size(); ++i)
            if (candidates[i].psnr >= r.target_psnr) pick = i;
        if (pick != candidates.size())
            return {pick,
                    "the fewest layers reaching " + format_text("%.2f", r.target_psnr) + " dB"};
        pick = 0;
        for (std::size_t i = 1; i < candidates.size(); ++i)
            if (candidates[i].psnr > candidates[pick].psnr) pick = i;
        return {pick, "none reached " + format_text("%.2f", r.target_psnr) + " dB: the best"};
    }
    if (r.max_bytes > 0) {
        bool any = false;
        for (std::size_t i = 0; i < candidates.size(); ++i)
            if (candidates[i].bytes <= r.max_bytes &&
                (!any || candidates[i].psnr > candidates[pick].psnr)) {
                pick = i;
                any = true;
            }
        return {pick, any ? "the best within " + std::to_string(r.max_bytes) + " bytes"
                          : "none fits in " + std::to_string(r.max_bytes) + " bytes: the smallest"};
    }
    double best = -1e30;
    for (const Candidate& c : candidates) best = std::max(best, c.psnr);
    while (candidates[pick].psnr < best - kTolerance) ++pick;
    return {pick, "the fewest layers within " + format_text("%.1f", kTolerance) +
                      " dB of the best (" + format_text("%.2f", best) + " dB)"};
}

}  // namespace

ModelChoice choose_model(const btf::SampleSource& source, const std::vector<std::size_t>& train_ids,
                         const ModelRequest& r, const LayerPlan& plan, const FitOptions& base,
                         Progress& progress) {
    const JudgingSplit j = split_for_judging(source, train_ids, r.seed);
    const BrdfModel first_model = r.try_lafortune ? BrdfModel::Diffuse : r.brdf;
    std::vector<Candidate> candidates;
    for (int n : r.layer_counts)
        candidates.push_back(fit_candidate(source, j, n, first_model, plan, base, progress));
    auto [pick, why] = pick_layer_count(candidates, r);
    Candidate chosen = std::move(candidates[pick]);
    if (r.try_lafortune) {
        Candidate lobe =
            fit_candidate(source, j, chosen.fit.layers, BrdfModel::Lafortune, plan, base, progress);
        const bool fits = r.max_bytes == 0 || lobe.bytes <= r.max_bytes;
        if (fits && lobe.psnr >= chosen.psnr + kTolerance) {
            why +=
                "; the Lafortune lobe buys " + format_text("%.2f", lobe.psnr - chosen.psnr) + " dB";
            chosen = std::move(lobe);
        } else {
            why += "; diffuse: the Lafortune lobe bought " +
                   format_text("%+.2f", lobe.psnr - chosen.psnr) + " dB" +
                   (fits ? "" : " and exceeds the byte budget");
        }
    }
    progress.note("auto: chose " + std::to_string(chosen.fit.layers) + " " +
                  std::string(brdf_model_name(chosen.fit.brdf)) + " layer(s), " + why +
                  "; the candidates were fitted on " + std::to_string(j.fit_ids.size()) +
                  " of the " + std::to_string(train_ids.size()) +
                  " training samples, and the chosen fit is the result");
    return std::move(chosen.fit);
}

}  // namespace lvst::fit
