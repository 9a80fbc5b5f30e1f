// Removing the layers a fit left transparent and black
// (fit/fitter/include/lvst/fit/empty_layers.hpp): which layers count as empty, that removing them
// changes no render by more than the bound the header derives, and that the result is still a valid
// material.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <lvst/fit/empty_layers.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/sampling.hpp>

#include "cli_support.hpp"
#include "test_fit_support.hpp"

using namespace lvst;
using fit::kEmptyLayerEpsilon;

namespace {

constexpr int kSize = 16;
constexpr float kEps = kEmptyLayerEpsilon;

int wrap(int v, int n) { return ((v % n) + n) % n; }

// Four layers at heights 3, 2, 1, 0: layers 0 and 2 textured blobs over gaps and the bottom a
// textured opaque layer (fit::test::known_material), layer 1 transparent (a = 1) and black.
// A material that does not tile gets extents growing with the height, as a fit's would.
Material stack_with_empty_layer(BrdfModel brdf, bool tileable) {
    const Material known = fit::test::known_material(kSize, {3.f, 1.f, 0.f}, brdf, 7);
    const std::vector<float> heights = {3.f, 2.f, 1.f, 0.f};
    std::vector<TexelRect> extents;
    for (float h : heights) {
        const int g = tileable ? 0 : static_cast<int>(2.f * h) + 1;
        extents.push_back({-g, -g, kSize + 2 * g, kSize + 2 * g});
    }
    Material m = Material::create(kSize, kSize, brdf, heights, tileable, extents);
    const int source_of[] = {0, -1, 1, 2};  // layer of `known` each layer copies (-1: empty)
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& layer = m.layers[n];
        const TexelRect& e = layer.extent;
        for (int y = e.y; y < e.y_end(); ++y)
            for (int x = e.x; x < e.x_end(); ++x) {
                TexelParams p;
                if (source_of[n] >= 0) {
                    const Layer& from = known.layers[source_of[n]];
                    p = texel_params(from, brdf, from.extent.index(wrap(x, kSize), wrap(y, kSize)));
                } else {
                    p = texel_params(layer, brdf, e.index(x, y));
                    p.a = 1.f;
                    p.kd = glm::vec3(0.f);
                    p.ks = glm::vec3(0.f);
                }
                set_texel_params(layer, brdf, e.index(x, y), p);
            }
    }
    REQUIRE(material_problem(m).empty());
    return m;
}

// Spoils layer n's texels within the emptiness criterion: a in [1 - eps, 1], Kd and Ks in
// [0, eps / 2] (so that max Kd + max Ks <= eps), Ld in [0, 1] (the fitter's range), all random.
void nearly_empty(Material& m, int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    Layer& layer = m.layers[n];
    for (std::size_t t = 0; t < layer.texel_count(); ++t) {
        TexelParams p = texel_params(layer, m.brdf, t);
        p.a = 1.f - kEps * u(rng);
        p.kd = glm::vec3(u(rng), u(rng), u(rng)) * (0.5f * kEps);
        p.ld = u(rng);
        if (m.brdf == BrdfModel::Lafortune) p.ks = glm::vec3(u(rng)) * (0.5f * kEps);
        set_texel_params(layer, m.brdf, t, p);
    }
}

std::vector<DirectionPair> test_pairs() {
    std::vector<DirectionPair> pairs;
    for (float vt : {0.f, 35.f, 60.f, 75.f})
        for (float vp : {0.f, 130.f})
            for (float lt : {10.f, 45.f, 70.f})
                for (float lp : {60.f, 250.f})
                    pairs.push_back(DirectionPair::from_degrees(lt, lp, vt, vp));
    return pairs;
}

}  // namespace

TEST_CASE(
    "a nearly transparent, nearly black layer is removed and no render changes by more "
    "than the stated bound",
    "[fit][empty_layers]") {
    struct Case {
        const char* name;
        BrdfModel brdf;
        bool tileable;
        Transmittance transmittance;
        float phase_weight, shadow_correlation;
    };
    const Case cases[] = {
        {"diffuse, discrete, capture window", BrdfModel::Diffuse, false, Transmittance::Discrete,
         0.f, 0.f},
        {"lafortune, slab, phase and correlated shadows, tile", BrdfModel::Lafortune, true,
         Transmittance::Slab, 0.3f, 1.5f},
    };
    for (const Case& c : cases) {
        DYNAMIC_SECTION(c.name) {
            Material before = stack_with_empty_layer(c.brdf, c.tileable);
            before.transmittance = c.transmittance;
            before.phase_weight = c.phase_weight;
            before.shadow_correlation = c.shadow_correlation;
            before.surface_height = 0.5f;
            nearly_empty(before, 1, 11);
            Material after = before;
            const fit::EmptyLayerRemoval r = fit::remove_empty_layers(after);

            // What was removed, and what is left: still valid, every other layer as it was.
            REQUIRE(r.removed == std::vector<int>{1});
            CHECK(r.heights == std::vector<float>{2.f});
            CHECK(r.layers_before == 4);
            REQUIRE(after.layer_count() == 3);
            CHECK(material_problem(after).empty());
            for (int n : {0, 2, 3}) {
                const Layer& kept = after.layers[n == 0 ? 0 : n - 1];
                CHECK(kept.height == before.layers[n].height);
                CHECK(kept.extent == before.layers[n].extent);
                CHECK(kept.planes == before.layers[n].planes);
            }
            CHECK(after.surface_height == before.surface_height);
            CHECK(mesh_surface_height(after) == mesh_surface_height(before));
            CHECK(after.transmittance == before.transmittance);
            CHECK(after.phase_weight == before.phase_weight);
            CHECK(after.shadow_correlation == before.shadow_correlation);
            CHECK(r.explanation.find("removed 1 empty layer (n = 2 of 4") == 0);

            // The stated bound is the header's: k eps (Li + max Ld + ambient) + 2 k eps Lo'
            // for discrete transmittance; with a slab the relative part grows to
            // 1 - (1 - eps)^(2 / cos 85 deg).
            CHECK(r.bound.light_share <= kEps);
            CHECK(r.bound.ld_share <= kEps);
            CHECK(r.bound.absolute == Approx(r.bound.light_share + r.bound.ld_share));
            const double s = c.transmittance == Transmittance::Discrete
                                 ? 1.0
                                 : 1.0 / std::cos(85.0 * 3.14159265358979 / 180.0);
            CHECK(r.bound.relative <= 1.0 - std::pow(1.0 - kEps, 2.0 * s) + 1e-12);

            // Every render: BTF samples (Li = 1, no ambient) and a display render (Li = 2 and
            // ambient 0.3), shadows on. Tolerance 2e-6 (1 + Lo'): float rounding of the
            // sums of up to 5 bilinear lookups per layer, each a few ulps of values <= ~4.
            EvalOptions sample_light;
            EvalOptions display;
            display.incident_radiance = 2.f;
            display.ambient = glm::vec3(0.3f);
            double largest_change = 0.0;
            for (const EvalOptions& o : {sample_light, display}) {
                const double absolute =
                    r.bound.light_share * (o.incident_radiance + o.ambient.x) + r.bound.ld_share;
                for (const DirectionPair& d : test_pairs()) {
                    ValidityMask valid_before, valid_after;
                    const RgbImage lo = render_rectified(before, d, o, {}, &valid_before);
                    const RgbImage lo_removed = render_rectified(after, d, o, {}, &valid_after);
                    for (std::size_t i = 0; i < lo.rgb.size(); ++i) {
                        const double change = std::fabs(double(lo.rgb[i]) - lo_removed.rgb[i]);
                        const double bound = absolute + r.bound.relative * lo_removed.rgb[i] +
                                             2e-6 * (1.0 + lo_removed.rgb[i]);
                        largest_change = std::max(largest_change, change);
                        if (change > bound) {
                            INFO("pixel " << i / 3 << " channel " << i % 3 << ": " << lo.rgb[i]
                                          << " against " << lo_removed.rgb[i]);
                            REQUIRE(change <= bound);
                        }
                    }
                    // Validity can only improve: the removed layer's lookups no longer count.
                    for (std::size_t p = 0; p < valid_before.size(); ++p)
                        if (valid_before[p]) REQUIRE(valid_after[p]);
                }
            }
            // The layer did contribute something: the bound is tested, not an identity.
            CHECK(largest_change > 1e-5);

            // `lvst info` accepts the result as written.
            const auto dir =
                test_cli::scratch_dir("empty_layers", before.tileable ? "tile" : "window");
            write_material(after, dir / "m.lvst");
            const Material back = read_material(dir / "m.lvst");
            CHECK(back.layer_count() == 3);
            const test_cli::Run info =
                test_cli::lvst_run("info " + test_cli::quoted(dir / "m.lvst"), dir / "info.log");
            INFO(info.output);
            CHECK(info.status == 0);
        }
    }
}

TEST_CASE("a layer with one texel slightly opaque or slightly reflecting is kept",
          "[fit][empty_layers]") {
    const BrdfModel brdf = GENERATE(BrdfModel::Diffuse, BrdfModel::Lafortune);
    Material m = stack_with_empty_layer(brdf, true);
    Layer& layer = m.layers[1];
    const std::size_t texel = 37;
    INFO(brdf_model_name(brdf));
    SECTION("exactly transparent and black: removed") {
        CHECK(fit::find_empty_layers(m) == std::vector<int>{1});
    }
    SECTION("a = 1 - eps and Kd = eps everywhere, the criterion's edge: removed") {
        for (float& a : layer.planes[static_cast<int>(Channel::A)]) a = 1.f - kEps;
        for (float& kd : layer.planes[static_cast<int>(Channel::KdR)]) kd = kEps;
        CHECK(fit::find_empty_layers(m) == std::vector<int>{1});
    }
    SECTION("one texel with a = 1 - 10 eps: kept") {
        layer.planes[static_cast<int>(Channel::A)][texel] = 1.f - 10.f * kEps;
        CHECK(fit::find_empty_layers(m).empty());
        CHECK(fit::measure_layer_emptiness(m, 1).min_attenuation == 1.f - 10.f * kEps);
    }
    SECTION("one texel with Kd.G = 2 eps: kept") {
        layer.planes[static_cast<int>(Channel::KdG)][texel] = 2.f * kEps;
        CHECK(fit::find_empty_layers(m).empty());
        CHECK(fit::measure_layer_emptiness(m, 1).reflectance == 2.f * kEps);
    }
    SECTION("one texel with a > 1: kept (it would amplify what lies below)") {
        layer.planes[static_cast<int>(Channel::A)][texel] = 1.f + 0.5f * kEps;
        CHECK(fit::find_empty_layers(m).empty());
    }
    SECTION("a different epsilon moves the edge") {
        layer.planes[static_cast<int>(Channel::KdG)][texel] = 2.f * kEps;
        fit::EmptyLayerOptions wide;
        wide.epsilon = 4.f * kEps;
        CHECK(fit::find_empty_layers(m, wide) == std::vector<int>{1});
    }
    if (brdf == BrdfModel::Lafortune) {
        SECTION("Ks = eps / 2 with a lobe that can reach 2^3 at one texel: kept") {
            // |C| <= 2 and k <= 3: the lobe is at most 8, so Ks * 8 = 4 eps.
            for (float& ks : layer.planes[static_cast<int>(Channel::KsB)]) ks = 0.5f * kEps;
            layer.planes[static_cast<int>(Channel::Cz)][texel] = 2.f;
            for (float& k : layer.planes[static_cast<int>(Channel::K)]) k = 3.f;
            const fit::LayerEmptiness e = fit::measure_layer_emptiness(m, 1);
            CHECK(e.reflectance == Approx(4.f * kEps));
            CHECK_FALSE(e.empty);
            // The same Ks with the fitter's lobes (|C| <= 1) peaks at Ks: removed.
            layer.planes[static_cast<int>(Channel::Cz)][texel] = 1.f;
            CHECK(fit::measure_layer_emptiness(m, 1).empty);
        }
        SECTION("Ks > 0 with a negative exponent (an unbounded lobe): kept") {
            layer.planes[static_cast<int>(Channel::KsR)][texel] = 1e-6f;
            layer.planes[static_cast<int>(Channel::K)][texel] = -1.f;
            CHECK(fit::find_empty_layers(m).empty());
        }
    }
}

TEST_CASE("the bottom layer is never removed", "[fit][empty_layers]") {
    // Every layer but the bottom transparent and black: only the bottom is left.
    Material m =
        Material::create(8, 8, BrdfModel::Diffuse, std::vector<float>{2.f, 1.f, 0.f}, false);
    for (Layer& layer : m.layers)
        for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB})
            std::fill(layer.planes[static_cast<int>(c)].begin(),
                      layer.planes[static_cast<int>(c)].end(), 0.f);
    const float surface = mesh_surface_height(m);
    Material all = m;
    const fit::EmptyLayerRemoval r = fit::remove_empty_layers(all);
    CHECK(r.removed == std::vector<int>{0, 1});
    REQUIRE(all.layer_count() == 1);
    CHECK(all.layers[0].height == 0.f);
    CHECK(material_problem(all).empty());
    CHECK(mesh_surface_height(all) == surface);
    CHECK(r.explanation.find("removed 2 empty layers (n = 1, 2 of 3") == 0);
    // A second pass finds nothing more: the bottom layer is black and alone.
    CHECK(fit::remove_empty_layers(all).removed.empty());
    CHECK(all.layer_count() == 1);

    // Even a bottom layer made transparent and black (an invalid material, a_N must be 0) is
    // not called empty.
    m.layers.back().planes[static_cast<int>(Channel::A)].assign(m.texel_count(), 1.f);
    const fit::LayerEmptiness bottom = fit::measure_layer_emptiness(m, 2);
    CHECK(bottom.bottom);
    CHECK_FALSE(bottom.empty);
    CHECK(fit::find_empty_layers(m) == std::vector<int>{0, 1});
}

TEST_CASE("empty-layer removal refuses a bad epsilon with one line", "[fit][empty_layers]") {
    Material m = stack_with_empty_layer(BrdfModel::Diffuse, true);
    fit::EmptyLayerOptions o;
    o.epsilon = 0.f;
    CHECK_THROWS_WITH(fit::remove_empty_layers(m, o), Catch::Contains("epsilon"));
    o.epsilon = std::nanf("");
    CHECK_THROWS_WITH(fit::find_empty_layers(m, o), Catch::Contains("epsilon"));
    CHECK(m.layer_count() == 4);
    CHECK_THROWS_AS(fit::measure_layer_emptiness(m, 4), std::out_of_range);
}

// `lvst fit` end to end on a model render of a material whose two upper layers are exactly
// transparent and black (27 x 27 directions, a short budget). The fit does not recover them
// exactly (measured: a >= 0.983 and reflectance 0.004-0.007 where the truth is 1 and 0; 59.4 dB
// against the data), so the default tolerance 1/1024 would remove nothing here, and a given
// --layers N keeps them anyway; a tolerance of 1/32 removes both (margins of 1.5% in a and 4x
// in reflectance), says so in one line, and writes a one-layer material that `lvst info` reads
// (45.5 dB against the data). About 3 s on 2 shared cores. The heights stay where they are
// given (--fixed-heights): an empty layer's height has no derivative to follow, and the
// refinement's steps, normalised per parameter, would carry it off by a tenth of a texel
// while its texels drift (one of the two layers then stays beyond 1/32).
TEST_CASE(
    "fit removes the layers it left empty when asked, says so, and keeps them by default "
    "for a given layer count",
    "[fit][cli][empty_layers][slow]") {
    using test_cli::lvst_run;
    using test_cli::quoted;
    const auto dir = test_cli::scratch_dir("empty_layers", "cli");
    Material truth = fit::test::known_material(16, {2.f, 1.f, 0.f}, BrdfModel::Diffuse, 2);
    for (int n : {0, 1}) {
        Layer& layer = truth.layers[n];
        for (std::size_t t = 0; t < layer.texel_count(); ++t) {
            TexelParams p = texel_params(layer, truth.brdf, t);
            p.a = 1.f;
            p.kd = glm::vec3(0.f);
            set_texel_params(layer, truth.brdf, t, p);
        }
    }
    write_material(truth, dir / "truth.lvst");
    REQUIRE(lvst_run("-q gen --from " + quoted(dir / "truth.lvst") + " --views 27 --lights 27 -o " +
                         quoted(dir / "btf"),
                     dir / "gen.log")
                .status == 0);
    const std::string fit =
        "fit " + quoted(dir / "btf") +
        " --layers 3 --heights 0:2 --sweeps 4 --max-samples 256 --threads 2 --fixed-heights -o ";

    const test_cli::Run kept = lvst_run(fit + quoted(dir / "kept.lvst"), dir / "kept.log");
    INFO(kept.output);
    REQUIRE(kept.status == 0);
    CHECK(kept.output.find("empty layer") == std::string::npos);
    CHECK(read_material(dir / "kept.lvst").layer_count() == 3);

    const test_cli::Run removed = lvst_run(
        fit + quoted(dir / "removed.lvst") + " --empty-layer-epsilon 0.03125", dir / "removed.log");
    INFO(removed.output);
    REQUIRE(removed.status == 0);
    CHECK(removed.output.find("removed 2 empty layers (n = 1, 2 of 3 from the top") !=
          std::string::npos);
    CHECK(removed.output.find("1 diffuse layer(s)") != std::string::npos);
    const Material m = read_material(dir / "removed.lvst");
    CHECK(m.layer_count() == 1);
    CHECK(material_problem(m).empty());
    CHECK(lvst_run("info " + quoted(dir / "removed.lvst"), dir / "info.log").status == 0);

    // Bad values: one line naming the option, before anything is loaded.
    const test_cli::Run zero =
        lvst_run(fit + quoted(dir / "x.lvst") + " --empty-layer-epsilon 0", dir / "zero.log");
    CHECK(zero.status != 0);
    CHECK(zero.output.find("--empty-layer-epsilon: expected a tolerance in (0, 0.5]") !=
          std::string::npos);
    const test_cli::Run both =
        lvst_run(fit + quoted(dir / "x.lvst") + " --empty-layer-epsilon 0.01 --keep-empty-layers",
                 dir / "both.log");
    CHECK(both.status != 0);
    CHECK(both.output.find("give one of the two") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir / "x.lvst"));
}
