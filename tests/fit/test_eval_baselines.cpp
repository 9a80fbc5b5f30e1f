// Whole-image evaluation and the baselines of `lvst eval --baselines` (lvst/fit/evaluation.hpp,
// lvst/fit/baselines.hpp), on tiny in-memory sources with exact expectations.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <lvst/fit/baselines.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/sampling.hpp>

#include "test_fit_support.hpp"

using namespace lvst;
using namespace lvst::fit;

namespace {

std::vector<DirectionPair> random_pairs(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> theta(0.f, 75.f), phi(0.f, 360.f);
    std::vector<DirectionPair> d;
    for (std::size_t i = 0; i < n; ++i) {
        const float lt = theta(rng), lp = phi(rng), vt = theta(rng), vp = phi(rng);
        d.push_back(DirectionPair::from_degrees(lt, lp, vt, vp));
    }
    return d;
}

std::vector<RgbImage> random_images(std::size_t n, int w, int h, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<RgbImage> images;
    for (std::size_t i = 0; i < n; ++i) {
        RgbImage im(w, h);
        for (float& v : im.rgb) v = u(rng);
        images.push_back(std::move(im));
    }
    return images;
}

// The k nearest training directions of `q` by brute force, with weights 1/d^4 normalised:
// the definition the k-d tree must reproduce.
std::vector<std::pair<std::size_t, double>> brute_force_knn(const std::vector<DirectionPair>& train,
                                                            const DirectionPair& q, int k) {
    std::vector<std::pair<double, std::size_t>> d;
    for (std::size_t i = 0; i < train.size(); ++i) {
        const auto a = DirectionKnn::point(train[i]), b = DirectionKnn::point(q);
        double d2 = 0.0;
        for (int c = 0; c < 6; ++c)
            d2 += (double(a[c]) - double(b[c])) * (double(a[c]) - double(b[c]));
        d.emplace_back(d2, i);
    }
    std::sort(d.begin(), d.end());
    std::vector<std::pair<std::size_t, double>> out;
    double total = 0.0;
    for (int i = 0; i < k; ++i) {
        const double w = 1.0 / (d[i].first * d[i].first);
        out.emplace_back(d[i].second, w);
        total += w;
    }
    for (auto& [id, w] : out) w /= total;
    return out;
}

}  // namespace

TEST_CASE("compare_images counts every measured pixel, and box-filters 2x2 for half resolution",
          "[fit][eval]") {
    // 3x2 image: blocks (0-1, 0-1) of 4 pixels and (2, 0-1) of 2 at the odd border. Measured
    // black; predicted white at (0,0) only.
    const int w = 3, h = 2;
    std::vector<float> measured(w * h * 3, 0.f), predicted(w * h * 3, 0.f);
    for (int c = 0; c < 3; ++c) predicted[c] = 1.f;
    ErrorStats all, valid;
    compare_images(predicted, measured, w, h, nullptr, nullptr, all, valid);
    CHECK(all.pixels == 6);
    CHECK(all.valid_pixels == 6);
    CHECK(all.values == 18);
    CHECK(all.sum_sq_srgb8 == 3.0 * 255 * 255);
    CHECK(all.sum_sq_linear == 3.0);
    // The first block averages to 0.25 linear: sRGB 1.055 * 0.25^(1/2.4) - 0.055 = 0.5371,
    // code 137; the second block is black.
    CHECK(all.values_half == 6);
    CHECK(all.sum_sq_srgb8_half == 3.0 * 137 * 137);

    // Pixel (2,1) rendered with a lookup outside the layers: counted, but not valid, and the
    // border block drops out of the valid-only half resolution figure.
    ValidityMask render_valid(w * h, 1);
    render_valid[1 * w + 2] = 0;
    compare_images(predicted, measured, w, h, nullptr, &render_valid, all, valid);
    CHECK(all.pixels == 6);
    CHECK(all.valid_pixels == 5);
    CHECK(all.coverage() == Approx(5.0 / 6.0));
    CHECK(valid.pixels == 5);
    CHECK(valid.values == 15);
    CHECK(valid.values_half == 3);
    CHECK(valid.sum_sq_srgb8 == 3.0 * 255 * 255);

    // A pixel the data set never measured is left out everywhere, the block averages the rest.
    ValidityMask measured_mask(w * h, 1);
    measured_mask[0] = 0;
    compare_images(predicted, measured, w, h, &measured_mask, nullptr, all, valid);
    CHECK(all.pixels == 5);
    CHECK(all.values == 15);
    CHECK(all.sum_sq_srgb8 == 0.0);
    CHECK(all.values_half == 6);
    CHECK(all.sum_sq_srgb8_half == 0.0);
}

TEST_CASE("whole-image evaluation counts the pixels a valid-only count skipped", "[fit][eval]") {
    // A capture window (not tileable) with its top layer 3 texels up: at 60 degrees a view
    // looks 5.2 texels beyond the window, so a border of every oblique render clamps.
    const int size = 12;
    Material m =
        Material::create(size, size, BrdfModel::Diffuse, std::vector<float>{3.f, 0.f}, false);
    const auto tex = test::periodic_noise(size, size, 7);
    for (int n = 0; n < 2; ++n)
        for (std::size_t t = 0; t < m.texel_count(); ++t) {
            TexelParams p = texel_params(m.layers[n], m.brdf, t);
            p.kd = glm::vec3{0.2f + 0.6f * tex[t], 0.5f, n == 0 ? 0.3f : 0.8f};
            p.a = n == 0 ? (tex[t] > 0.5f ? 0.f : 1.f) : 0.f;
            set_texel_params(m.layers[n], m.brdf, t, p);
        }
    // The "measurement": the same layers wrapped around (what a tile would show), so the two
    // agree inside the window and differ where the window's render clamps.
    Material wrapped = m;
    wrapped.tileable = true;
    const std::vector<DirectionPair> dirs = {DirectionPair::from_degrees(30, 0, 0, 0),
                                             DirectionPair::from_degrees(30, 90, 60, 0),
                                             DirectionPair::from_degrees(45, 200, 60, 135)};
    const btf::SampleSource measured = test::render_source(wrapped, dirs);

    const EvaluationReport r = evaluate_material(m, measured, {}, {}, 2);
    const std::size_t pixels = dirs.size() * m.texel_count();
    CHECK(r.overall.pixels == pixels);
    CHECK(r.overall.values == 3 * pixels);
    CHECK(r.overall.samples == dirs.size());
    CHECK(r.overall.valid_pixels < pixels);
    CHECK(r.overall.coverage() < 0.9);  // two views of three clamp a 5-texel border
    CHECK(r.valid_only.pixels == r.overall.valid_pixels);

    // The same figures, computed here independently over every pixel and over the valid ones.
    double all_sq = 0.0, valid_sq = 0.0;
    std::size_t all_n = 0, valid_n = 0;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
        ValidityMask valid;
        const RgbImage render = render_rectified(m, dirs[k], {}, {}, &valid);
        std::vector<float> truth(m.texel_count() * 3);
        measured.decode(k, truth);
        for (std::size_t t = 0; t < m.texel_count(); ++t)
            for (int c = 0; c < 3; ++c) {
                const double d = double(linear_to_srgb8(render.rgb[t * 3 + c])) -
                                 double(linear_to_srgb8(truth[t * 3 + c]));
                all_sq += d * d;
                ++all_n;
                if (valid[t]) valid_sq += d * d, ++valid_n;
            }
    }
    CHECK(r.overall.psnr_srgb() == Approx(ErrorStats::psnr(all_sq, all_n)).epsilon(1e-12));
    CHECK(r.valid_only.psnr_srgb() == Approx(ErrorStats::psnr(valid_sq, valid_n)).epsilon(1e-12));
    // Inside the window the clamped and the wrapped layers agree; the clamped border is what
    // the whole-image figure adds, and it costs dB.
    INFO("whole image " << r.overall.psnr_srgb() << " dB, valid only " << r.valid_only.psnr_srgb());
    CHECK(r.overall.psnr_srgb() < r.valid_only.psnr_srgb() - 1.0);

    // The per-theta rows hold every pixel too.
    std::size_t binned = 0;
    for (const auto& b : r.by_view_theta) binned += b.stats.pixels;
    CHECK(binned == pixels);
}

TEST_CASE("kNN returns a training image at its direction and the 1/d^4 blend of 4 elsewhere",
          "[fit][baselines]") {
    const int w = 5, h = 4;
    const std::vector<DirectionPair> train_dirs = random_pairs(40, 3);
    const std::vector<RgbImage> train_images = random_images(40, w, h, 4);
    const btf::SampleSource train =
        btf::make_sample_source(train_images, train_dirs, false, {}, "train");

    SECTION("weights agree with a brute-force search") {
        const DirectionKnn knn(train_dirs);
        for (const DirectionPair& q : random_pairs(25, 9)) {
            const auto got = knn.query(q);
            const auto want = brute_force_knn(train_dirs, q, 4);
            REQUIRE(got.size() == 4);
            for (int i = 0; i < 4; ++i) {
                CHECK(got[i].index == want[i].first);
                // Both in double from the same float points: only summation order differs.
                CHECK(got[i].weight == Approx(want[i].second).epsilon(1e-12));
            }
        }
        const auto exact = knn.query(train_dirs[17]);
        REQUIRE(exact.size() == 1);
        CHECK(exact[0].index == 17);
        CHECK(exact[0].weight == 1.0);
    }

    SECTION("at the training directions it is exact") {
        const BaselineReport r = evaluate_knn(train, {}, train, {}, {}, 2);
        CHECK(r.error.overall.sum_sq_linear == 0.0);
        CHECK(r.error.overall.psnr_srgb() == 99.0);
        CHECK(r.floats == 40u * w * h * 3);
    }

    SECTION("elsewhere it is the weighted blend") {
        const std::vector<DirectionPair> queries = random_pairs(12, 11);
        std::vector<RgbImage> blends;
        for (const DirectionPair& q : queries) {
            RgbImage b(w, h);
            for (const auto& [id, wt] : brute_force_knn(train_dirs, q, 4))
                for (std::size_t v = 0; v < b.rgb.size(); ++v)
                    b.rgb[v] += float(wt) * train_images[id].rgb[v];
            blends.push_back(std::move(b));
        }
        const btf::SampleSource eval = btf::make_sample_source(blends, queries, false, {}, "eval");
        const BaselineReport r = evaluate_knn(train, {}, eval, {}, {}, 2);
        // Four float products summed in the same order: equal up to float rounding of values
        // in [0, 1].
        CHECK(r.error.overall.rmse() < 1e-6);
        CHECK(r.error.overall.values == queries.size() * w * h * 3);
    }

    SECTION("training indices select the samples the blend may use") {
        std::vector<std::size_t> even;
        for (std::size_t i = 0; i < 40; i += 2) even.push_back(i);
        // At an odd training direction, the odd sample itself is not available.
        const std::vector<std::size_t> odd = {1, 3, 5};
        const BaselineReport r = evaluate_knn(train, even, train, odd, {}, 1);
        CHECK(r.floats == even.size() * w * h * 3);
        CHECK(r.error.overall.sum_sq_linear > 0.0);
    }
}

TEST_CASE(
    "PCA reproduces the training images with enough components and stays within the "
    "LVST's storage",
    "[fit][baselines]") {
    const int w = 8, h = 8;
    const std::size_t pixels = w * h;

    SECTION("a rank-3 BTF is reproduced by 3 components") {
        const std::size_t n = 30;
        const std::vector<DirectionPair> dirs = random_pairs(n, 21);
        const std::vector<RgbImage> basis = random_images(4, w, h, 22);  // mean + 3 directions
        std::mt19937_64 rng(23);
        std::uniform_real_distribution<float> u(-1.f, 1.f);
        std::vector<RgbImage> images;
        for (std::size_t i = 0; i < n; ++i) {
            RgbImage im = basis[0];
            for (int j = 1; j < 4; ++j) {
                const float c = u(rng);
                for (std::size_t v = 0; v < im.rgb.size(); ++v) im.rgb[v] += c * basis[j].rgb[v];
            }
            images.push_back(std::move(im));
        }
        const btf::SampleSource src = btf::make_sample_source(images, dirs, true, {}, "rank3");
        PcaOptions o;
        o.components = 3;
        const PcaModel pca = PcaModel::build(src, {}, o, 2);
        CHECK(pca.components() == 3);
        std::vector<float> out(pixels * 3);
        double worst = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            pca.predict(dirs[i], out);
            for (std::size_t v = 0; v < out.size(); ++v)
                worst = std::max(worst, double(std::fabs(out[v] - images[i].rgb[v])));
        }
        // Values of magnitude ~3 in float through a few products: a few ulps times the size.
        CHECK(worst < 1e-4);
    }

    SECTION("as many components as samples: near-lossless on random images") {
        const std::size_t n = 20;
        const std::vector<DirectionPair> dirs = random_pairs(n, 31);
        const std::vector<RgbImage> images = random_images(n, w, h, 32);
        const btf::SampleSource src = btf::make_sample_source(images, dirs, true, {}, "random");
        PcaOptions o;
        o.components = 100;  // capped at min(samples, pixels) = 20
        const BaselineReport r = evaluate_pca(src, {}, src, {}, o, 2);
        CHECK(r.components == 20);
        CHECK(r.floats == pca_stored_floats(20, pixels, n));
        // Full rank, no spectrum to truncate: float rounding only (rmse of values in [0, 1]).
        CHECK(r.error.overall.rmse() < 1e-5);
        CHECK(r.error.overall.psnr_srgb() > 60.0);
    }

    SECTION("the same seed gives the same model for any thread count") {
        const std::vector<DirectionPair> dirs = random_pairs(25, 41);
        const btf::SampleSource src =
            btf::make_sample_source(random_images(25, w, h, 42), dirs, true, {}, "random");
        PcaOptions o;
        o.components = 4;
        const PcaModel a = PcaModel::build(src, {}, o, 1), b = PcaModel::build(src, {}, o, 2);
        std::vector<float> pa(pixels * 3), pb(pixels * 3);
        for (const DirectionPair& q : random_pairs(5, 43)) {
            a.predict(q, pa);
            b.predict(q, pb);
            CHECK(pa == pb);
        }
    }

    SECTION("the equal-storage rule picks the most components that fit") {
        // Per channel c (pixels + samples) + pixels; the budget is the total of three channels.
        CHECK(pca_components_for_budget(3 * (3 * (64 + 30) + 64), 64, 30) == 3);
        CHECK(pca_components_for_budget(3 * (3 * (64 + 30) + 64) - 1, 64, 30) == 2);
        CHECK(pca_components_for_budget(3 * 64, 64, 30) == 0);
        CHECK(pca_components_for_budget(std::size_t{1} << 40, 64, 30) == 30);

        // Against a material: two diffuse layers of 8x8 store 2 x 7 x 64 = 896 floats.
        const Material m = test::known_material(8, {1.f, 0.f}, BrdfModel::Diffuse, 5);
        const std::vector<DirectionPair> dirs = test::ubo_pairs(9, 9);  // 81 pairs
        const btf::SampleSource src = test::render_source(m, dirs);
        BaselineOptions bo;
        bo.knn = false;
        bo.one_layer = false;
        const auto rows = evaluate_with_baselines(m, src, {}, src, {}, bo, 2);
        REQUIRE(rows.size() == 2);
        CHECK(rows[0].method == "lvst");
        CHECK(rows[0].floats == 896);
        CHECK(rows[1].method == "pca");
        CHECK(rows[1].floats <= rows[0].floats);
        CHECK(pca_stored_floats(rows[1].components + 1, 64, dirs.size()) > rows[0].floats);
    }

    SECTION("a training matrix above the limit is refused before any work") {
        const std::vector<DirectionPair> dirs = random_pairs(10, 51);
        const btf::SampleSource src =
            btf::make_sample_source(random_images(10, w, h, 52), dirs, true, {}, "big");
        PcaOptions o;
        o.max_matrix_bytes = 10 * pixels * sizeof(float) - 1;
        CHECK_THROWS_AS(PcaModel::build(src, {}, o, 1), InputError);
    }
}

TEST_CASE("the one-layer baseline fits a single diffuse layer at the middle of the range",
          "[fit][baselines]") {
    const Material m = test::known_material(8, {2.f, 1.f, 0.f}, BrdfModel::Diffuse, 6);
    const btf::SampleSource src = test::render_source(m, test::ubo_pairs(9, 3));
    const btf::SampleSplit split = btf::split_samples(src.size(), 0.2, 1);
    BaselineOptions bo;
    bo.knn = false;
    bo.pca = false;
    const auto rows = evaluate_with_baselines(m, src, split.train, src, split.holdout, bo, 2);
    REQUIRE(rows.size() == 2);
    CHECK(rows[1].method == "one_layer");
    CHECK(rows[1].height == 1.f);
    CHECK(rows[1].floats == 7u * 64);
    CHECK(rows[1].build_seconds > 0.0);
    CHECK(rows[1].error.overall.samples == split.holdout.size());
    // The true material against its own renders is exact (99 dB); one flat layer cannot show
    // the parallax of three.
    CHECK(rows[0].error.overall.psnr_srgb() > rows[1].error.overall.psnr_srgb());
}
