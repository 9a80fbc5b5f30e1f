// Layers beyond the window: a capture that is not tileable is a window onto a larger sample,
// and its oblique views see each layer outside the window. The fitter must fit those texels, so
// that the border pixels of the images are as good as the centre (no clamped streaks).
#include <catch2/catch.hpp>

#include <cmath>

#include <lvst/fit/fitter.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "test_fit_support.hpp"

using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;

namespace {

constexpr int kWindow = 24;
constexpr int kTile = 48;

// A window of kWindow texels onto a tileable 2-layer material of kTile texels: its layers hold
// 12 texels beyond the window on every side (more than any ray of the test reaches), copied
// from the tile, so renders of the window see real texture wherever they look.
Material windowed_truth() {
    const Material tile = test::known_material(kTile, {3.f, 0.f}, BrdfModel::Diffuse, 5);
    const std::vector<float> heights{3.f, 0.f};
    const std::vector<TexelRect> extents(2, TexelRect{-12, -12, kWindow + 24, kWindow + 24});
    Material m = Material::create(kWindow, kWindow, BrdfModel::Diffuse, heights, false, extents);
    for (int n = 0; n < 2; ++n) {
        const TexelRect& e = m.layers[n].extent;
        for (int y = e.y; y < e.y_end(); ++y)
            for (int x = e.x; x < e.x_end(); ++x)
                for (auto c : {Channel::KdR, Channel::KdG, Channel::KdB, Channel::A, Channel::Ld,
                               Channel::Nx, Channel::Ny})
                    m.layers[n].plane(c)[e.index(x, y)] =
                        tile.layers[n].plane(c)[static_cast<std::size_t>(wrap_index(y + 12, kTile)) * kTile +
                                                static_cast<std::size_t>(wrap_index(x + 12, kTile))];
    }
    return m;
}

// Mean squared linear error over the border band (the outer `band` pixels) and over the rest.
struct BandError {
    double border = 0.0, centre = 0.0;
};

BandError band_error(const Material& fitted, const SampleSource& source,
                     const std::vector<std::size_t>& subset, int band) {
    BandError e;
    std::size_t nb = 0, nc = 0;
    std::vector<float> measured(source.width * static_cast<std::size_t>(source.height) * 3);
    for (std::size_t k : subset) {
        source.decode(k, measured);
        const RgbImage r =
            render_rectified(fitted, source.directions[k], EvalOptions{}, lvst::parallel_over(2));
        for (int y = 0; y < source.height; ++y)
            for (int x = 0; x < source.width; ++x) {
                const bool border = x < band || y < band || x >= source.width - band ||
                                    y >= source.height - band;
                const std::size_t i = (static_cast<std::size_t>(y) * source.width + x) * 3;
                for (int c = 0; c < 3; ++c) {
                    const double d = double(r.rgb[i + c]) - double(measured[i + c]);
                    (border ? e.border : e.centre) += d * d;
                    ++(border ? nb : nc);
                }
            }
    }
    e.border /= double(nb);
    e.centre /= double(nc);
    return e;
}

}  // namespace

TEST_CASE("a window's layers hold what the training rays meet beyond it", "[fit][extents]") {
    const std::vector<DirectionPair> dirs{DirectionPair::from_degrees(0, 0, 45, 0),
                                          DirectionPair::from_degrees(30, 90, 45, 180),
                                          DirectionPair::from_degrees(60, 270, 0, 0)};
    const std::vector<float> heights{2.f, 0.5f};
    const std::vector<TexelRect> e = layer_extents(10, 8, dirs, heights, 85.f);
    REQUIRE(e.size() == 2);
    // Top layer: view lookups 2 tan 45 = 2 texels to +x and -x; light lookups of the layer
    // below, 0.5 t(wo) + 1.5 t(wi): 1.5 tan 60 = 2.6 towards -y (phi 270), so 3 rows above.
    CHECK(e[0].x == -2);
    CHECK(e[0].x_end() == 12);
    CHECK(e[0].y == -3);
    CHECK(e[0].y_end() == 8 + 1);  // 1.5 tan 30 = 0.87 towards +y (phi 90) for the light
    // Bottom layer: views only, 0.5 texel each way.
    CHECK(e[1].x == -1);
    CHECK(e[1].x_end() == 11);
    CHECK(e[1].y == 0);
    CHECK(e[1].y_end() == 8);
}

TEST_CASE("a non-tileable fit reproduces the image borders as well as the centre",
          "[fit][extents]") {
    const Material truth = windowed_truth();
    // Views up to 60 degrees: the top layer (h 3) is met up to 3 tan 60 = 5.2 texels outside
    // the window, so border pixels of oblique views depend on texels beyond it.
    std::vector<DirectionPair> pairs;
    for (const DirectionPair& d : test::ubo_pairs(3, 2))
        if (d.wo.z >= std::cos(60.5f * kDegToRad)) pairs.push_back(d);
    const SampleSource source = test::render_source(truth, pairs);
    REQUIRE_FALSE(source.tileable);
    const SampleSplit split = split_samples(source.size(), 0.1, 3);

    FitOptions options;
    // The truth is the paper's model, read with independent shadow lookups: the fitted reading
    // can take a correlation length from its first, unshadowed sweep there and fit the centre
    // at twice this MSE (docs/fitting.md, The fitted reading against the paper's layers).
    options.use_paper_reading();
    options.threads = 2;
    options.heights = {3.f, 0.f};
    const FitResult extended = fit_material(source, split.train, options);
    CHECK(extended.material.extends_beyond_window());
    CHECK(extended.material.layers[0].extent.x <= -5);

    options.extend_beyond_window = false;
    const FitResult window_only = fit_material(source, split.train, options);
    CHECK_FALSE(window_only.material.extends_beyond_window());

    // A 6-pixel band holds every pixel whose top-layer lookup can leave the window.
    const BandError ext = band_error(extended.material, source, split.holdout, 6);
    const BandError win = band_error(window_only.material, source, split.holdout, 6);
    INFO("extended: border MSE " << ext.border << ", centre " << ext.centre);
    INFO("window only: border MSE " << win.border << ", centre " << win.centre);
    // On model data the extended fit is close everywhere, but texels beyond the window are met
    // by fewer samples than the centre's (only views oblique enough towards them), so their
    // estimates are noisier: the sweeps alone measured 3.7-4.5x the centre's MSE (centre ~38
    // dB linear); with the joint refinement both are far lower (border 4.5e-6, centre 3.8e-7,
    // 53 and 64 dB linear) and the ratio grows as the centre nears exact. So: within 6x the
    // centre's, or below 1e-5 (50 dB linear). The window-only fit clamps every lookup that
    // leaves the window: measured 4.1-5.4x worse at the border than the extended fit.
    CHECK(ext.border <= 6.0 * ext.centre + 1e-5);
    CHECK(win.border >= 3.0 * ext.border);
}
