// samples/web (the library's GLSL ES 3.00 sources drawn in WebGL2 by index.html, in headless
// chromium on SwiftShader, driven by puppeteer-core) against `lvst render` (the same library
// through OpenGL on llvmpipe): same material, mesh, camera and light; the 8-bit images agree
// within 4/255 on at least 99% of the pixels drawn, and within 2/255 on 97%. Measured: 98.8%,
// 99.9% and 97.3% within 2/255, 99.6% or more within 4/255. The same holds for the material's
// glTF asset, its KTX2 arrays uploaded as stored by the page and by `lvst render --planes`
// (ASTC 4x4 from the .gltf on the sphere: 98.7% and 99.6%; BC from the .glb on the minified
// plane: 99.9% and 99.9%). Looser than
// the Vulkan sample's 2/255 on 99% (lavapipe is llvmpipe's own rasterizer and sampler): SwiftShader
// rounds texture filtering and pow/exp in the last bits differently, which shows as scattered 3/255
// steps, and places silhouette and tile edges differently, which shows as a few pixels far off.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/wait.h>

#include <OpenImageIO/imageio.h>

#include <lvst/io/material_folder.hpp>

#include "gl/gl_test_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;

#if defined(LVST_WEB_EXPORT_EXE) && defined(LVST_NODE_EXE)

namespace {

std::vector<unsigned char> read_rgb8(const fs::path& file, int& w, int& h) {
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    w = spec.width;
    h = spec.height;
    std::vector<unsigned char> px(std::size_t(w) * h * 3);
    REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
    in->close();
    return px;
}

std::string quoted(const fs::path& p) {
    std::string q = p.string();
    q.insert(q.begin(), '"');
    q.push_back('"');
    return q;
}

}  // namespace

TEST_CASE("the web page matches the GL render within 4/255 on 99% of pixels", "[gl][web][slow]") {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "web";
    fs::create_directories(dir);
    const fs::path material = dir / "m.lvst";
    Material m =
        gl::test::random_material(32, 32, BrdfModel::Lafortune, {3.f, 2.f, 1.f, 0.f}, true, 27u);
    quantize_to_half(m);
    write_material(m, material);

    // The same material as a glTF asset in two compressions, a .gltf beside its KTX2 files
    // (`lvst export --format gltf`) and one .glb holding them in buffer views (`--format
    // glb`): the page uploads its KTX2 arrays as stored, `lvst render --planes` too.
    const fs::path err = dir / "stderr.txt";
    for (const auto& [c, format] : {std::pair{"astc4x4", "gltf"}, std::pair{"bc", "glb"}}) {
        const std::string cmd = quoted(LVST_EXE) + " -q export " + quoted(material) + " --format " +
                                format + " --compress " + c + " -o " +
                                quoted(dir / (std::string("asset_") + c)) + " 2> " + quoted(err);
        INFO(cmd);
        REQUIRE(std::system(cmd.c_str()) == 0);
    }
    struct Shot {
        const char* name;
        std::string mesh;    // exporter and lvst render
        std::string camera;  // page and lvst render
        std::string light;
        std::string size;
        std::string draw;           // --no-shadows --no-lod: exporter and lvst render
        fs::path source;            // exporter and lvst render
        std::string gl_extra = {};  // lvst render only
    };
    const fs::path astc = dir / "asset_astc4x4" / "material.gltf";
    const fs::path bc = dir / "asset_bc" / "material.glb";
    // As the Vulkan sample's test: a magnified sphere in perspective, an oblique minified plane
    // (mip levels and the collapsed layer), a plane without shadows and level of detail. Then
    // the asset's planes: ASTC from the .gltf on the sphere, BC from the .glb on the minified
    // plane (the KTX2 mip levels).
    const Shot shots[] = {
        {"sphere", "--mesh sphere", "60,-90,3", "50,20", "160x160", "", material},
        {"plane", "--mesh plane --tiles 8,8", "65,-60,1.6", "40,30", "128x128", "", material},
        {"plane_plain", "--mesh plane", "50,-90,1.6", "30,0", "96x96", " --no-shadows --no-lod",
         material},
        {"sphere_planes_astc4x4", "--mesh sphere", "60,-90,3", "50,20", "160x160", "", astc,
         " --planes"},
        {"plane_planes_bc", "--mesh plane --tiles 8,8", "65,-60,1.6", "40,30", "128x128", "", bc,
         " --planes"},
    };
    std::string list = "[";
    for (const Shot& s : shots) {
        const std::string export_cmd = quoted(LVST_WEB_EXPORT_EXE) + " " + quoted(s.source) +
                                       " -o " + quoted(dir / s.name) + " " + s.mesh + s.draw +
                                       " > /dev/null 2> " + quoted(err);
        INFO(export_cmd);
        REQUIRE(std::system(export_cmd.c_str()) == 0);
        const std::string gl_cmd = quoted(LVST_EXE) + " -q render " + quoted(s.source) + " -o " +
                                   quoted(dir / (std::string(s.name) + "_gl.png")) + " " + s.mesh +
                                   " --camera " + s.camera + " --light " + s.light + " --size " +
                                   s.size + s.draw + s.gl_extra + " --background 0 2> " +
                                   quoted(err);
        INFO(gl_cmd);
        REQUIRE(std::system(gl_cmd.c_str()) == 0);
        if (list.size() > 1) list.push_back(',');
        const std::string name = s.name;
        list.append("{\"data\":\"").append(name);
        list.append("\",\"out\":\"").append(name).append("_web.ppm");
        list.append("\",\"camera\":\"").append(s.camera);
        list.append("\",\"light\":\"").append(s.light);
        list.append("\",\"size\":\"").append(s.size);
        list.append("\",\"background\":\"0\"}");
    }
    std::ofstream(dir / "shots.json") << list << "]\n";
    const std::string web_cmd = quoted(LVST_NODE_EXE) + " " +
                                quoted(fs::path(LVST_SOURCE_DIR) / "samples/web/render_page.mjs") +
                                " --shots " + quoted(dir / "shots.json") + " > " +
                                quoted(dir / "stdout.txt") + " 2> " + quoted(err);
    INFO(web_cmd);
    const int rc = std::system(web_cmd.c_str());
    const std::string log = gl::test::read_text_file(err);
    if (WIFEXITED(rc) && WEXITSTATUS(rc) == 2) {
        std::printf("LVST_TEST_SKIPPED: %s", log.c_str());
        return;
    }
    INFO(log);
    REQUIRE(rc == 0);
    const std::string page_log = gl::test::read_text_file(dir / "stdout.txt");
    std::printf("%s", page_log.c_str());
    // The page drew the assets from their compressed arrays (it names what it uploaded).
    CHECK(page_log.find("colour astc4x4") != std::string::npos);
    CHECK(page_log.find("colour bc1") != std::string::npos);

    for (const Shot& s : shots) {
        int w = 0, h = 0, w2 = 0, h2 = 0;
        const auto a = read_rgb8(dir / (std::string(s.name) + "_gl.png"), w, h);
        const auto b = read_rgb8(dir / (std::string(s.name) + "_web.ppm"), w2, h2);
        REQUIRE(w == w2);
        REQUIRE(h == h2);
        // Over the pixels either render drew (the black background would agree trivially).
        std::size_t within = 0, within4 = 0, drawn = 0;
        int worst = 0;
        for (std::size_t p = 0; p < std::size_t(w) * h; ++p) {
            int d = 0;
            bool lit = false;
            for (int c = 0; c < 3; ++c) {
                d = std::max(d, std::abs(int(a[p * 3 + c]) - int(b[p * 3 + c])));
                lit = lit || a[p * 3 + c] != 0 || b[p * 3 + c] != 0;
            }
            worst = std::max(worst, d);
            if (!lit) continue;
            ++drawn;
            within += d <= 2;
            within4 += d <= 4;
        }
        const double fraction = drawn ? double(within) / double(drawn) : 0.0;
        const double fraction4 = drawn ? double(within4) / double(drawn) : 0.0;
        std::printf(
            "web vs gl, %s: %.4f of the drawn pixels within 2/255, %.4f within 4/255, max "
            "%d/255 (%zu pixels drawn)\n",
            s.name, fraction, fraction4, worst, drawn);
        INFO(s.name << ": " << fraction << " within 2/255, " << fraction4 << " within 4/255");
        CHECK(drawn > std::size_t(w) * h / 10);
        CHECK(fraction4 >= 0.99);
        CHECK(fraction >= 0.97);
    }
}

#else

TEST_CASE("the web page matches the GL render within 4/255 on 99% of pixels", "[gl][web][slow]") {
    std::printf(
        "LVST_TEST_SKIPPED: samples/web is not tested here (no node, or the exporter is not "
        "built: scripts/setup.sh installs nodejs, npm and chromium)\n");
}

#endif

#if defined(LVST_WEB_EXPORT_EXE)

TEST_CASE("the web exporter replaces only a scene it wrote and refuses any other output untouched",
          "[gl][web][output-policy]") {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "web_outputs";
    fs::remove_all(dir);
    fs::create_directories(dir / "notes");
    std::ofstream(dir / "notes" / "mine.txt") << "not a scene\n";
    const fs::path material = dir / "m.lvst";
    Material m = gl::test::random_material(8, 8, BrdfModel::Diffuse, {1.f, 0.f}, true, 5u);
    quantize_to_half(m);
    write_material(m, material);
    const auto exporter = [&](const fs::path& out) {
        const std::string cmd = "\"" + std::string(LVST_WEB_EXPORT_EXE) + "\" \"" +
                                material.string() + "\" -o \"" + out.string() + "\" > /dev/null 2> \"" +
                                (dir / "err.txt").string() + "\"";
        const int rc = std::system(cmd.c_str());
        return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    };
    // Its own scene, twice: the second run replaces the first.
    CHECK(exporter(dir / "scene") == 0);
    CHECK(exporter(dir / "scene") == 0);
    CHECK(fs::is_regular_file(dir / "scene" / "scene.json"));
    // A folder it did not write, the material itself, a missing parent: refused, untouched.
    for (const fs::path& out : {dir / "notes", material, dir / "no" / "such"}) {
        INFO(out);
        CHECK(exporter(out) == 1);
        const std::string err = gl::test::read_text_file(dir / "err.txt");
        CHECK(std::count(err.begin(), err.end(), '\n') == 1);
    }
    CHECK(gl::test::read_text_file(dir / "notes" / "mine.txt") == "not a scene\n");
    CHECK(fs::is_regular_file(material / "material.json"));
    CHECK_FALSE(fs::exists(dir / "no"));
}

#endif
