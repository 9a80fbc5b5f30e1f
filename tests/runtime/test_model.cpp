// Properties of THE model evaluation (docs/model.md, Parallax to Rendering).
#include <catch2/catch.hpp>

#include <cmath>

#include <lvst/io/parallel.hpp>
#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/sampling.hpp>

using namespace lvst;

namespace {

// A deterministic texture with structure in both axes, values in (0.1, 0.9).
float pattern(int x, int y, int c) {
    return 0.5f + 0.4f * std::sin(0.9f * x + 1.7f * c) * std::cos(0.6f * y - 0.4f * c);
}

Material textured(int w, int h, std::vector<float> heights, bool tileable,
                  BrdfModel brdf = BrdfModel::Diffuse) {
    Material m = Material::create(w, h, brdf, heights, tileable);
    for (auto& layer : m.layers)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const std::size_t t = static_cast<std::size_t>(y) * w + x;
                layer.plane(Channel::KdR)[t] = pattern(x, y, 0);
                layer.plane(Channel::KdG)[t] = pattern(x, y, 1);
                layer.plane(Channel::KdB)[t] = pattern(x, y, 2);
            }
    return m;
}

}  // namespace

TEST_CASE("one opaque diffuse layer evaluates to Kd * cos exactly", "[model]") {
    Material m = textured(8, 8, {0.f}, false);
    for (float theta : {0.f, 30.f, 60.f, 80.f}) {
        const auto dirs = DirectionPair::from_degrees(theta, 40.f, 45.f, 200.f);
        ValidityMask valid;
        const RgbImage img = render_rectified(m, dirs, {}, {}, &valid);
        const float cos_i = dirs.wi.z;
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x)
                for (int c = 0; c < 3; ++c)
                    // Exact up to float rounding of one multiply (layer at height 0: no parallax).
                    REQUIRE(img.pixel(x, y)[c] == Approx(pattern(x, y, c) * cos_i).epsilon(1e-6));
        for (auto v : valid) REQUIRE(v == 1);
    }
}

TEST_CASE("a light below the horizon of the normal reflects nothing", "[model]") {
    Material m = textured(4, 4, {0.f}, true);
    const auto dirs = DirectionPair::from_degrees(95.f, 0.f, 0.f, 0.f);
    const RgbImage img = render_rectified(m, dirs, {});
    for (float v : img.rgb) REQUIRE(v == 0.f);
}

TEST_CASE("a fully transparent top layer passes the layer below through unchanged", "[model]") {
    Material two = textured(16, 16, {2.f, -1.f}, true);
    auto kd_top = two.layers[0].plane(Channel::KdR);
    std::fill(kd_top.begin(), kd_top.end(), 0.f);  // transparent and black: contributes nothing
    auto g_top = two.layers[0].plane(Channel::KdG);
    std::fill(g_top.begin(), g_top.end(), 0.f);
    auto b_top = two.layers[0].plane(Channel::KdB);
    std::fill(b_top.begin(), b_top.end(), 0.f);
    Material one = textured(16, 16, {-1.f}, true);
    for (auto [lt, vt] : {std::pair{0.f, 0.f}, {30.f, 45.f}, {60.f, 75.f}}) {
        const auto dirs = DirectionPair::from_degrees(lt, 10.f, vt, 130.f);
        const RgbImage a = render_rectified(two, dirs, {});
        const RgbImage b = render_rectified(one, dirs, {});
        // The transparent layer multiplies by exactly 1 (shadows too): bit-identical.
        std::size_t differing = 0;
        for (std::size_t i = 0; i < a.rgb.size(); ++i) differing += !(a.rgb[i] == b.rgb[i]);
        CAPTURE(lt, vt);
        REQUIRE(differing == 0);
    }
}

TEST_CASE("the parallax of a layer at height h is h * tan(theta) texels", "[model]") {
    // A single bright texel on an opaque layer at height h; find where it lands.
    const int size = 64;
    for (float h : {2.f, -3.f}) {
        for (float theta : {15.f, 45.f, 60.f}) {
            Material m = Material::create(size, size, BrdfModel::Diffuse, std::vector<float>{h}, true);
            for (int c = 0; c < 3; ++c) {
                auto& kd = m.layers[0].planes[c];
                std::fill(kd.begin(), kd.end(), 0.f);
                m.layers[0].planes[c][32 * size + 32] = 1.f;
            }
            const auto dirs = DirectionPair::from_degrees(0.f, 0.f, theta, 0.f);  // view along +X
            const RgbImage img = render_rectified(m, dirs, {});
            // Centroid of the (bilinearly spread) spot in the rectified image.
            double sx = 0, sw = 0;
            for (int y = 0; y < size; ++y)
                for (int x = 0; x < size; ++x) {
                    const double v = img.pixel(x, y)[0];
                    sx += v * x;
                    sw += v;
                }
            const double expected_shift = h * std::tan(theta * kDegToRad);
            // Tolerance: float rounding of the centroid only (the spot lies well inside the image).
            REQUIRE(32.0 - sx / sw == Approx(expected_shift).margin(1e-3));
        }
    }
}

TEST_CASE("an opaque upper layer hides the one below and shadows it", "[model]") {
    Material m = textured(16, 16, {1.f, 0.f}, true);
    auto a = m.layers[0].plane(Channel::A);
    // Left half of the top layer opaque, right half transparent and black (a transparent texel
    // still reflects its Kd in this model: Lo_n = Ll_n + a_n Lo_n+1).
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            a[y * 16 + x] = x < 8 ? 0.f : 1.f;
            if (x >= 8)
                for (int c = 0; c < 3; ++c) m.layers[0].planes[c][y * 16 + x] = 0.f;
        }
    // Seen from straight above with light from straight above: pixel x = 12 shows layer 2 lit,
    // x = 3 shows layer 1.
    const auto top = DirectionPair::from_degrees(0.f, 0.f, 0.f, 0.f);
    RgbImage img = render_rectified(m, top, {});
    REQUIRE(img.pixel(3, 5)[0] == Approx(pattern(3, 5, 0)));
    REQUIRE(img.pixel(12, 5)[0] == Approx(pattern(12, 5, 0)));
    // Light from 45 degrees toward -X: the bottom point x = 12 receives light through the top
    // layer at x = 11 (transparent), x = 8 through x = 7 (opaque): shadowed.
    const auto slanted = DirectionPair::from_degrees(45.f, 180.f, 0.f, 0.f);
    EvalOptions shadows_on;
    EvalOptions shadows_off;
    shadows_off.shadows = false;
    img = render_rectified(m, slanted, shadows_on);
    const float cos45 = std::cos(45.f * kDegToRad);
    REQUIRE(img.pixel(12, 5)[0] == Approx(pattern(12, 5, 0) * cos45));
    REQUIRE(img.pixel(8, 5)[0] == Approx(0.f).margin(1e-6));
    img = render_rectified(m, slanted, shadows_off);
    REQUIRE(img.pixel(8, 5)[0] == Approx(pattern(8, 5, 0) * cos45));
}

TEST_CASE("non-tileable materials mark footprints leaving the image invalid", "[model]") {
    Material m = textured(16, 16, {2.f, 0.f}, false);
    const auto dirs = DirectionPair::from_degrees(0.f, 0.f, 45.f, 0.f);  // top layer shifts by +2
    ValidityMask valid;
    render_rectified(m, dirs, {}, {}, &valid);
    REQUIRE(valid[5 * 16 + 13] == 1);
    REQUIRE(valid[5 * 16 + 14] == 0);  // needs top-layer texel 16
    Material wrapped = m;
    wrapped.tileable = true;
    render_rectified(wrapped, dirs, {}, {}, &valid);
    for (auto v : valid) REQUIRE(v == 1);
}

TEST_CASE("the Lafortune lobe peaks in the mirror direction of a tilted normal", "[model][brdf]") {
    TexelParams p;
    p.kd = glm::vec3(0.f);
    p.ks = glm::vec3(1.f);
    p.cx = p.cy = -1.f;
    p.cz = 1.f;
    p.k = 20.f;
    p.nx = std::sin(20.f * kDegToRad);  // normal tilted 20 degrees toward +X
    const glm::vec3 n = p.normal();
    const glm::vec3 wi = direction_from_degrees(30.f, 180.f);
    const glm::vec3 mirror = 2.f * glm::dot(n, wi) * n - wi;
    const float at_mirror = evaluate_brdf(BrdfModel::Lafortune, p, n, wi, mirror).r;
    // A mirror direction gives base = 1 exactly (unit vectors), so the lobe is 1.
    REQUIRE(at_mirror == Approx(1.f).epsilon(1e-5));
    for (float dt : {-10.f, 10.f}) {
        const glm::vec3 off = direction_from_degrees(30.f + 20.f * 2 - 30.f + dt, 0.f);
        REQUIRE(evaluate_brdf(BrdfModel::Lafortune, p, n, wi, off).r < at_mirror);
    }
}

TEST_CASE("the lobe power never produces NaN or infinities", "[model][brdf]") {
    for (float base : {-1.f, 0.f, 1e-30f, 1e-12f, 0.5f, 1.f})
        for (float k : {0.f, 1.f, 100.f, 1000.f}) {
            const float v = lafortune_lobe_power(base, k);
            REQUIRE(std::isfinite(v));
            REQUIRE(v >= 0.f);
        }
}

TEST_CASE("the normal frame maps the normal to +Z and keeps lengths", "[model][brdf]") {
    for (float t : {0.f, 10.f, 45.f, 80.f})
        for (float ph : {0.f, 100.f, 250.f}) {
            const glm::vec3 n = direction_from_degrees(t, ph);
            const glm::vec3 nz = to_normal_frame(n, n);
            REQUIRE(nz.z == Approx(1.f).epsilon(1e-6));
            const glm::vec3 w = direction_from_degrees(33.f, 71.f);
            const glm::vec3 wl = to_normal_frame(n, w);
            REQUIRE(glm::dot(wl, wl) == Approx(1.f).epsilon(1e-5));
        }
}

TEST_CASE("render results do not depend on the thread count", "[model]") {
    Material m = textured(32, 24, {1.5f, 0.5f, -1.f}, false, BrdfModel::Lafortune);
    for (auto& layer : m.layers) {
        auto a = layer.plane(Channel::A);
        for (std::size_t i = 0; i < a.size(); ++i) a[i] = 0.5f + 0.5f * std::sin(0.37f * i);
        auto ks = layer.plane(Channel::KsG);
        std::fill(ks.begin(), ks.end(), 0.3f);
    }
    auto bottom = m.layers.back().plane(Channel::A);
    std::fill(bottom.begin(), bottom.end(), 0.f);
    const auto dirs = DirectionPair::from_degrees(50.f, 20.f, 60.f, 300.f);
    ValidityMask v1, v2;
    const RgbImage a = render_rectified(m, dirs, {}, {}, &v1);
    const RgbImage b = render_rectified(m, dirs, {}, lvst::parallel_over(2), &v2);
    REQUIRE(a.rgb == b.rgb);
    REQUIRE(v1 == v2);
}

TEST_CASE("bilinear footprints put texel centres at integer positions", "[sampling]") {
    const auto f = bilinear_footprint(4, 4, false, {1.f, 2.f});
    REQUIRE(f.fx == 0.f);
    REQUIRE(f.fy == 0.f);
    REQUIRE(f.i00 == 2u * 4u + 1u);
    const auto half = bilinear_footprint(4, 4, true, {3.5f, 0.f});
    REQUIRE(half.i00 == 3u);
    REQUIRE(half.i10 == 0u);  // wraps
    REQUIRE(half.fx == Approx(0.5f));
    REQUIRE(!bilinear_footprint(4, 4, false, {3.5f, 0.f}).valid);
}

// ---- The discrete, independent reading is the model as it was before the slab and the
// correlated shadows existed: the evaluation below is the previous evaluate_ray verbatim
// (radiance and validity), and every render of the default reading must equal it bit for bit.
namespace {

RayResult discrete_reference(const Material& m, const RayGeometry& g, const EvalOptions& options,
                             glm::vec2 p) {
    RayResult result;
    const bool wrap = m.tileable;
    float transmittance = 1.f;
    for (int n = 0; n < m.layer_count(); ++n) {
        const Layer& layer = m.layers[n];
        const glm::vec2 q = p + layer.height * g.view_shift;
        const BilinearFootprint f = bilinear_footprint(layer.extent, wrap, q);
        bool valid = f.valid;
        const TexelParams params = sample_layer(layer, m.brdf, f);
        float light = options.incident_radiance;
        if (options.shadows) {
            for (int above = 0; above < n; ++above) {
                const Layer& occluder = m.layers[above];
                const glm::vec2 s = q + (occluder.height - layer.height) * g.light_shift;
                const BilinearFootprint fs = bilinear_footprint(occluder.extent, wrap, s);
                valid = valid && fs.valid;
                light *= sample_plane(occluder.planes[static_cast<int>(Channel::A)].data(), fs);
                if (light <= 0.f && wrap) break;
            }
        }
        const glm::vec3 reflected = layer_radiance(m.brdf, params, g.dirs.wi, g.dirs.wo, light);
        result.radiance += reflected * transmittance;
        if (transmittance > 0.f) result.valid = result.valid && valid;
        transmittance *= params.a;
        if (transmittance <= 0.f) break;
    }
    return result;
}

// Partly transparent upper layers with structure, so that shadows and compositing matter.
Material translucent(int w, int h, bool tileable, BrdfModel brdf) {
    Material m = textured(w, h, {2.5f, 1.f, -0.5f}, tileable, brdf);
    for (std::size_t l = 0; l + 1 < m.layers.size(); ++l)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                m.layers[l].plane(Channel::A)[static_cast<std::size_t>(y) * w + x] =
                    0.5f + 0.45f * std::sin(1.3f * x + 0.7f * y + float(l));
    return m;
}

}  // namespace

TEST_CASE("the default reading renders bit-identically to the discrete model", "[model]") {
    for (bool tileable : {true, false})
        for (BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
            const Material m = translucent(11, 9, tileable, brdf);
            REQUIRE(m.transmittance == Transmittance::Discrete);
            REQUIRE(m.shadow_correlation == 0.f);
            for (float vt : {0.f, 35.f, 70.f, 84.f, 89.f})
                for (float lt : {0.f, 50.f, 80.f}) {
                    const auto dirs = DirectionPair::from_degrees(lt, 30.f, vt, 250.f);
                    for (bool shadows : {true, false}) {
                        EvalOptions o;
                        o.shadows = shadows;
                        const RayGeometry g = make_ray_geometry(dirs, o);
                        ValidityMask valid;
                        const RgbImage img = render_rectified(m, dirs, o, lvst::parallel_over(2), &valid);
                        for (int y = 0; y < m.height; ++y)
                            for (int x = 0; x < m.width; ++x) {
                                const RayResult r = discrete_reference(
                                    m, g, o, {static_cast<float>(x), static_cast<float>(y)});
                                const float* px = img.pixel(x, y);
                                REQUIRE(px[0] == r.radiance.r);
                                REQUIRE(px[1] == r.radiance.g);
                                REQUIRE(px[2] == r.radiance.b);
                                REQUIRE(bool(valid[static_cast<std::size_t>(y) * m.width + x]) ==
                                        r.valid);
                            }
                    }
                }
        }
}

TEST_CASE("a slab layer transmits a^(1/cos theta) along the view and the light rays", "[model]") {
    Material m = textured(8, 8, {1.f, 0.f}, true);
    std::fill(m.layers[0].plane(Channel::A).begin(), m.layers[0].plane(Channel::A).end(), 0.6f);
    // A black top layer: what is seen is the bottom layer through the top one.
    for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB})
        std::fill(m.layers[0].plane(c).begin(), m.layers[0].plane(c).end(), 0.f);
    Material slab = m;
    slab.transmittance = Transmittance::Slab;
    const auto dirs = DirectionPair::from_degrees(60.f, 0.f, 45.f, 90.f);
    const EvalOptions o;
    const RayGeometry g = make_ray_geometry(dirs, o);
    CHECK(g.view_exponent == Approx(1.f / std::cos(45.f * kDegToRad)));
    CHECK(g.light_exponent == Approx(2.f));
    const glm::vec2 p{3.f, 4.f};
    const glm::vec3 discrete = evaluate_ray(m, g, o, p).radiance;
    const glm::vec3 thick = evaluate_ray(slab, g, o, p).radiance;
    // discrete: 0.6 (view) * 0.6 (light); slab: 0.6^sqrt2 * 0.6^2.
    const float ratio = std::pow(0.6f, std::sqrt(2.f) + 2.f) / (0.6f * 0.6f);
    for (int c = 0; c < 3; ++c) CHECK(thick[c] == Approx(discrete[c] * ratio).epsilon(1e-5));
    // At normal incidence both readings agree.
    const RayGeometry g0 = make_ray_geometry(DirectionPair::from_degrees(0.f, 0.f, 0.f, 0.f), o);
    CHECK(evaluate_ray(slab, g0, o, p).radiance == evaluate_ray(m, g0, o, p).radiance);
}

TEST_CASE("correlated shadows vanish where light and view coincide", "[model]") {
    Material m = translucent(10, 10, true, BrdfModel::Diffuse);
    m.shadow_correlation = 1.f;
    const EvalOptions o;
    std::vector<LayerTerms> terms(m.layers.size());
    // Light along the view ray: every point seen is lit (the hot spot).
    const RayGeometry same = make_ray_geometry(DirectionPair::from_degrees(70.f, 40.f, 70.f, 40.f), o);
    evaluate_ray(m, same, o, {4.f, 5.f}, terms);
    for (const LayerTerms& t : terms) CHECK(t.light_reaching == 1.f);
    // Lookups further apart than the correlation length: independent, as in the discrete model.
    Material independent = m;
    independent.shadow_correlation = 0.f;
    const RayGeometry apart = make_ray_geometry(DirectionPair::from_degrees(60.f, 0.f, 60.f, 180.f), o);
    REQUIRE(apart.shift_gap * (m.layers[1].height - m.layers[2].height) > 1.f);
    std::vector<LayerTerms> reference(m.layers.size());
    evaluate_ray(m, apart, o, {4.f, 5.f}, terms);
    evaluate_ray(independent, apart, o, {4.f, 5.f}, reference);
    for (std::size_t n = 0; n < terms.size(); ++n)
        CHECK(terms[n].light_reaching == reference[n].light_reaching);
    // In between the light factor lies between the independent product and 1.
    const RayGeometry near = make_ray_geometry(DirectionPair::from_degrees(60.f, 0.f, 60.f, 10.f), o);
    evaluate_ray(m, near, o, {4.f, 5.f}, terms);
    evaluate_ray(independent, near, o, {4.f, 5.f}, reference);
    CHECK(terms[2].light_reaching > reference[2].light_reaching);
    CHECK(terms[2].light_reaching <= 1.f);
}

TEST_CASE("visible normals lean as the projected-area mean of Gaussian facet slopes",
          "[model][visible-normals]") {
    // The mean slope, along t, of Gaussian facet slopes of variance s weighted by their
    // projected area towards a view of parallax t: |t| s Phi(z) / (Phi(z) + |t| sigma phi(z)),
    // z = 1 / (|t| sigma). visible_slope_lean() approximates it without erf; 8% is the
    // documented bound (its largest deviation, at |t| sigma = 2.7, is +7.6%).
    const auto exact = [](double s, double t) {
        const double sigma = std::sqrt(s), z = 1.0 / (t * sigma);
        const double Phi = 0.5 * std::erfc(-z / std::sqrt(2.0));
        const double phi = std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.14159265358979);
        return t * s * Phi / (Phi + t * sigma * phi);
    };
    for (float s : {0.01f, 0.05f, 0.2f, 0.64f})
        for (float t = 0.01f; t < 12.f; t *= 1.25f) {
            const glm::vec2 lean = visible_slope_lean(s, {0.6f * t, -0.8f * t});
            const double along = glm::length(lean);
            INFO("s " << s << " |t| " << t);
            CHECK(along == Approx(exact(s, t)).epsilon(0.08));
            // Towards the viewer (along t), never beyond the limit of facets facing it alone.
            CHECK(glm::dot(lean, glm::vec2{0.6f, -0.8f}) == Approx(along).epsilon(1e-5));
            CHECK(along <= 1.25 * std::sqrt(s) + 1e-6);
        }
    CHECK(visible_slope_lean(0.3f, {0.f, 0.f}) == glm::vec2{0.f, 0.f});
}

TEST_CASE("visible normals brighten a layer lit from the viewer's side and darken it lit from "
          "behind, and change nothing seen from above",
          "[model][visible-normals]") {
    Material flat = textured(8, 8, {0.f}, true);
    Material rough = flat;
    rough.slope_variance = 0.2f;
    const EvalOptions o;
    const glm::vec2 p{3.f, 2.f};
    const auto radiance = [&](const Material& m, float view_theta, float light_phi) {
        const RayGeometry g =
            make_ray_geometry(DirectionPair::from_degrees(45.f, light_phi, view_theta, 0.f), o);
        return evaluate_ray(m, g, o, p).radiance;
    };
    for (int c = 0; c < 3; ++c) {
        // Grazing view: the facets seen face the viewer.
        CHECK(radiance(rough, 78.f, 0.f)[c] > 1.1f * radiance(flat, 78.f, 0.f)[c]);
        CHECK(radiance(rough, 78.f, 180.f)[c] < 0.6f * radiance(flat, 78.f, 180.f)[c]);
        // Seen from straight above the facets are seen as they are distributed.
        CHECK(radiance(rough, 0.f, 180.f)[c] == radiance(flat, 0.f, 180.f)[c]);
    }
    // The normal seen is the texel's normal with its slope moved by the lean, still unit.
    TexelParams t;
    t.nx = 0.3f;
    t.ny = -0.2f;
    const TexelParams seen = visible_normal(t, {0.25f, 0.1f});
    const glm::vec3 n = t.normal(), v = seen.normal();
    CHECK(v.x / v.z == Approx(n.x / n.z + 0.25f).epsilon(1e-5));
    CHECK(v.y / v.z == Approx(n.y / n.z + 0.1f).epsilon(1e-5));
    CHECK(glm::length(v) == Approx(1.f).epsilon(1e-6));
}
