// Properties of the ground-truth tracer: exact parallax, determinism, the acceleration grid
// against brute force, and that the presets have real volume and cast shadows.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/sampling.hpp>

namespace {

using namespace lvst;
using namespace lvst::btf;
using namespace lvst::groundtruth;

std::vector<float> random_grid(int w, int h, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.05f, 0.95f);
    std::vector<float> t(std::size_t(w) * h * 3);
    for (float& v : t) v = u(rng);
    return t;
}

float max_abs_difference(const RgbImage& a, const RgbImage& b) {
    float worst = 0.f;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) worst = std::max(worst, std::abs(a.rgb[i] - b.rgb[i]));
    return worst;
}

// Mean absolute difference between `img` and `ref` shifted by s along x (periodic, bilinear).
float shifted_difference(const RgbImage& img, const RgbImage& ref, float s) {
    double sum = 0.0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float fx = float(x) + s;
            const float x0 = std::floor(fx), t = fx - x0;
            const int i0 = wrap_index(int(x0), ref.width), i1 = wrap_index(int(x0) + 1, ref.width);
            for (int c = 0; c < 3; ++c) {
                const float v = ref.pixel(i0, y)[c] * (1.f - t) + ref.pixel(i1, y)[c] * t;
                sum += std::abs(img.pixel(x, y)[c] - v);
            }
        }
    return float(sum / double(img.rgb.size()));
}

// The smallest mean difference over shifts along x in [-16, 16]: a search with step 1/8 texel,
// refined to 1/256 around the best.
float best_shift_difference(const RgbImage& img, const RgbImage& ref) {
    float best = 1e9f, best_s = 0.f;
    for (float s = -16.f; s <= 16.f; s += 0.125f) {
        const float d = shifted_difference(img, ref, s);
        if (d < best) best = d, best_s = s;
    }
    for (float s = best_s - 0.125f; s <= best_s + 0.125f; s += 1.f / 256.f)
        best = std::min(best, shifted_difference(img, ref, s));
    return best;
}

SceneOptions small(int size = 16, std::uint64_t seed = 3) {
    SceneOptions o;
    o.width = o.height = size;
    o.seed = seed;
    return o;
}

const GroundTruthPreset kMaterials[] = {GroundTruthPreset::Carpet, GroundTruthPreset::Pebbles,
                                        GroundTruthPreset::Weave,  GroundTruthPreset::Pile,
                                        GroundTruthPreset::Stalks};

}  // namespace

TEST_CASE("parallax of a plane at height h is h tan(theta) texels along phi", "[groundtruth]") {
    const int w = 24, h = 20;
    const float z = 1.75f;
    const auto kd = random_grid(w, h, 5);
    const GroundTruthScene scene = make_textured_plane(w, h, z, kd);
    TraceOptions t;
    t.spp = 1;
    t.ambient = 0.f;
    for (const auto& [theta, phi] : std::vector<std::pair<float, float>>{{30, 0}, {45, 90}, {60, 200}, {75, 315}}) {
        const glm::vec3 wo = direction_from_degrees(theta, phi);
        const RgbImage img = render_groundtruth(scene, {{0.f, 0.f, 1.f}, wo}, t);
        const float shift = z * std::tan(theta * kDegToRad);
        const float phi_r = phi * kDegToRad;
        float worst = 0.f;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                // Light straight above: the pixel is the texture itself at the shifted position.
                const glm::vec2 q{float(x) + shift * std::cos(phi_r), float(y) + shift * std::sin(phi_r)};
                const BilinearFootprint f = bilinear_footprint(w, h, true, q);
                for (int c = 0; c < 3; ++c) {
                    const float a = kd[f.i00 * 3 + c], b = kd[f.i10 * 3 + c];
                    const float cc = kd[f.i01 * 3 + c], d = kd[f.i11 * 3 + c];
                    const float top = a + f.fx * (b - a), bottom = cc + f.fx * (d - cc);
                    worst = std::max(worst, std::abs(img.pixel(x, y)[c] - (top + f.fy * (bottom - top))));
                }
            }
        INFO("theta " << theta << " phi " << phi);
        // Float rounding of the hit position (|q| < 40, a few ulps) times texel gradients < 1.
        CHECK(worst < 2e-5f);
    }
}

TEST_CASE("the same seed gives identical images, for any thread count", "[groundtruth]") {
    const DirectionPair pair = DirectionPair::from_degrees(60.f, 30.f, 45.f, 200.f);
    TraceOptions t;
    t.spp = 4;
    t.seed = 9;
    const auto a = render_groundtruth(make_groundtruth_scene(GroundTruthPreset::Carpet, small(16, 9)), pair, t, 1);
    const auto b = render_groundtruth(make_groundtruth_scene(GroundTruthPreset::Carpet, small(16, 9)), pair, t, 2);
    CHECK(a.rgb == b.rgb);
    t.seed = 10;
    const auto c = render_groundtruth(make_groundtruth_scene(GroundTruthPreset::Carpet, small(16, 10)), pair, t, 2);
    CHECK(max_abs_difference(a, c) > 0.05f);
}

TEST_CASE("the acceleration grid finds the same hits and shadows as brute force", "[groundtruth]") {
    TraceOptions grid;
    grid.spp = 4;
    TraceOptions brute = grid;
    brute.accelerate = false;
    for (GroundTruthPreset p : kMaterials) {
        // 20x12: a non-square tile, so that wrapping in x and y are both exercised.
        SceneOptions o = small();
        o.width = 20;
        o.height = 12;
        const GroundTruthScene scene = make_groundtruth_scene(p, o);
        for (const DirectionPair& pair : {DirectionPair::from_degrees(0, 0, 0, 0),
                                          DirectionPair::from_degrees(75, 30, 60, 200),
                                          DirectionPair::from_degrees(45, 270, 80, 100),
                                          DirectionPair::from_degrees(70, 135, 75, 315)}) {
            const RgbImage a = render_groundtruth(scene, pair, grid, 2);
            const RgbImage b = render_groundtruth(scene, pair, brute, 2);
            INFO("preset " << int(p));
            // Both paths run the same intersection code on the same translated rays, and ties go
            // to the lower primitive index: results agree to the last bit up to rounding of sums.
            CHECK(max_abs_difference(a, b) <= 1e-6f);
        }
    }
}

TEST_CASE("presets have real volume: views are not a single shift of the top view", "[groundtruth]") {
    TraceOptions t;
    t.spp = 1;  // pixel-centre rays: a shifted plane is then exactly a shifted bilinear image
    t.ambient = 0.f;
    const glm::vec3 light{0.f, 0.f, 1.f};
    auto best = [&](const GroundTruthScene& scene) {
        const RgbImage top = render_groundtruth(scene, {light, {0.f, 0.f, 1.f}}, t, 2);
        const RgbImage side = render_groundtruth(scene, {light, direction_from_degrees(60.f, 0.f)}, t, 2);
        return best_shift_difference(side, top);
    };
    // Reference: a plane IS a single shift, so the search finds it (up to the 1/256 texel step
    // of the search on a random texture).
    const float plane = best(make_groundtruth_scene(GroundTruthPreset::Plane, small(32)));
    CHECK(plane < 0.005f);
    for (GroundTruthPreset p : kMaterials) {
        const float d = best(make_groundtruth_scene(p, small(32)));
        INFO("preset " << int(p) << ": best single-shift difference " << d << " (plane " << plane << ")");
        CHECK(d > 4.f * plane);
        CHECK(d > 0.02f);
    }
}

TEST_CASE("presets cast shadows: grazing light leaves pixels darker than cos predicts", "[groundtruth]") {
    TraceOptions on;
    on.spp = 4;
    TraceOptions off = on;
    off.shadows = false;
    const DirectionPair pair = DirectionPair::from_degrees(75.f, 30.f, 0.f, 0.f);
    // The plane has nothing above it: shadows change nothing.
    const GroundTruthScene plane = make_groundtruth_scene(GroundTruthPreset::Plane, small());
    CHECK(render_groundtruth(plane, pair, on).rgb == render_groundtruth(plane, pair, off).rgb);
    for (GroundTruthPreset p : kMaterials) {
        const GroundTruthScene scene = make_groundtruth_scene(p, small(32));
        const RgbImage a = render_groundtruth(scene, pair, on, 2);
        const RgbImage b = render_groundtruth(scene, pair, off, 2);
        std::size_t darker = 0;
        for (std::size_t i = 0; i < a.pixel_count(); ++i) {
            CHECK(a.rgb[i * 3] <= b.rgb[i * 3] + 1e-6f);  // shadows only ever remove light
            darker += a.rgb[i * 3 + 1] < 0.7f * b.rgb[i * 3 + 1] ? 1 : 0;
        }
        INFO("preset " << int(p) << ": " << darker << " of " << a.pixel_count() << " pixels in shadow");
        CHECK(darker > a.pixel_count() / 10);
    }
}

TEST_CASE("presets tile: the image continues across its border like inside it", "[groundtruth]") {
    TraceOptions t;
    t.spp = 4;
    const DirectionPair pair = DirectionPair::from_degrees(45.f, 120.f, 30.f, 20.f);
    for (GroundTruthPreset p : kMaterials) {
        const RgbImage img = render_groundtruth(make_groundtruth_scene(p, small(32)), pair, t, 2);
        // Mean difference between horizontally adjacent columns x and x+1 (mod width).
        auto column_step = [&](int x) {
            double sum = 0.0;
            for (int y = 0; y < img.height; ++y)
                for (int c = 0; c < 3; ++c)
                    sum += std::abs(img.pixel((x + 1) % img.width, y)[c] - img.pixel(x, y)[c]);
            return sum / (3.0 * img.height);
        };
        double inside = 0.0;
        for (int x = 0; x + 1 < img.width; ++x) inside += column_step(x) / (img.width - 1);
        const double seam = column_step(img.width - 1);
        INFO("preset " << int(p) << ": step across the border " << seam << ", inside " << inside);
        // A seam (geometry or texture cut at the border) would stand out from the typical step;
        // 2x leaves room for the natural variation of one column pair around the mean.
        CHECK(seam < 2.0 * inside);
    }
}

TEST_CASE("bad tracer and scene options are rejected as input errors", "[groundtruth]") {
    TraceOptions t;
    t.spp = 3;
    CHECK_THROWS_AS(validate(t), InputError);
    t.spp = 0;
    CHECK_THROWS_AS(validate(t), InputError);
    t.spp = 9;
    t.ambient = -1.f;
    CHECK_THROWS_AS(validate(t), InputError);
    SceneOptions o = small();
    o.thickness = 0.5f;
    CHECK_THROWS_AS(make_groundtruth_scene(GroundTruthPreset::Pebbles, o), InputError);  // unused
    o = small();
    o.scale = 8.f;
    o.thickness = 5.f;  // threads wider than half their spacing leave no gaps
    CHECK_THROWS_AS(make_groundtruth_scene(GroundTruthPreset::Weave, o), InputError);
    o = small();
    o.width = 0;
    CHECK_THROWS_AS(make_groundtruth_scene(GroundTruthPreset::Carpet, o), InputError);
    CHECK_FALSE(groundtruth_preset_from_name("velvet").has_value());
    CHECK(groundtruth_preset_from_name("weave") == GroundTruthPreset::Weave);
}
