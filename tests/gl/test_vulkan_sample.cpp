// samples/vulkan_render (the library compiled to SPIR-V, drawn through Vulkan, on lavapipe in
// CI) against `lvst render` (the same library through OpenGL on llvmpipe): same material, mesh,
// camera and light; the 8-bit PNGs agree within 2/255 on at least 99% of the pixels drawn.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <OpenImageIO/imageio.h>

#include <lvst/io/material_folder.hpp>

#include "gl/gl_test_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;

#ifdef LVST_VULKAN_SAMPLE_EXE

namespace {

std::vector<unsigned char> read_png(const fs::path& file, int& w, int& h) {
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

// Where no driver is chosen, Mesa's lavapipe if it is installed (CI installs it).
std::string vulkan_env() {
    if (std::getenv("VK_ICD_FILENAMES") || std::getenv("VK_DRIVER_FILES")) return "";
    const fs::path lvp = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";
    if (!fs::exists(lvp)) return "";
    return "VK_ICD_FILENAMES=" + lvp.string() + " VK_DRIVER_FILES=" + lvp.string() + " ";
}

}  // namespace

TEST_CASE("the Vulkan sample matches the GL render within 2/255 on 99% of pixels", "[gl][vulkan][slow]") {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "vulkan";
    fs::create_directories(dir);
    const fs::path material = dir / "m.lvst";
    Material m =
        gl::test::random_material(32, 32, BrdfModel::Lafortune, {3.f, 2.f, 1.f, 0.f}, true, 27u);
    quantize_to_half(m);
    write_material(m, material);

    struct Shot {
        const char* name;
        std::string args;
    };
    // Magnified on a sphere in perspective, and a plane seen obliquely and minified (the level
    // of detail's mip levels and collapsed layer); then without shadows and level of detail.
    Shot shots[] = {
        {"sphere", "--mesh sphere --camera 60,-90,3 --light 50,20 --size 160x160"},
        {"plane", "--mesh plane --tiles 8,8 --camera 65,-60,1.6 --light 40,30 --size 128x128"},
        {"plane_plain",
         "--mesh plane --camera 50,-90,1.6 --light 30,0 --size 96x96 --no-shadows --no-lod"},
    };
    for (Shot& s : shots) {
        s.args += " --background 0";  // black: what is drawn can be counted
        const fs::path gl_png = dir / (std::string(s.name) + "_gl.png");
        const fs::path vk_png = dir / (std::string(s.name) + "_vulkan.png");
        const fs::path err = dir / "stderr.txt";
        const std::string gl_cmd = "\"" + std::string(LVST_EXE) + "\" -q render \"" +
                                   material.string() + "\" -o \"" + gl_png.string() + "\" " +
                                   s.args + " 2> \"" + err.string() + "\"";
        INFO(gl_cmd);
        REQUIRE(std::system(gl_cmd.c_str()) == 0);
        const std::string vk_cmd = vulkan_env() + "\"" + std::string(LVST_VULKAN_SAMPLE_EXE) +
                                   "\" \"" + material.string() + "\" -o \"" + vk_png.string() +
                                   "\" " + s.args + " > /dev/null 2> \"" + err.string() + "\"";
        INFO(vk_cmd);
        const int rc = std::system(vk_cmd.c_str());
        const std::string log = gl::test::read_text_file(err);
        if (WIFEXITED(rc) && WEXITSTATUS(rc) == 2) {
            std::printf("LVST_TEST_SKIPPED: %s", log.c_str());
            return;
        }
        INFO(log);
        REQUIRE(rc == 0);

        int w = 0, h = 0, w2 = 0, h2 = 0;
        const auto a = read_png(gl_png, w, h);
        const auto b = read_png(vk_png, w2, h2);
        REQUIRE(w == w2);
        REQUIRE(h == h2);
        // Over the pixels either render drew (the black background would agree trivially).
        std::size_t within = 0, drawn = 0;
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
        }
        const double fraction = drawn ? double(within) / double(drawn) : 0.0;
        std::printf(
            "vulkan vs gl, %s: %.4f of the drawn pixels within 2/255, max %d/255 (%zu pixels "
            "drawn)\n",
            s.name, fraction, worst, drawn);
        INFO(s.name << ": " << fraction << " within 2/255, max " << worst);
        // Guards against an empty draw (both empty would agree): the material covers a tenth of
        // the frame or more.
        CHECK(drawn > std::size_t(w) * h / 10);
        CHECK(fraction >= 0.99);
    }
}

#else

TEST_CASE("the Vulkan sample matches the GL render within 2/255 on 99% of pixels", "[gl][vulkan][slow]") {
    std::printf(
        "LVST_TEST_SKIPPED: samples/vulkan_render is not built (no Vulkan loader or "
        "glslang: scripts/setup.sh installs libvulkan-dev, glslang-dev)\n");
}

#endif
