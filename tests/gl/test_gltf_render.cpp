// The glTF asset of `lvst export --format gltf` loaded back (load_material_gltf) and drawn by
// the GL renderer under OSMesa, against the draw of the material it was exported from: for each
// compression export chooses or can be forced to, the renders' PSNR (8-bit sRGB) stays above a
// bound that follows from what the format stores, and the half floats draw identically. Then
// the same files sampled as stored (LVST_PLANES) against the decoded material's draws.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <lvst/asset/material_gltf.hpp>
#include <lvst/asset/material_gltf_reader.hpp>
#include <lvst/asset/material_ktx2.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/gl/camera.hpp>
#include <lvst/runtime/gl/mesh.hpp>

#include "fit/cli_support.hpp"
#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;
using lvst::asset::Compression;
namespace fs = std::filesystem;

namespace {

// Overhead, and two oblique pairs that move every layer's lookup by a few texels and cast
// shadows across texels (parallax and shadows both read the compressed planes).
const DirectionPair kViews[] = {
    DirectionPair::from_degrees(0.f, 0.f, 0.f, 0.f),
    DirectionPair::from_degrees(40.f, 30.f, 35.f, 200.f),
    DirectionPair::from_degrees(55.f, 250.f, 50.f, 90.f),
};

// The material drawn by the renderer with RGBA16F layers (what the renderer uploads a decoded
// asset into) on a flat quad, one pixel per texel, for each of kViews: sRGB 8-bit codes. With
// `planes`, drawn from them as stored (LVST_PLANES) instead.
std::vector<int> draw(const Material& m, std::vector<PlaneArray> planes = {}) {
    test::context();
    RendererOptions ro;
    ro.format = TextureFormat::Half;
    ro.surface_height = 0.f;
    std::optional<Renderer> drawer;
    if (planes.empty()) {
        drawer.emplace(test::gl(), m, ro);
    } else {
        drawer.emplace(test::gl(), m, std::move(planes), ro);
    }
    Renderer& r = *drawer;
    r.set_mesh(make_plane());
    std::vector<int> codes;
    for (const DirectionPair& d : kViews) {
        Light light;
        light.direction = d.wi;
        const std::vector<float> rgba =
            test::render(r, rectified_camera(d.wo), light, m.width, m.height);
        for (std::size_t i = 0; i < rgba.size(); ++i)
            if (i % 4 != 3) codes.push_back(linear_to_srgb8(rgba[i]));
    }
    return codes;
}

struct Difference {
    double psnr = std::numeric_limits<double>::infinity();
    int max_code = 0;
};
Difference difference(const std::vector<int>& a, const std::vector<int>& b) {
    REQUIRE(a.size() == b.size());
    double sum = 0;
    Difference d;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const int e = std::abs(a[i] - b[i]);
        sum += double(e) * double(e);
        d.max_code = std::max(d.max_code, e);
    }
    if (sum > 0) d.psnr = 10.0 * std::log10(255.0 * 255.0 / (sum / double(a.size())));
    return d;
}

// Writes the asset as `lvst export --format gltf` does (its fallback PNG aside: the reader
// does not read it) into `dir` and loads it back (with `planes`, its arrays as stored too).
Material export_and_load(const Material& m, Compression c, const fs::path& dir,
                         std::vector<PlaneArray>* planes = nullptr) {
    const asset::MaterialKtx2 ktx = asset::export_material_ktx2(m, c);
    fs::create_directories(dir);
    const auto write = [](const fs::path& f, const char* data, std::size_t n) {
        std::ofstream out(f, std::ios::binary);
        out.write(data, std::streamsize(n));
    };
    for (std::size_t i = 0; i < ktx.files.size(); ++i)
        write(dir / ktx.names[i], reinterpret_cast<const char*>(ktx.files[i].data()),
              ktx.files[i].size());
    const std::string json = asset::material_gltf(m, ktx, "baseline.png");
    write(dir / "material.gltf", json.data(), json.size());
    return asset::load_material_gltf(dir / "material.gltf", nullptr, planes);
}

// One compression and the least PSNR its draws must keep (infinity: identical draws).
struct CompressionCase {
    Compression c;
    double min_psnr;
};

// Exports `m` in each case's compression into `dir`, loads it back and checks its draws
// against `reference` (draw(m)); `label` names the material in the printed figures.
void check_compressions(const Material& m, const std::vector<int>& reference,
                        std::span<const CompressionCase> cases, const fs::path& dir,
                        const std::string& label) {
    for (const CompressionCase& k : cases) {
        const std::string name(asset::compression_name(k.c));
        const Material loaded = export_and_load(m, k.c, dir / name);
        const Difference d = difference(reference, draw(loaded));
        std::printf("gltf render %s%-10s psnr %6.2f dB, max %3d codes\n", label.c_str(),
                    name.c_str(), d.psnr, d.max_code);
        INFO(label << name << ": " << d.psnr << " dB, max " << d.max_code << " codes");
        if (std::isinf(k.min_psnr)) {
            CHECK(d.max_code == 0);
        } else {
            CHECK(d.psnr >= k.min_psnr);
            CHECK(d.max_code > 0);  // the compression is seen: the comparison is not void
        }
    }
}

// The smooth 24 x 24 diffuse planes of test::smooth_tileable_material() under a Lafortune
// lobe whose albedos, exponents (5 to 55) and axes vary smoothly too, one range each.
Material smooth_lafortune_material() {
    const Material diffuse = test::smooth_tileable_material(24, 24);
    const std::vector<float> heights{2.f, 1.f, 0.f};
    Material m = Material::create(24, 24, BrdfModel::Lafortune, heights, true);
    constexpr float k2pi = 2.f * std::numbers::pi_v<float>;
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& l = m.layers[std::size_t(n)];
        for (int c = 0; c < diffuse.channels(); ++c)
            std::copy(diffuse.layers[std::size_t(n)].plane(Channel(c)).begin(),
                      diffuse.layers[std::size_t(n)].plane(Channel(c)).end(),
                      l.plane(Channel(c)).begin());
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 24; ++x) {
                const std::size_t t = std::size_t(y) * 24 + std::size_t(x);
                const float u = float(x) / 24.f, v = float(y) / 24.f;
                const float s1 = std::sin(k2pi * (u + 2.f * v) + float(n));
                const float s2 = std::sin(k2pi * (2.f * u - v) + 0.5f * float(n));
                l.plane(Channel::KsR)[t] = 0.2f + 0.1f * s1;
                l.plane(Channel::KsG)[t] = 0.18f + 0.1f * s1;
                l.plane(Channel::KsB)[t] = 0.15f + 0.08f * s2;
                l.plane(Channel::K)[t] = 30.f + 25.f * s2;  // exponents 5 to 55
                l.plane(Channel::Cx)[t] = -1.f + 0.1f * s2;
                l.plane(Channel::Cy)[t] = -1.f - 0.1f * s1;
                l.plane(Channel::Cz)[t] = 1.f + 0.05f * s1;
            }
    }
    return m;
}

}  // namespace

TEST_CASE("gltf load: the loaded asset draws like its material in every compression",
          "[gl][render]") {
    // Smooth planes (sums of sinusoids, 3 layers), as fitted and synthesized planes mostly
    // are over a few texels; 24 x 24 keeps the nine exports cheap (libsquish's iterative BC1
    // fit dominates: about 0.35 s here). Rounded to half floats first, as `.lvst` files
    // store them, so that the half-float export holds exactly the material's values.
    Material m = test::smooth_tileable_material(24, 24);
    quantize_to_half(m);
    const std::vector<int> reference = draw(m);
    const fs::path dir = test_cli::scratch_dir("gltf_render", "formats");

    // The bounds, in dB of 8-bit sRGB PSNR over every pixel of the three views: what this
    // test measured with the codecs of Debian 12 (libsquish 1.15, astcenc 4.2), less 3 dB so
    // that another GL driver's rounding does not trip them; docs/integration.md has the figures.
    // - none: half floats are what the RGBA16F layers hold anyway: the draws are identical.
    // - unorm8: 1/255 of each kind's range a step, below an sRGB code mostly (55.6 dB).
    // - astc4x4: 8 bits a texel, endpoints per 16 texels (42.9 dB).
    // - bc: BC1 colour is the coarsest colour of all, two RGB565 endpoints and 4 levels a 4 x 4
    //   block (34.2 dB).
    // - astc6x6, astc8x8: 3.56 and 2 bits a texel, endpoints per 36 and 64 texels (36.8 and
    //   33.7 dB).
    // - auto: each kind's fewest bits whose renders alone keep 40 dB on the CPU model's probe
    //   (kKindRenderPsnr), all kinds together 40.5 dB here.
    // - astc4x4hdr: ASTC HDR at 8 bits a texel, its endpoints floating point (41.6 dB).
    // - auto-hdr: auto with the HDR blocks beside the LDR ones of their size (40.9 dB).
    const CompressionCase cases[] = {{Compression::None, std::numeric_limits<double>::infinity()},
                                     {Compression::Unorm8, 52.0},
                                     {Compression::Bc, 31.0},
                                     {Compression::Astc4x4, 40.0},
                                     {Compression::Astc6x6, 34.0},
                                     {Compression::Astc8x8, 30.0},
                                     {Compression::Auto, 37.5},
                                     {Compression::Astc4x4Hdr, 38.5},
                                     {Compression::AutoHdr, 37.9}};
    check_compressions(m, reference, cases, dir, "");
    // The control: the same material with the top layer's green raised by 0.2 falls below the
    // weakest bound, so the bounds do tell materials apart.
    Material off = m;
    for (float& v : off.layers[0].plane(Channel::KdG)) v = std::min(1.f, v + 0.2f);
    const Difference control = difference(reference, draw(off));
    INFO("control: " << control.psnr << " dB");
    CHECK(control.psnr < 30.0);
}

// The Lafortune kinds hold components of different units and ranges in one file (the specular
// albedos next to their exponent, the lobe's three axes), each mapped from its own range; the
// property: compressed so, a Lafortune material still draws like its material, its highlights
// included (two of the three views are near the mirror direction of a flat layer), and with the
// half floats identically.
TEST_CASE("gltf load: a Lafortune material's specular planes compress with their own ranges",
          "[gl][render]") {
    Material m = smooth_lafortune_material();
    quantize_to_half(m);
    REQUIRE(material_problem(m).empty());
    const std::vector<int> reference = draw(m);
    const fs::path dir = test_cli::scratch_dir("gltf_render", "lafortune");
    // The bounds: what this test measured (Debian 12's codecs), less 3 dB.
    // - auto: each kind's fewest bits whose renders alone keep 40 dB, highlights included
    //   (34.3 dB together; the highlights' codes differ by up to 42).
    // - astc4x4: 8 bits a texel for every kind (38.5 dB).
    // - astc4x4hdr: ASTC HDR's floating point holds each value relative to its size, and the
    //   lobe's axes near +-1 and the exponents up to 55 lose more than the LDR blocks (18.4 dB):
    //   which is why auto-hdr measures both and keeps LDR here (34.3 dB).
    const CompressionCase cases[] = {{Compression::None, std::numeric_limits<double>::infinity()},
                                     {Compression::Auto, 31.3},
                                     {Compression::Astc4x4, 35.5},
                                     {Compression::Astc4x4Hdr, 15.4},
                                     {Compression::AutoHdr, 31.3}};
    check_compressions(m, reference, cases, dir, "lafortune ");
}

// LVST_PLANES: the GPU samples the asset's arrays as stored, decoding the blocks itself and
// filtering the stored texels before their offset and scale apply. The property: those draws
// are the draws of the material the reader decodes from the same files (what the renderer's
// RGBA16F lvst_layers hold), up to the GL's own decoding and filtering, for every format a
// GL 3.3 core context with S3TC and ASTC LDR samples, and on a GPU the layers take the
// asset's bytes. The Lafortune material adds the specular and lobe planes with their
// per-component ranges.
TEST_CASE("gltf planes: the asset's arrays sampled as stored draw like the decoded material",
          "[gl][render]") {
    const Material diffuse = test::smooth_tileable_material(24, 24);
    const Material lafortune = smooth_lafortune_material();
    REQUIRE(material_problem(lafortune).empty());
    const fs::path dir = test_cli::scratch_dir("gltf_render", "planes");
    // The bounds: llvmpipe decodes BC and ASTC blocks to 8 bits and filters 8-bit texels in
    // fixed point, where the reader decodes to floats (astcenc keeps 16 bits of an ASTC LDR
    // texel) that RGBA16F filtering keeps. On the diffuse planes a step of 1/255 of a kind's
    // range moves a code by less than one mostly: measured 53.7-55.3 dB, at most 2 codes.
    // The Lafortune lobe's highlights (exponents up to 55) magnify those steps in the exponent
    // and the axes: measured 40.8-47.5 dB, at most 33 codes (unorm8, with no block decoding at
    // all, 47.5 dB: it is the filtering). Each bound is the least of its BRDF less 3 dB, the
    // largest error 1.2x the most measured. Half floats are the same values either way.
    const Compression compressions[] = {Compression::None, Compression::Unorm8, Compression::Bc,
                                        Compression::Astc4x4, Compression::Astc8x8};
    for (const auto& [label, material] :
         {std::pair<std::string, const Material*>{"diffuse", &diffuse},
          {"lafortune", &lafortune}}) {
        for (const Compression c : compressions) {
            const std::string name = label + " " + std::string(asset::compression_name(c));
            std::vector<PlaneArray> planes;
            const Material loaded = export_and_load(
                *material, c, dir / (label + "_" + std::string(asset::compression_name(c))),
                &planes);
            REQUIRE(planes.size() == (material->brdf == BrdfModel::Lafortune ? 6u : 4u));
            const std::vector<int> decoded = draw(loaded);
            const Difference d = difference(decoded, draw(loaded, planes));
            std::printf("gltf planes %-18s psnr %6.2f dB, max %3d codes\n", name.c_str(), d.psnr,
                        d.max_code);
            INFO(name << ": " << d.psnr << " dB, max " << d.max_code << " codes");
            if (c == Compression::None) {
                CHECK(d.max_code == 0);
            } else {
                const bool lobe = material->brdf == BrdfModel::Lafortune;
                CHECK(d.psnr >= (lobe ? 37.8 : 50.7));
                CHECK(d.max_code <= (lobe ? 40 : 3));
            }
        }
    }
    // The control: planes whose colour offset is moved by 0.1 are told apart.
    std::vector<PlaneArray> planes;
    const Material loaded =
        export_and_load(diffuse, Compression::Astc4x4, dir / "control", &planes);
    const std::vector<int> decoded = draw(loaded);
    for (PlaneArray& p : planes)
        if (p.kind == PlaneArray::Colour) p.offset += glm::vec4(0.1f, 0.1f, 0.1f, 0.f);
    CHECK(difference(decoded, draw(loaded, planes)).psnr < 30.0);
}

TEST_CASE(
    "gltf planes: the renderer refuses planes that do not fit the material and formats "
    "the GL does not sample",
    "[gl][render]") {
    test::context();
    const Material m = test::smooth_tileable_material(24, 24);
    const fs::path dir = test_cli::scratch_dir("gltf_render", "planes_refused");
    std::vector<PlaneArray> planes;
    const Material loaded = export_and_load(m, Compression::Bc, dir / "bc", &planes);
    const auto refused = [&](std::vector<PlaneArray> p, const std::string& says) {
        try {
            Renderer r(test::gl(), loaded, std::move(p));
            FAIL("accepted");
        } catch (const std::invalid_argument& e) {
            INFO(e.what());
            CHECK(std::string(e.what()).find(says) != std::string::npos);
        }
    };
    std::vector<PlaneArray> missing(planes.begin(), planes.end() - 1);
    refused(missing, "no radiance plane");
    std::vector<PlaneArray> twice = planes;
    twice.back().kind = PlaneArray::Colour;
    refused(twice, "two colour planes");
    std::vector<PlaneArray> small = planes;
    small[0].width = 12;
    refused(small, "the colour plane holds 3 layers of 12x24");
    // ASTC HDR shares the LDR enums and decodes to the error colour where GL lacks the HDR
    // profile: the renderer checks the extension (llvmpipe has only the LDR profile).
    std::vector<PlaneArray> hdr;
    const Material loaded_hdr = export_and_load(m, Compression::Astc4x4Hdr, dir / "hdr", &hdr);
    REQUIRE(hdr[0].gl_extension == "GL_KHR_texture_compression_astc_hdr");
    bool has_hdr = false;
    GLint count = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint i = 0; i < count; ++i)
        has_hdr |=
            std::string(reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)))) ==
            hdr[0].gl_extension;
    if (has_hdr) {
        CHECK(difference(draw(loaded_hdr), draw(loaded_hdr, hdr)).psnr >= 48.0);
    } else {
        CHECK_THROWS_WITH(Renderer(test::gl(), loaded_hdr, hdr),
                          Catch::Contains("lacks GL_KHR_texture_compression_astc_hdr") &&
                              Catch::Contains("astc4x4hdr"));
    }
}
