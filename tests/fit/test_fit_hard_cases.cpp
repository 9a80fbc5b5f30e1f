// The fitter on the cases that break numerical code: directions near the horizon, layers that
// are fully transparent or hidden under opaque ones, texels no sample sees, very dark, clipped
// and black data, outlier images, a handful of directions, featureless regions, extreme lobe
// exponents, degenerate sample sets, height ranges far off, 1 and 16 layers. In every case the
// output must be finite with each parameter in its valid range, and its error reported (the
// closing figures of each case say how close the fit gets where that is determined at all).
//
// The data are model renders of small known materials (test_fit_support.hpp), 12x12 texels, so
// that each case fits in about a second; the fits use fewer samples per solve than the default
// (the properties checked do not depend on how long the solver runs).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <lvst/fit/evaluation.hpp>
#include <lvst/fit/fit_gradient.hpp>
#include <lvst/fit/fitter.hpp>
#include <lvst/fit/outlier_screen.hpp>

#include "test_fit_support.hpp"

using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;

namespace {

constexpr int kSize = 12;

// Every stored value finite and in the range the model defines for it (material.hpp, Channel;
// the fitter's ParamBounds): a in [0, 1] with the bottom layer opaque, Kd and Ks in [0, max
// albedo], |N.xy| <= 0.9 (N.z > 0), Ld >= 0, lobe coefficients within [-1, 1] (Cz > 0) and the
// exponent within its bounds.
void check_valid(const Material& m) {
    const ParamBounds b;
    REQUIRE(m.layer_count() >= 1);
    for (int n = 0; n < m.layer_count(); ++n) {
        const Layer& layer = m.layers[static_cast<std::size_t>(n)];
        INFO("layer " << n << " at h = " << layer.height);
        REQUIRE(std::isfinite(layer.height));
        for (int c = 0; c < m.channels(); ++c)
            for (float v : layer.plane(static_cast<Channel>(c))) {
                INFO("channel " << channel_name(static_cast<Channel>(c)));
                REQUIRE(std::isfinite(v));
            }
        for (std::size_t t = 0; t < layer.plane(Channel::A).size(); ++t) {
            const TexelParams p = texel_params(layer, m.brdf, t);
            REQUIRE(p.a >= 0.f);
            REQUIRE(p.a <= 1.f);
            if (n + 1 == m.layer_count()) REQUIRE(p.a == 0.f);
            for (int c = 0; c < 3; ++c) {
                REQUIRE(p.kd[c] >= 0.f);
                REQUIRE(p.kd[c] <= b.max_albedo);
            }
            REQUIRE(p.ld >= 0.f);
            REQUIRE(p.nx * p.nx + p.ny * p.ny <= b.max_normal_xy * b.max_normal_xy + 1e-4f);
            if (m.brdf == BrdfModel::Lafortune) {
                for (int c = 0; c < 3; ++c) {
                    REQUIRE(p.ks[c] >= 0.f);
                    REQUIRE(p.ks[c] <= b.max_albedo);
                }
                REQUIRE(std::abs(p.cx) <= b.max_lobe_coefficient + 1e-6f);
                REQUIRE(std::abs(p.cy) <= b.max_lobe_coefficient + 1e-6f);
                REQUIRE(p.cz > 0.f);
                REQUIRE(p.cz <= b.max_lobe_coefficient + 1e-6f);
                REQUIRE(p.k >= b.min_exponent);
                REQUIRE(p.k <= b.max_exponent);
            }
        }
    }
    REQUIRE(std::isfinite(m.phase_weight));
    REQUIRE(m.phase_weight >= 0.f);
    REQUIRE(m.phase_weight <= 1.f);
}

struct Outcome {
    Material material;
    double psnr = 0.0;  // on `reference` (default: the training data), 8-bit sRGB
    double rmse = 0.0;
};

FitOptions quick_options(std::vector<float> heights, BrdfModel brdf = BrdfModel::Diffuse) {
    FitOptions o;
    o.brdf = brdf;
    o.heights = std::move(heights);
    o.threads = 2;
    o.min_samples = 64;
    o.max_samples = 128;
    o.tuning.attenuation_samples = 128;
    return o;
}

// Fits every sample of `source`, checks the result, and reports its error on `reference`
// (the source itself when null).
Outcome fit_checked(const SampleSource& source, const FitOptions& options,
                    const SampleSource* reference = nullptr) {
    std::vector<std::size_t> all(source.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    const FitResult r = fit_material(source, all, options);
    check_valid(r.material);
    const SampleSource& ref = reference ? *reference : source;
    std::vector<std::size_t> probe(ref.size());
    std::iota(probe.begin(), probe.end(), std::size_t{0});
    const EvaluationReport e = evaluate_material(r.material, ref, probe, {}, 2);
    Outcome out{r.material, e.overall.psnr_srgb(), e.overall.rmse()};
    INFO("PSNR " << out.psnr << " dB, RMSE " << out.rmse);
    REQUIRE(std::isfinite(out.rmse));
    REQUIRE(out.psnr > 0.0);
    return out;
}

// Light x view pairs over every combination of the given polar angles and azimuths (degrees).
std::vector<DirectionPair> pairs_at(const std::vector<float>& thetas, const std::vector<float>& phis) {
    std::vector<DirectionPair> pairs;
    for (float tl : thetas)
        for (float pl : phis)
            for (float tv : thetas)
                for (float pv : phis) pairs.push_back(DirectionPair::from_degrees(tl, pl, tv, pv));
    return pairs;
}

// The same images with every value scaled by `gain` and, with `clip`, clipped to [0, 1] as a
// saturated camera would.
SampleSource scaled(const Material& m, const std::vector<DirectionPair>& pairs, float gain,
                    bool clip) {
    std::vector<RgbImage> images;
    for (const DirectionPair& d : pairs) {
        RgbImage img = render_rectified(m, d, EvalOptions{});
        for (float& v : img.rgb) v = clip ? std::min(v * gain, 1.f) : v * gain;
        images.push_back(std::move(img));
    }
    return make_sample_source(std::move(images), pairs, m.tileable, {}, "scaled render");
}

}  // namespace

TEST_CASE("hard case: light and view directions up to 89 degrees", "[fit][hard]") {
    // Parallax up to tan(85) = 11 texels per texel of height (the cap), cosines down to 0.017.
    const Material truth = test::known_material(kSize, {1.f, 0.f}, BrdfModel::Diffuse, 3);
    const auto pairs = pairs_at({0.f, 30.f, 60.f, 80.f, 86.f, 89.f}, {0.f, 90.f, 200.f});
    const Outcome o = fit_checked(test::render_source(truth, pairs), quick_options({1.f, 0.f}));
    // A model render of the model itself: reproduced despite the grazing samples (28.2 dB
    // measured; 22 leaves room for other sample orders and platforms).
    CHECK(o.psnr > 22.0);
}

TEST_CASE("hard case: a fully transparent layer and a layer hidden under an opaque one",
          "[fit][hard]") {
    Material truth = test::known_material(kSize, {2.f, 1.f, 0.f}, BrdfModel::Diffuse, 5);
    // The top layer: fully transparent and black (nothing there). The middle one: opaque
    // everywhere, so the bottom layer is seen by no ray and lit by none (transmittance 0).
    for (std::size_t t = 0; t < truth.texel_count(); ++t) {
        TexelParams top = texel_params(truth.layers[0], truth.brdf, t);
        top.a = 1.f;
        top.kd = glm::vec3(0.f);
        set_texel_params(truth.layers[0], truth.brdf, t, top);
        TexelParams mid = texel_params(truth.layers[1], truth.brdf, t);
        mid.a = 0.f;
        mid.kd = glm::vec3(0.5f, 0.3f, 0.2f);
        set_texel_params(truth.layers[1], truth.brdf, t, mid);
    }
    const Outcome o = fit_checked(test::render_source(truth, test::ubo_pairs(9, 9)),
                                  quick_options({2.f, 1.f, 0.f}));
    // What is determined is recovered: the top layer lets nearly everything through, and the
    // image is reproduced (the hidden bottom layer may take any valid value).
    double top_a = 0.0;
    for (float a : o.material.layers[0].plane(Channel::A)) top_a += a;
    CHECK(top_a / double(o.material.texel_count()) > 0.8);
    CHECK(o.psnr > 30.0);  // measured 36.7 dB
}

TEST_CASE("hard case: texels beyond the window that no sample sees", "[fit][hard]") {
    // A capture window (not tileable) with layers extended for views to 75 degrees, fitted
    // from near-normal views only: the outer texels of the top layer are met by no training
    // ray and get the documented fill (the push-pull average, texel_fill.hpp), finite and in
    // range.
    const Material truth = test::known_material(kSize, {2.f, 0.f}, BrdfModel::Diffuse, 7);
    const auto pairs = pairs_at({0.f, 15.f}, {0.f, 120.f, 240.f});
    std::vector<RgbImage> images;
    for (const DirectionPair& d : pairs) images.push_back(render_rectified(truth, d, EvalOptions{}));
    const SampleSource source = make_sample_source(std::move(images), pairs, false, {}, "window");
    FitOptions o = quick_options({2.f, 0.f});
    const auto oblique = pairs_at({0.f, 75.f}, {0.f, 90.f, 180.f, 270.f});
    o.extents = layer_extents(kSize, kSize, oblique, o.heights, 85.f);
    REQUIRE(o.extents.front().width > kSize);
    const Outcome out = fit_checked(source, o);
    CHECK(out.material.layers.front().extent.width == o.extents.front().width);
    CHECK(out.psnr > 24.0);  // measured 29.9 dB
}

TEST_CASE("hard case: very dark, saturated and black data", "[fit][hard]") {
    const Material truth = test::known_material(kSize, {1.f, 0.f}, BrdfModel::Diffuse, 11);
    const auto pairs = test::ubo_pairs(9, 9);
    SECTION("x 0.06: the fit is the truth's albedo scaled down") {
        const Outcome o = fit_checked(scaled(truth, pairs, 0.06f, false), quick_options({1.f, 0.f}));
        // 8-bit PSNR of images this dark is high for any fit; RMSE is the figure (measured
        // 0.0032, the undimmed fit's 0.043 x 0.06 = 0.0026 and a little).
        CHECK(o.rmse < 0.006);
    }
    SECTION("x 4 clipped at 1: clipped pixels pull the albedo down, nothing breaks") {
        fit_checked(scaled(truth, pairs, 4.f, true), quick_options({1.f, 0.f}));
    }
    SECTION("every image black") {
        const Outcome o = fit_checked(scaled(truth, pairs, 0.f, false), quick_options({1.f, 0.f}));
        // Black reproduced: every albedo at (or next to) zero.
        CHECK(o.rmse < 1e-3);
    }
}

TEST_CASE("hard case: a few outlier images (a flash, a misregistered frame)", "[fit][hard][slow]") {
    // A denser, larger set than the other cases (24x24 texels, 41 x 41 directions): the
    // screen compares each image with those of nearby directions, which a 9 x 9 set lacks.
    constexpr int size = 24;
    const Material truth = test::known_material(size, {1.f, 0.f}, BrdfModel::Diffuse, 13);
    const auto pairs = test::ubo_pairs(2, 2);
    const SampleSource clean = test::render_source(truth, pairs);
    std::vector<RgbImage> images;
    for (const DirectionPair& d : pairs) images.push_back(render_rectified(truth, d, EvalOptions{}));
    // Three flashes (x 8) and two frames shifted by 3 texels.
    const std::vector<std::size_t> flashes = {5, 400, 1200}, misregistered = {300, 900};
    for (std::size_t i : flashes)
        for (float& v : images[i].rgb) v *= 8.f;
    for (std::size_t i : misregistered) {
        const RgbImage copy = images[i];
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                for (int c = 0; c < 3; ++c)
                    images[i].pixel(x, y)[c] = copy.pixel((x + 3) % size, y)[c];
    }
    const SampleSource spoiled =
        make_sample_source(std::move(images), pairs, truth.tileable, {}, "outliers");

    // The screen finds exactly the spoiled images, each for its reason, and none of the clean.
    OutlierScreenOptions so;
    so.threads = 2;
    const OutlierScreen screen = screen_outlier_samples(spoiled, so);
    INFO(screen.explanation);
    std::vector<std::size_t> bright, shifted;
    for (const RejectedSample& r : screen.rejected)
        (r.reason == RejectedSample::Reason::Brightness ? bright : shifted).push_back(r.index);
    CHECK(bright == flashes);
    CHECK(shifted == misregistered);
    CHECK(screen.kept.size() == pairs.size() - 5);
    CHECK(screen_outlier_samples(clean, so).rejected.empty());

    const Outcome good = fit_checked(clean, quick_options({1.f, 0.f}));
    // Least squares over every sample, spoiled ones included (--keep-outliers): the bound
    // catches a fit thrown off entirely (measured on the clean images: clean fit 22.6 dB, with
    // the 5 spoiled of 1681 samples 22.2 dB; on a 9 x 9 set, 5 of 81 cost 3.2 dB).
    const Outcome all = fit_checked(spoiled, quick_options({1.f, 0.f}), &clean);
    CHECK(all.psnr > good.psnr - 5.0);
    // Without the screened images the fit is as good as the clean one (measured 23.1 dB; within
    // 1 dB: other samples, another solver path) and better than with them.
    std::vector<RgbImage> kept_images;
    std::vector<DirectionPair> kept_pairs;
    for (std::size_t k : screen.kept) {
        RgbImage im(size, size);
        spoiled.decode(k, im.rgb);
        kept_images.push_back(std::move(im));
        kept_pairs.push_back(pairs[k]);
    }
    const Outcome screened = fit_checked(
        make_sample_source(std::move(kept_images), kept_pairs, truth.tileable, {}, "screened"),
        quick_options({1.f, 0.f}), &clean);
    CHECK(screened.psnr > good.psnr - 1.0);
    CHECK(screened.psnr > all.psnr);
}

// Clean data must lose nothing: highlights, deep shadows and grazing light change a sample's
// brightness fast between neighbouring directions, and shading moves with the light, without
// any sample being an outlier. The sets: a two-layer Lafortune material (sharp lobes) and a
// three-layer one, 24x24 texels, under all 81 x 81 UBO2003 directions.
TEST_CASE("the outlier screen keeps every sample of clean renders", "[fit][hard]") {
    for (std::uint64_t seed : {3u, 8u}) {
        const Material truth = test::known_material(
            24, seed == 3 ? std::vector<float>{2.f, 0.f} : std::vector<float>{3.f, 1.5f, 0.f},
            BrdfModel::Lafortune, seed);
        const SampleSource clean = test::render_source(truth, test::ubo_pairs(1, 1));
        OutlierScreenOptions so;
        so.threads = 2;
        const OutlierScreen screen = screen_outlier_samples(clean, so);
        INFO("seed " << seed << ": " << screen.explanation);
        CHECK(screen.rejected.empty());
        CHECK(screen.kept.size() == clean.size());
    }
}

TEST_CASE("hard case: few views and few lights", "[fit][hard]") {
    const Material truth = test::known_material(kSize, {1.f, 0.f}, BrdfModel::Diffuse, 17);
    SECTION("4 views x 9 lights") {
        std::vector<DirectionPair> pairs;
        for (float tl : {0.f, 30.f, 60.f})
            for (float pl : {0.f, 120.f, 240.f})
                for (const auto& [tv, pv] : {std::pair{0.f, 0.f}, {30.f, 45.f}, {45.f, 160.f},
                                             {60.f, 280.f}})
                    pairs.push_back(DirectionPair::from_degrees(tl, pl, tv, pv));
        const Outcome o = fit_checked(test::render_source(truth, pairs), quick_options({1.f, 0.f}));
        CHECK(o.psnr > 20.0);  // measured 24.7 dB on the training pairs
    }
    SECTION("one light, 27 views") {
        std::vector<DirectionPair> pairs;
        for (float tv : {0.f, 20.f, 40.f})
            for (float pv : {0.f, 40.f, 80.f, 120.f, 160.f, 200.f, 240.f, 280.f, 320.f})
                pairs.push_back(DirectionPair::from_degrees(30.f, 10.f, tv, pv));
        fit_checked(test::render_source(truth, pairs), quick_options({1.f, 0.f}));
    }
}

TEST_CASE("hard case: a featureless region leaves the attenuation at its prior", "[fit][hard]") {
    // One colour everywhere, over a plain bottom: no sample can tell how much of the colour
    // comes from which layer, so a is undetermined; the prior (fit::FitOptions, the EKF's
    // initial covariance around the start a = 0.5) keeps it from drifting to a bound.
    const std::vector<float> heights{1.f, 0.f};
    Material truth = Material::create(kSize, kSize, BrdfModel::Diffuse, heights, true);
    for (int n = 0; n < 2; ++n)
        for (std::size_t t = 0; t < truth.texel_count(); ++t) {
            TexelParams p = texel_params(truth.layers[n], truth.brdf, t);
            p.a = n == 0 ? 0.5f : 0.f;
            p.kd = glm::vec3(0.4f);
            p.nx = p.ny = 0.f;
            set_texel_params(truth.layers[n], truth.brdf, t, p);
        }
    const Outcome o = fit_checked(test::render_source(truth, test::ubo_pairs(9, 9)),
                                  quick_options({1.f, 0.f}));
    CHECK(o.psnr > 30.0);  // measured: reproduced exactly (99 dB, the cap)
    // Uniform in, uniform out: the spread of a over the texels stays small.
    const auto& a = o.material.layers[0].plane(Channel::A);
    const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
    CHECK(*hi - *lo < 0.1f);
}

TEST_CASE("hard case: Lafortune exponents from 1 to 10000 and lobe bases near 0 and 1",
          "[fit][hard][slow]") {
    for (float k : {1.f, 100.f, 10000.f})
        for (float c : {0.02f, 1.f}) {
            DYNAMIC_SECTION("k = " << k << ", |C| = " << c) {
                Material truth = test::known_material(kSize, {0.f}, BrdfModel::Lafortune, 19);
                for (std::size_t t = 0; t < truth.texel_count(); ++t) {
                    TexelParams p = texel_params(truth.layers[0], truth.brdf, t);
                    p.k = k;
                    p.cx = p.cy = -c;
                    p.cz = c;
                    p.ks = glm::vec3(0.3f);
                    set_texel_params(truth.layers[0], truth.brdf, t, p);
                }
                // The runtime's lobe power is safe for any exponent (test_model.cpp); the
                // fitter's exponent stays within its bounds (1-100: a 10000 lobe is fitted as
                // the sharpest it can hold).
                fit_checked(test::render_source(truth, test::ubo_pairs(5, 5)),
                            quick_options({0.f}, BrdfModel::Lafortune));
            }
        }
}

TEST_CASE("hard case: duplicated directions and too few samples for the parameters",
          "[fit][hard]") {
    const Material truth = test::known_material(kSize, {1.f, 0.f}, BrdfModel::Lafortune, 23);
    SECTION("one direction pair, repeated 40 times") {
        // The Gauss-Newton matrix of every texel has rank 1 (one residual direction repeated):
        // the prior and the damping keep the steps finite.
        const std::vector<DirectionPair> pairs(40, DirectionPair::from_degrees(30.f, 0.f, 20.f, 90.f));
        fit_checked(test::render_source(truth, pairs), quick_options({1.f, 0.f}, BrdfModel::Lafortune));
    }
    SECTION("3 samples for 12 parameters a texel") {
        const std::vector<DirectionPair> pairs{DirectionPair::from_degrees(0.f, 0.f, 0.f, 0.f),
                                               DirectionPair::from_degrees(40.f, 0.f, 20.f, 90.f),
                                               DirectionPair::from_degrees(60.f, 200.f, 50.f, 10.f)};
        fit_checked(test::render_source(truth, pairs), quick_options({1.f, 0.f}, BrdfModel::Lafortune));
    }
}

TEST_CASE("hard case: height ranges far too small and far too large, 1 and 16 layers",
          "[fit][hard][slow]") {
    const Material truth = test::known_material(kSize, {2.f, 0.f}, BrdfModel::Diffuse, 29);
    const SampleSource source = test::render_source(truth, test::ubo_pairs(9, 9));
    SECTION("3 layers within 0.01 texel") { fit_checked(source, quick_options({0.01f, 0.005f, 0.f})); }
    SECTION("3 layers over 200 texels") {
        // Parallax of 200 x tan(75) texels wraps the 12-texel tile many times over.
        fit_checked(source, quick_options({200.f, 100.f, 0.f}));
    }
    SECTION("1 layer") {
        const Outcome o = fit_checked(source, quick_options({1.f}));
        CHECK(o.psnr > 15.0);  // measured 18.1 dB
    }
    SECTION("16 layers") {
        std::vector<float> heights;
        for (int i = 15; i >= 0; --i) heights.push_back(float(i) * 2.f / 15.f);
        const Outcome o = fit_checked(source, quick_options(heights));
        CHECK(o.material.layer_count() == 16);
        CHECK(o.psnr > 17.0);  // measured 20.4 dB (the truth's two layers are among the 16)
    }
}
