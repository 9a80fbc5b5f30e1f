// Behaviour of the patch-based synthesizer: map validity, shared map across layers, exemplar
// borders, determinism, toroidal output, seam quality on every parameter plane and in renders.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <set>

#include <lvst/io/parallel.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/synth/coord_map.hpp>
#include <lvst/synth/quality.hpp>
#include <lvst/synth/synthesize.hpp>

#include "synth/procedural_exemplar.hpp"
#include "synth/seam_measure.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::synth;
using lvst::synth::testing::ExemplarSpec;
using lvst::synth::testing::make_exemplar;
using lvst::synth::testing::mean_squared_gradient;
using lvst::synth::testing::seam_gradients;
using lvst::synth::testing::SeamGradients;

namespace {

SynthResult run(const Material& ex, int w, int h, bool tileable, std::uint64_t seed, int patch = 16,
                int overlap = 4, int threads = 2) {
    SynthOptions o;
    o.width = w;
    o.height = h;
    o.tileable = tileable;
    o.seed = seed;
    o.patch = patch;
    o.overlap = overlap;
    o.threads = threads;
    NullProgress quiet;
    return synthesize(ex, o, quiet);
}

fs::path tmp_dir(const char* name) {
    const fs::path d = fs::path(LVST_TEST_TMP) / name;
    fs::create_directories(d);
    return d;
}

}  // namespace

TEST_CASE("every output texel maps to a valid exemplar texel and all layers share the map",
          "[synth]") {
    const Material ex = make_exemplar({32, 32, 3, false, BrdfModel::Lafortune, 11});
    // Non-square, larger than the exemplar, and not a multiple of the patch step.
    const SynthResult r = run(ex, 83, 57, false, 5);
    REQUIRE(r.map.width == 83);
    REQUIRE(r.map.height == 57);
    REQUIRE(is_valid(r.map));
    REQUIRE(r.material.width == 83);
    REQUIRE(r.material.height == 57);
    REQUIRE(r.material.layer_count() == ex.layer_count());
    REQUIRE(r.material.brdf == ex.brdf);
    REQUIRE_NOTHROW(validate(r.material, "synthesized"));
    std::size_t mismatches = 0;
    for (int l = 0; l < ex.layer_count(); ++l) {
        CHECK(r.material.layers[l].height == ex.layers[l].height);
        for (int c = 0; c < ex.channels(); ++c) {
            const auto out = r.material.layers[l].plane(static_cast<Channel>(c));
            const auto in = ex.layers[l].plane(static_cast<Channel>(c));
            for (std::size_t t = 0; t < r.map.texel_count(); ++t)
                mismatches += out[t] != in[r.map.source(t)];
        }
    }
    // Exact: the gather copies values, it never interpolates.
    CHECK(mismatches == 0);
    // The output uses many exemplar places, not one copy.
    std::set<std::pair<int, int>> sources;
    for (std::size_t t = 0; t < r.map.texel_count(); ++t) sources.insert({r.map.x[t], r.map.y[t]});
    CHECK(sources.size() > 32 * 32 / 2);
}

TEST_CASE("patches straddle the exemplar border only when the exemplar tiles", "[synth]") {
    // A patch that straddles the border copies exemplar column W-1 next to column 0.
    auto straddles = [](const CoordMap& m) {
        std::size_t n = 0;
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x + 1 < m.width; ++x) {
                const std::size_t a = m.index(x, y), b = m.index(x + 1, y);
                n += m.x[a] == m.exemplar_width - 1 && m.x[b] == 0 && m.y[a] == m.y[b];
            }
        for (int y = 0; y + 1 < m.height; ++y)
            for (int x = 0; x < m.width; ++x) {
                const std::size_t a = m.index(x, y), b = m.index(x, y + 1);
                n += m.y[a] == m.exemplar_height - 1 && m.y[b] == 0 && m.x[a] == m.x[b];
            }
        return n;
    };
    const Material plain = make_exemplar({32, 32, 3, false, BrdfModel::Diffuse, 3});
    const Material tiling = make_exemplar({32, 32, 3, true, BrdfModel::Diffuse, 3});
    CHECK(straddles(run(plain, 96, 96, true, 2).map) == 0);
    // The contrast shows the measure detects straddling: most candidate positions of a tiling
    // exemplar straddle its border.
    CHECK(straddles(run(tiling, 96, 96, true, 2).map) > 0);
}

TEST_CASE("synthesis is deterministic for a seed and independent of the thread count",
          "[synth]") {
    const Material ex = make_exemplar({32, 32, 3, true, BrdfModel::Diffuse, 4});
    const SynthResult a = run(ex, 70, 45, true, 9, 16, 4, 1);
    const SynthResult b = run(ex, 70, 45, true, 9, 16, 4, 2);
    const SynthResult c = run(ex, 70, 45, true, 9, 16, 4, 2);
    CHECK(a.map.x == b.map.x);
    CHECK(a.map.y == b.map.y);
    CHECK(b.map.x == c.map.x);
    CHECK(b.map.y == c.map.y);
    const SynthResult d = run(ex, 70, 45, true, 10, 16, 4, 2);
    CHECK((d.map.x != a.map.x || d.map.y != a.map.y));
}

TEST_CASE("tileable output: wrap seams match interior seams, interior seams match the exemplar",
          "[synth]") {
    const Material ex = make_exemplar({48, 48, 3, false, BrdfModel::Lafortune, 21});
    const SynthResult r = run(ex, 120, 104, true, 1, 16, 4);
    REQUIRE(r.material.tileable);
    REQUIRE(r.stats.grid.x.size() > 3);
    REQUIRE(r.stats.grid.y.size() > 3);
    // The acceptance figures, per parameter plane: wrap seam <= 1.25 x interior seams,
    // interior seams <= 1.5 x the exemplar's own mean squared gradient. Pooled over 8 outputs
    // (seeds 1..8), because one output has a single wrap band per axis and what lies in that
    // band varies (see pooled_plane_seams). Measured here: worst wrap / interior 1.12, worst
    // interior / exemplar 1.37 (32 non-constant planes). Over exemplar seeds 21..28
    // (`lvst_bench_synth --seam-survey --seed S`, S = 1, 11, 21, 31) the thresholds hold on
    // all planes but those of exemplar 24 listed in docs/synthesis.md (up to 1.42 and 1.54).
    SynthOptions o;
    o.width = 120;
    o.height = 104;
    o.patch = 16;
    o.overlap = 4;
    o.seed = 1;
    o.threads = 2;
    const auto planes = lvst::synth::testing::pooled_plane_seams(ex, o, 8);
    int varying = 0;
    for (const auto& p : planes) {
        INFO("layer " << p.layer << " channel " << channel_name(p.channel) << ": wrap " << p.wrap
                      << ", interior " << p.interior << ", exemplar " << p.exemplar);
        if (p.exemplar > 0.0) {
            ++varying;
            CHECK(p.wrap <= 1.25 * p.interior);
            CHECK(p.interior <= 1.5 * p.exemplar);
        } else {
            // Constant planes (bottom-layer a, lobe C): every output value is an exemplar value.
            CHECK(p.wrap == 0.0);
            CHECK(p.interior == 0.0);
        }
    }
    REQUIRE(varying > 2 * kChannelCount);
}

TEST_CASE("non-tileable output fails the wrap-seam measure, so the measure detects seams",
          "[synth]") {
    const Material ex = make_exemplar({48, 48, 3, false, BrdfModel::Diffuse, 21});
    const SynthResult r = run(ex, 120, 104, false, 1, 16, 4);
    // Summed over all planes: a plain output's opposite edges are unrelated texels.
    double wrap = 0.0, interior = 0.0;
    for (int l = 0; l < ex.layer_count(); ++l)
        for (int c = 0; c < ex.channels(); ++c) {
            const SeamGradients g = seam_gradients(r.stats.grid, r.map.width, r.map.height,
                                                   r.material.layers[l].planes[c].data(), 1, 1);
            wrap += g.wrap;
            interior += g.interior;
        }
    CHECK(wrap > 1.25 * interior);
}

TEST_CASE("a 2x2 tiling of a tileable output renders without a seam", "[synth]") {
    const Material ex = make_exemplar({48, 48, 3, false, BrdfModel::Lafortune, 33});
    const SynthResult r = run(ex, 64, 56, true, 4, 16, 4);
    // The 2x2 tiling as a map of its own, gathered from the exemplar like any output.
    CoordMap tiled = r.map;
    tiled.width = 2 * r.map.width;
    tiled.height = 2 * r.map.height;
    tiled.x.resize(tiled.texel_count());
    tiled.y.resize(tiled.texel_count());
    for (int y = 0; y < tiled.height; ++y)
        for (int x = 0; x < tiled.width; ++x) {
            const std::size_t s = r.map.index(x % r.map.width, y % r.map.height);
            tiled.x[tiled.index(x, y)] = r.map.x[s];
            tiled.y[tiled.index(x, y)] = r.map.y[s];
        }
    const Material big = apply_coord_map(ex, tiled, true);
    const DirectionPair dirs[] = {DirectionPair::from_degrees(0, 0, 0, 0),
                                  DirectionPair::from_degrees(45, 30, 20, 200),
                                  DirectionPair::from_degrees(60, 150, 40, 80),
                                  DirectionPair::from_degrees(30, 270, 55, 315)};
    for (const auto& d : dirs) {
        const RgbImage img = render_rectified(big, d, {}, lvst::parallel_over(2));
        // The seams of the tiling are the wrap seams of the output; the patch grid repeats in
        // every copy, so the interior seams are its bands in all four.
        // Band 0 of the measure is the tiling's seam in the middle of the image (the output's
        // wrap seam); the outer edge, the same seam again, is left out.
        PatchGrid g2 = r.stats.grid;
        g2.x = {r.map.width};
        g2.y = {r.map.height};
        for (std::size_t j = 1; j < r.stats.grid.x.size(); ++j) {
            g2.x.push_back(r.stats.grid.x[j]);
            g2.x.push_back(r.stats.grid.x[j] + r.map.width);
        }
        for (std::size_t i = 1; i < r.stats.grid.y.size(); ++i) {
            g2.y.push_back(r.stats.grid.y[i]);
            g2.y.push_back(r.stats.grid.y[i] + r.map.height);
        }
        const SeamGradients sg = seam_gradients(g2, img.width, img.height, img.rgb.data(), 3, 3);
        const double tile_seam = sg.wrap, interior = sg.interior;
        INFO("rendered tile seam " << tile_seam << " interior seams " << interior);
        // The same acceptance ratio as for the parameter planes.
        CHECK(tile_seam <= 1.25 * interior);
    }
}

TEST_CASE("FLANN candidate search finds nearly the exact best overlap", "[synth]") {
    const Material ex = make_exemplar({48, 48, 3, true, BrdfModel::Diffuse, 8});
    SynthOptions o;
    o.width = 128;
    o.height = 128;
    o.patch = 16;
    o.overlap = 4;
    o.measure_recall = true;
    o.threads = 2;
    NullProgress quiet;
    SynthStats st;
    synthesize_map(ex, o, quiet, &st);
    REQUIRE(st.recall_queries > 50);
    const double recall = double(st.recall_hits) / st.recall_queries;
    INFO("recall " << recall << " error ratio " << st.recall_error_ratio);
    // The k-d tree searches PCA-reduced cell means, so the exact best can be missed; what must
    // hold is that FLANN usually finds it and otherwise something almost as good.
    CHECK(recall >= 0.7);
    CHECK(st.recall_error_ratio <= 1.05);
}

TEST_CASE("synthesis has lower patch energy than random patches", "[synth]") {
    const Material ex = make_exemplar({32, 32, 3, false, BrdfModel::Diffuse, 12});
    const SynthResult r = run(ex, 96, 96, false, 3, 16, 4);
    // Baseline: the same patch grid filled with randomly chosen patches, no search, no cut.
    CoordMap random = r.map;
    std::mt19937 rng(5);
    for (int py = 0; py < 96; py += 12)
        for (int px = 0; px < 96; px += 12) {
            const int u = int(rng() % (32 - 12 + 1)), v = int(rng() % (32 - 12 + 1));
            for (int y = py; y < std::min(96, py + 12); ++y)
                for (int x = px; x < std::min(96, px + 12); ++x) {
                    random.x[random.index(x, y)] = u + x - px;
                    random.y[random.index(x, y)] = v + y - py;
                }
        }
    const Material rnd = apply_coord_map(ex, random, false);
    const double e_self = patch_energy(ex, ex);
    const PatchEnergy e_synth = patch_energy_summary(ex, r.material);
    const PatchEnergy e_random = patch_energy_summary(ex, rnd);
    INFO("energy: exemplar " << e_self << "; synthesized mean " << e_synth.mean << " p90 "
                             << e_synth.p90 << "; random mean " << e_random.mean << " p90 "
                             << e_random.p90);
    CHECK(e_self == Approx(0.0).margin(1e-6));  // every neighbourhood is its own nearest
    // Both the typical and the harsh neighbourhoods: the search must make seams milder, not
    // merely fewer. 0.9: a clear margin over noise of the 4096-neighbourhood sample.
    CHECK(e_synth.mean < 0.9 * e_random.mean);
    CHECK(e_synth.p90 < 0.9 * e_random.p90);
}

TEST_CASE("coordinate map round-trips through its file and bad files are rejected", "[synth]") {
    const Material ex = make_exemplar({32, 32, 2, false, BrdfModel::Diffuse, 2});
    const SynthResult r = run(ex, 40, 24, true, 1);
    const fs::path dir = tmp_dir("coord_map");
    write_coord_map(r.map, dir / "map.exr");
    const CoordMap back = read_coord_map(dir / "map.exr");
    CHECK(back.width == 40);
    CHECK(back.height == 24);
    CHECK(back.exemplar_width == 32);
    CHECK(back.x == r.map.x);
    CHECK(back.y == r.map.y);
    CHECK_THROWS_AS(read_coord_map(dir / "missing.exr"), InputError);
    {
        std::FILE* f = std::fopen((dir / "garbage.exr").string().c_str(), "wb");
        REQUIRE(f);
        std::fputs("not an image", f);
        std::fclose(f);
    }
    CHECK_THROWS_AS(read_coord_map(dir / "garbage.exr"), InputError);
    CoordMap wrong = r.map;
    wrong.exemplar_width = 16;
    CHECK_THROWS_AS(apply_coord_map(ex, wrong, false), InputError);
}

TEST_CASE("options that do not fit the exemplar are rejected", "[synth]") {
    const Material ex = make_exemplar({16, 16, 2, false, BrdfModel::Diffuse, 2});
    NullProgress quiet;
    SynthOptions o;
    o.width = o.height = 32;
    o.patch = 20;  // larger than the exemplar
    CHECK_THROWS_AS(synthesize(ex, o, quiet), InputError);
    o.patch = 8;
    o.overlap = 4;  // not less than half the patch
    CHECK_THROWS_AS(synthesize(ex, o, quiet), InputError);
    o.overlap = 2;
    o.width = 0;
    CHECK_THROWS_AS(synthesize(ex, o, quiet), InputError);
    o.width = 32;
    CHECK_NOTHROW(synthesize(ex, o, quiet));
    // Outputs smaller than a patch are fine too.
    o.width = 5;
    o.height = 3;
    CHECK(is_valid(synthesize(ex, o, quiet).map));
}

TEST_CASE("synthesis keeps the exemplar's model readings and where a mesh carries it",
          "[synth]") {
    // A fit with a ground layer stores the mesh surface above its bottom layer; a synthesized
    // material without it would put the mesh on the ground and raise the relief above it.
    Material ex = make_exemplar({32, 32, 3, true, BrdfModel::Diffuse, 4});
    ex.surface_height = 0.75f;
    ex.phase_weight = 0.4f;
    ex.shadow_correlation = 3.f;
    const SynthResult r = run(ex, 48, 40, true, 9);
    REQUIRE(r.material.surface_height.has_value());
    CHECK(*r.material.surface_height == 0.75f);
    CHECK(mesh_surface_height(r.material) == 0.75f);
    CHECK(r.material.phase_weight == 0.4f);
    CHECK(r.material.shadow_correlation == 3.f);
}
