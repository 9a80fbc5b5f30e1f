// The solver on BTFs rendered by the model itself from a known material: the fit must
// reproduce held-out directions to >= 40 dB and recover the attenuation and albedo.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <numeric>

#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/runtime/error.hpp>

#include "test_fit_support.hpp"

using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;

namespace {

struct Recovery {
    double holdout_psnr = 0.0;
    double holdout_rmse = 0.0;
    double a_mae = 0.0;   // mean |a - a_true| over the layers above the bottom
    double kd_mae = 0.0;  // mean |Kd - Kd_true| over texels that are visible (opaque enough)
    double phase_weight = 0.0;
    double slope_variance = 0.0;
    double shadow_correlation = 0.0;
};

Recovery fit_known(const Material& truth, int light_stride, int view_stride,
                   FitOptions options = {}) {
    const SampleSource source =
        test::render_source(truth, test::ubo_pairs(light_stride, view_stride));
    const SampleSplit split = split_samples(source.size(), 0.1, 42);
    options.brdf = truth.brdf;
    options.threads = 2;
    for (const Layer& l : truth.layers) options.heights.push_back(l.height);
    const FitResult fit = fit_material(source, split.train, options);
    const EvaluationReport held = evaluate_material(fit.material, source, split.holdout, {}, 2);

    Recovery r;
    r.holdout_psnr = held.overall.psnr_srgb();
    r.holdout_rmse = held.overall.rmse();
    r.phase_weight = fit.material.phase_weight;
    r.slope_variance = fit.material.slope_variance;
    r.shadow_correlation = fit.material.shadow_correlation;
    const std::size_t texels = truth.texel_count();
    std::size_t a_count = 0, kd_count = 0;
    for (int n = 0; n < truth.layer_count(); ++n) {
        const Layer& t = truth.layers[n];
        const Layer& f = fit.material.layers[n];
        for (std::size_t i = 0; i < texels; ++i) {
            if (n + 1 < truth.layer_count()) {
                r.a_mae += std::abs(f.plane(Channel::A)[i] - t.plane(Channel::A)[i]);
                ++a_count;
            }
            // Kd is only determined where the layer reflects: opaque texels of upper layers
            // (a < 0.1) and the bottom layer wherever the layers above leave it in view at
            // normal incidence (it cannot be seen anywhere else in every direction).
            bool visible = n + 1 < truth.layer_count() ? t.plane(Channel::A)[i] < 0.1f : true;
            for (int m = 0; m < n && visible; ++m)
                visible = truth.layers[m].plane(Channel::A)[i] > 0.9f;
            if (!visible) continue;
            for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB})
                r.kd_mae += std::abs(f.plane(c)[i] - t.plane(c)[i]);
            kd_count += 3;
        }
    }
    r.a_mae /= double(std::max<std::size_t>(a_count, 1));
    r.kd_mae /= double(std::max<std::size_t>(kd_count, 1));
    return r;
}

// The recovery fits of the material-wide readings: three diffuse layers whose truth holds
// `reading`, refitted with the same budget (8 sweeps as for three diffuse layers, 256-512
// samples per solve) and `fitted` switching on what the fit searches for (from the paper's
// reading, so that each test fits only what it names).
Recovery fit_reading(const std::function<void(Material&)>& reading,
                     const std::function<void(FitOptions&)>& fitted) {
    Material truth = test::known_material(16, {2.f, 1.f, 0.f}, BrdfModel::Diffuse, 2);
    reading(truth);
    FitOptions o;
    o.use_paper_reading();
    o.sweeps = 8;
    o.max_samples = 512;
    o.min_samples = 256;
    fitted(o);
    return fit_known(truth, 2, 1, o);
}

}  // namespace

TEST_CASE("one diffuse layer is fitted back to 40 dB with its albedo", "[fit][solver]") {
    const Material truth = test::known_material(16, {0.5f}, BrdfModel::Diffuse, 1);
    const Recovery r = fit_known(truth, 2, 1);
    INFO("held-out PSNR " << r.holdout_psnr << " dB, Kd MAE " << r.kd_mae);
    CHECK(r.holdout_psnr >= 40.0);
    // 8-bit sRGB input quantises dark values to ~0.3% of their size; the fit averages
    // thousands of samples, so 0.01 leaves room for the residual model error only.
    CHECK(r.kd_mae < 0.01);
}

TEST_CASE("three diffuse layers are fitted back to 40 dB with attenuation and albedo",
          "[fit][solver][slow]") {
    const Material truth = test::known_material(16, {2.f, 1.f, 0.f}, BrdfModel::Diffuse, 2);
    FitOptions o;
    o.sweeps = 8;  // three layers sweep against each other; 8 x 512 samples settle them
    o.max_samples = 512;
    o.min_samples = 256;
    const Recovery r = fit_known(truth, 2, 1, o);
    INFO("held-out PSNR " << r.holdout_psnr << " dB, a MAE " << r.a_mae << ", Kd MAE " << r.kd_mae);
    CHECK(r.holdout_psnr >= 40.0);
    // Attenuation is only determined up to the ambiguity of flat regions (paper Sec. 4.3);
    // 0.1 of the [0, 1] range on average still tells opaque from transparent everywhere.
    CHECK(r.a_mae < 0.1);
    // Kd of visible texels (albedos 0.15-0.75): within 0.1 on average. Errors concentrate at
    // the soft edges of the opaque blobs, where radiance and attenuation trade off (measured
    // ~0.04-0.08).
    CHECK(r.kd_mae < 0.1);
}

TEST_CASE("a fitted phase weight recovers the particle share of a known material, and none "
          "where there is none",
          "[fit][solver][slow]") {
    for (const float truth_weight : {0.6f, 0.f}) {
        const Recovery r =
            fit_reading([&](Material& truth) { truth.phase_weight = truth_weight; },
                        [](FitOptions& o) {
                            o.reading.fit_phase_weight = true;
                            o.reading.phase_weight = 0.3f;  // a start away from both answers
                        });
        INFO("truth " << truth_weight << " fitted " << r.phase_weight << ", held-out PSNR "
                      << r.holdout_psnr << " dB");
        // 0.1: the weight trades off against Kd and N where the phase function and the cosine
        // law look alike (near normal light and view); the renders must still match closely.
        CHECK(std::abs(r.phase_weight - truth_weight) < 0.1);
        CHECK(r.holdout_psnr >= 35.0);
    }
}

TEST_CASE("a fitted slope variance recovers the visible-normal lean of a known material, and "
          "none where there is none",
          "[fit][solver][slow]") {
    for (const float truth_variance : {0.2f, 0.f}) {
        const Recovery r =
            fit_reading([&](Material& truth) { truth.slope_variance = truth_variance; },
                        [](FitOptions& o) { o.reading.fit_slope_variance = true; });
        INFO("truth " << truth_variance << " fitted " << r.slope_variance << ", held-out PSNR "
                      << r.holdout_psnr << " dB");
        // 0.05: the lean trades off against the fitted normals near normal views, and the
        // search places the minimum of a flat error to a fraction of its grid step (0.04-0.16
        // around 0.2); the renders must still match closely.
        CHECK(std::abs(r.slope_variance - truth_variance) < 0.05);
        CHECK(r.holdout_psnr >= 35.0);
    }
}

TEST_CASE("a fitted shadow correlation finds the length of a known material, and independent "
          "lookups in the paper's model",
          "[fit][solver][slow]") {
    for (const float truth_length : {8.f, 0.f}) {
        const Recovery r =
            fit_reading([&](Material& truth) { truth.shadow_correlation = truth_length; },
                        [](FitOptions& o) {
                            o.reading.fit_shadow_correlation = true;
                            o.reading.fit_slope_variance = true;  // together, as `lvst fit` fits them
                        });
        INFO("truth " << truth_length << " fitted " << r.shadow_correlation << " (slope variance "
                      << r.slope_variance << "), held-out PSNR " << r.holdout_psnr << " dB");
        // The sweeps choose among 0, 4, 8, 16 (the truth is one of them); the joint refinement
        // then moves a length > 0 continuously (measured 7.94) and keeps 0 at 0. Within a
        // texel: the next candidates are 4 texels away.
        if (truth_length == 0.f)
            CHECK(r.shadow_correlation == 0.f);
        else
            CHECK(r.shadow_correlation == Approx(truth_length).margin(1.0));
        CHECK(r.slope_variance < 0.05);
        CHECK(r.holdout_psnr >= 35.0);
    }
}

TEST_CASE("one lafortune layer is fitted back to 40 dB with its albedo", "[fit][solver]") {
    const Material truth = test::known_material(16, {0.5f}, BrdfModel::Lafortune, 3);
    const Recovery r = fit_known(truth, 2, 1);
    INFO("held-out PSNR " << r.holdout_psnr << " dB, Kd MAE " << r.kd_mae);
    CHECK(r.holdout_psnr >= 40.0);
    // Kd and the lobe trade off where the lobe is broad; 0.03 is 10% of the lobe's albedo.
    CHECK(r.kd_mae < 0.03);
}

TEST_CASE("three lafortune layers are fitted back to 40 dB with attenuation and albedo",
          "[fit][solver][slow]") {
    const Material truth = test::known_material(16, {2.f, 1.f, 0.f}, BrdfModel::Lafortune, 4);
    FitOptions o;
    o.sweeps = 12;  // the lobes of three layers converge more slowly than diffuse layers
    o.max_samples = 1024;
    o.min_samples = 256;
    const Recovery r = fit_known(truth, 2, 1, o);
    INFO("held-out PSNR " << r.holdout_psnr << " dB, a MAE " << r.a_mae << ", Kd MAE " << r.kd_mae);
    CHECK(r.holdout_psnr >= 40.0);
    CHECK(r.a_mae < 0.1);  // as for three diffuse layers
    CHECK(r.kd_mae < 0.1);
}

TEST_CASE("the fit is deterministic for a seed and independent of the thread count",
          "[fit][solver]") {
    const Material truth = test::known_material(12, {1.f, 0.f}, BrdfModel::Diffuse, 5);
    const SampleSource source = test::render_source(truth, test::ubo_pairs(4, 2));
    FitOptions o;
    o.heights = {1.f, 0.f};
    o.max_samples = 512;
    o.min_samples = 256;
    o.sweeps = 1;
    o.threads = 1;
    const FitResult one = fit_material(source, {}, o);
    o.threads = 2;
    const FitResult two = fit_material(source, {}, o);
    for (int n = 0; n < 2; ++n)
        for (int c = 0; c < kDiffuseChannelCount; ++c)
            CHECK(one.material.layers[n].planes[c] == two.material.layers[n].planes[c]);
    // The default reading's material-wide constants are fitted over whole renders, in parallel.
    CHECK(one.material.phase_weight == two.material.phase_weight);
    CHECK(one.material.slope_variance == two.material.slope_variance);
    CHECK(one.material.shadow_correlation == two.material.shadow_correlation);
}

TEST_CASE("fit rejects inconsistent options", "[fit][solver]") {
    const Material truth = test::known_material(8, {0.f}, BrdfModel::Diffuse, 6);
    const SampleSource source = test::render_source(truth, test::ubo_pairs(20, 20));
    FitOptions o;
    CHECK_THROWS_AS(fit_material(source, {}, o), InputError);  // no layers
    o.heights = {0.f, 1.f};                                    // increasing
    CHECK_THROWS_AS(fit_material(source, {}, o), InputError);
}
