// Push-pull fill of undetermined texels (lvst/fit/texel_fill.hpp): what it keeps, what it
// gives the texels it fills, and why it beats copying the nearest seen texel.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include <lvst/fit/texel_fill.hpp>
#include <lvst/runtime/error.hpp>

using lvst::fit::push_pull_fill;

namespace {
constexpr int kW = 48, kH = 40;  // not a power of two: the pyramid's odd sizes are exercised
std::size_t at(int x, int y) { return static_cast<std::size_t>(y) * kW + x; }
}  // namespace

TEST_CASE("push-pull fill keeps every fully confident texel bit for bit", "[fit][fill]") {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<float> plane(kW * kH), confidence(kW * kH);
    for (std::size_t t = 0; t < plane.size(); ++t) {
        plane[t] = u(rng);
        confidence[t] = u(rng) < 0.3f ? 0.f : 1.f;
    }
    const std::vector<float> before = plane;
    push_pull_fill(plane, confidence, kW, kH);
    for (std::size_t t = 0; t < plane.size(); ++t) {
        if (confidence[t] == 1.f) REQUIRE(plane[t] == before[t]);
        REQUIRE(std::isfinite(plane[t]));
    }
}

TEST_CASE("push-pull fill gives a hole in a constant region that constant", "[fit][fill]") {
    // A normalised convolution of a constant is that constant, whatever the weights; 1e-5 is
    // float rounding over the pyramid's few dozen weighted sums.
    std::vector<float> plane(kW * kH, 0.37f), confidence(kW * kH, 1.f);
    for (int y = 10; y < 30; ++y)
        for (int x = 5; x < 40; ++x) {
            plane[at(x, y)] = 100.f;  // the prior left there must not leak into the fill
            confidence[at(x, y)] = 0.f;
        }
    push_pull_fill(plane, confidence, kW, kH);
    for (float v : plane) REQUIRE(std::abs(v - 0.37f) <= 1e-5f);
}

TEST_CASE("push-pull fill takes its value from the nearby seen texels", "[fit][fill]") {
    // Left third 0, right third 1, middle unknown: a filled texel next to one side is much
    // closer to that side's value, and the fill rises monotonically across the gap.
    std::vector<float> plane(kW * kH), confidence(kW * kH, 1.f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            plane[at(x, y)] = x < kW / 3 ? 0.f : 1.f;
            if (x >= kW / 3 && x < 2 * kW / 3) confidence[at(x, y)] = 0.f;
        }
    push_pull_fill(plane, confidence, kW, kH);
    const int y = kH / 2;
    REQUIRE(plane[at(kW / 3, y)] < 0.3f);
    REQUIRE(plane[at(2 * kW / 3 - 1, y)] > 0.7f);
    for (int x = kW / 3; x < 2 * kW / 3 - 1; ++x) REQUIRE(plane[at(x + 1, y)] >= plane[at(x, y)]);
}

TEST_CASE("push-pull fill blends partly confident texels in proportion", "[fit][fill]") {
    // Confidence 0.25 on a texel of value 1 in a field of 0: the result is 0.25 x 1 plus 0.75
    // of the surroundings' average, which is 0 up to the texel's own small share of it.
    std::vector<float> plane(kW * kH, 0.f), confidence(kW * kH, 1.f);
    plane[at(20, 20)] = 1.f;
    confidence[at(20, 20)] = 0.25f;
    push_pull_fill(plane, confidence, kW, kH);
    REQUIRE(std::abs(plane[at(20, 20)] - 0.25f) <= 0.02f);
}

TEST_CASE("push-pull fill errs less than copying the nearest seen texel", "[fit][fill]") {
    // The texture the data did not see is noise about a mean (sigma 0.1): the fill converges
    // to the mean (error about sigma^2), a copy of a seen texel is another draw (about 2
    // sigma^2). 0.75 leaves room for the finite sample of 48 x 20 texels.
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.5f, 0.1f);
    std::vector<float> truth(kW * kH), plane(kW * kH), confidence(kW * kH, 1.f);
    for (std::size_t t = 0; t < truth.size(); ++t) truth[t] = noise(rng);
    plane = truth;
    for (int y = kH / 2; y < kH; ++y)
        for (int x = 0; x < kW; ++x) confidence[at(x, y)] = 0.f;
    push_pull_fill(plane, confidence, kW, kH);
    double fill_error = 0.0, copy_error = 0.0;
    for (int y = kH / 2; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const double copy = truth[at(x, kH / 2 - 1)];  // nearest seen texel: same column
            fill_error += std::pow(plane[at(x, y)] - truth[at(x, y)], 2);
            copy_error += std::pow(copy - truth[at(x, y)], 2);
        }
    REQUIRE(fill_error < 0.75 * copy_error);
}

TEST_CASE("push-pull fill leaves a plane with no confident texel unchanged", "[fit][fill]") {
    std::vector<float> plane(kW * kH, 0.2f), confidence(kW * kH, 0.f);
    push_pull_fill(plane, confidence, kW, kH);
    for (float v : plane) REQUIRE(v == 0.2f);
}

TEST_CASE("push-pull fill rejects planes that do not match their size", "[fit][fill]") {
    std::vector<float> plane(10), confidence(12);
    REQUIRE_THROWS_AS(push_pull_fill(plane, confidence, 2, 5), lvst::InputError);
    REQUIRE_THROWS_AS(push_pull_fill(plane, plane, 0, 5), lvst::InputError);
}
