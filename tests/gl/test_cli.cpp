// `lvst render` and `lvst view` from the command line.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <lvst/io/image_file.hpp>
#include <lvst/io/material_folder.hpp>

#include "gl/gl_test_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;

namespace {

fs::path test_dir() {
    const fs::path d = fs::path(LVST_TEST_TMP) / "cli";
    fs::create_directories(d);
    return d;
}

// A small written material (shared by the cases; written once).
fs::path material_file() {
    static const fs::path p = [] {
        const fs::path file = test_dir() / "layers.lvst";
        Material m =
            gl::test::random_material(16, 16, BrdfModel::Lafortune, {2.f, 1.f, 0.f}, true, 21u);
        quantize_to_half(m);
        write_material(m, file);
        return file;
    }();
    return p;
}

struct Run {
    int status;
    std::string err;
};

Run run(const std::string& args, const std::string& env = "") {
    const fs::path err = test_dir() / "stderr.txt";
    const std::string cmd = env + " \"" + std::string(LVST_EXE) + "\" " + args + " 2> \"" +
                            err.string() + "\" > /dev/null";
    const int rc = std::system(cmd.c_str());
    return {rc, gl::test::read_text_file(err)};
}

int count_lines(const std::string& s) {
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace

TEST_CASE("lvst render writes a PNG of the requested size for every mode", "[gl][cli][slow]") {
    const fs::path m = material_file();
    const char* modes[] = {"parallax", "shells", "fins", "diffuse"};
    for (const char* mode : modes) {
        const fs::path out = test_dir() / (std::string("sphere_") + mode + ".png");
        fs::remove(out);
        const Run r =
            run("-q render \"" + m.string() + "\" -o \"" + out.string() +
                "\" --mesh sphere --size 40x30 --light 40,20 --camera 70,-90,4 --mode " + mode);
        INFO(mode << ": " << r.err);
        REQUIRE(r.status == 0);
        auto in = OIIO::ImageInput::open(out.string());
        REQUIRE(in);
        const OIIO::ImageSpec& spec = in->spec();
        CHECK(spec.width == 40);
        CHECK(spec.height == 30);
        std::vector<unsigned char> px(static_cast<std::size_t>(spec.width) * spec.height *
                                      spec.nchannels);
        REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
        // The sphere is in the middle of the frame, lit from the front: not background.
        const std::size_t centre = (static_cast<std::size_t>(15) * 40 + 20) * spec.nchannels;
        CHECK(int(px[centre]) + px[centre + 1] + px[centre + 2] > 30);
        // No temporary file is left next to the output.
        int files = 0;
        for (const auto& e : fs::directory_iterator(test_dir())) {
            files += e.path().filename().string().rfind("sphere_" + std::string(mode), 0) == 0;
        }
        CHECK(files == 1);
    }
}

TEST_CASE("lvst render draws an OBJ mesh", "[gl][cli]") {
    const fs::path obj = test_dir() / "quad.obj";
    {
        std::ofstream f(obj);
        f << "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
             "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nf 1/1 2/2 3/3 4/4\n";
    }
    const fs::path out = test_dir() / "quad_obj.png";
    const Run r = run("-q render \"" + material_file().string() + "\" -o \"" + out.string() +
                      "\" --mesh \"" + obj.string() + "\" --size 24x24 --camera 0,0 --light 0,0");
    INFO(r.err);
    REQUIRE(r.status == 0);
    auto in = OIIO::ImageInput::open(out.string());
    REQUIRE(in);
    std::vector<unsigned char> px(24 * 24 * in->spec().nchannels);
    REQUIRE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::UINT8, px.data()));
    // Seen from straight above the quad fills the middle of the frame.
    const std::size_t centre = (12 * 24 + 12) * in->spec().nchannels;
    CHECK(int(px[centre]) + px[centre + 1] + px[centre + 2] > 30);
}

TEST_CASE("lvst render refuses an OBJ face index past its list with one line naming it",
          "[gl][cli]") {
    const fs::path obj = test_dir() / "bad_index.obj";
    {
        std::ofstream f(obj);
        f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 99999999/3\n";
    }
    const fs::path out = test_dir() / "bad_index.png";
    fs::remove(out);
    const Run r = run("render \"" + material_file().string() + "\" -o \"" + out.string() +
                      "\" --mesh \"" + obj.string() + "\" --size 24x24");
    INFO(r.err);
    CHECK(r.status != 0);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find(obj.string() + ": line 7:") != std::string::npos);
    CHECK(!fs::exists(out));
}

TEST_CASE("lvst render draws a material whose layers hold texels beyond its window",
          "[gl][cli][extents][slow]") {
    // A capture window with layers grown by 4, 2 and 0 texels, written (EXR data windows beyond
    // the display window) and its copy cut to the window. Every mode must render it; at an
    // oblique view of the plane the parallax lookups near the window's edges read the texels
    // beyond it, so the two renders must differ there (by more than PNG rounding: 3 codes).
    const std::vector<TexelRect> extents{{-4, -4, 24, 24}, {-2, -1, 20, 19}, {0, 0, 16, 16}};
    Material full = gl::test::random_material(16, 16, BrdfModel::Diffuse, {3.f, 1.5f, 0.f}, false,
                                              23u, extents);
    quantize_to_half(full);
    const fs::path full_file = test_dir() / "extended.lvst";
    const fs::path cut_file = test_dir() / "extended_cut.lvst";
    write_material(full, full_file);
    write_material(crop_to_window(full), cut_file);
    const auto render = [](const fs::path& material, const std::string& name,
                           const std::string& mode) {
        const fs::path out = test_dir() / (name + ".png");
        const Run r =
            run("-q render \"" + material.string() + "\" -o \"" + out.string() +
                "\" --mesh plane --size 48x48 --camera 50,-90 --light 40,200 --mode " + mode);
        INFO(name << ": " << r.err);
        REQUIRE(r.status == 0);
        auto in = OIIO::ImageInput::open(out.string());
        REQUIRE(in);
        std::vector<unsigned char> px(48 * 48 * static_cast<std::size_t>(in->spec().nchannels));
        REQUIRE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::UINT8, px.data()));
        return px;
    };
    for (const char* mode : {"parallax", "shells", "fins", "diffuse"}) {
        render(full_file, std::string("extended_") + mode, mode);
    }
    const std::vector<unsigned char> a = render(full_file, "extended_parallax", "parallax");
    const std::vector<unsigned char> b = render(cut_file, "extended_cut_parallax", "parallax");
    REQUIRE(a.size() == b.size());
    int differing = 0;
    for (std::size_t i = 0; i < a.size(); ++i) differing += std::abs(int(a[i]) - int(b[i])) > 3;
    CHECK(differing > 20);
}

TEST_CASE("lvst render rejects bad input with one line and keeps existing output", "[gl][cli][slow]") {
    const fs::path m = material_file();
    const fs::path out = test_dir() / "keep.png";
    {
        std::ofstream f(out);
        f << "existing";
    }
    const std::string cases[] = {
        "render \"" + (test_dir() / "missing.lvst").string() + "\" -o \"" + out.string() + "\"",
        "render \"" + m.string() + "\" -o \"" + out.string() + "\" --mesh cube",
        "render \"" + m.string() + "\" -o \"" + out.string() + "\" --light 45",
        "render \"" + m.string() + "\" -o \"" + out.string() + "\" --camera 200,0",
        "render \"" + m.string() + "\" -o \"" + out.string() + "\" --mode wire",
        "render \"" + m.string() + "\" -o \"" + out.string() + "\" --size 0x10",
        "render \"" + m.string() + "\" -o \"" + (test_dir() / "x.bmp").string() + "\"",
    };
    for (const std::string& args : cases) {
        const Run r = run(args);
        INFO(args << " -> " << r.err);
        CHECK(r.status != 0);
        CHECK(count_lines(r.err) == 1);
        CHECK(r.err.find("error") != std::string::npos);
    }
    CHECK(gl::test::read_text_file(out) == "existing");
    // More MSAA samples than the implementation has (llvmpipe: 4; CLI range 0-16): the option
    // and the limit are named, not an incomplete framebuffer.
    // (A new output: keep.png, not written by lvst, is refused before the render.)
    const fs::path fresh = test_dir() / "msaa.png";
    fs::remove(fresh);
    const Run msaa =
        run("render \"" + m.string() + "\" -o \"" + fresh.string() + "\" --samples 16");
    INFO(msaa.err);
    if (msaa.status != 0) {
        CHECK(count_lines(msaa.err) == 1);
        CHECK(msaa.err.find("--samples 16") != std::string::npos);
        CHECK(msaa.err.find("at most") != std::string::npos);
        CHECK_FALSE(fs::exists(fresh));
    }
}

TEST_CASE("lvst render refuses NaN, infinite and absurd light and background values naming "
          "the option, and keeps existing output",
          "[gl][cli][slow]") {
    const fs::path m = material_file();
    const fs::path out = test_dir() / "keep_values.png";
    REQUIRE(run("-q render \"" + m.string() + "\" -o \"" + out.string() + "\" --size 8x8").status ==
            0);
    const std::string before = gl::test::read_text_file(out);
    const std::string render = "render \"" + m.string() + "\" -o \"" + out.string() + "\" ";
    for (const std::string option :
         {"--intensity nan", "--intensity inf", "--intensity -1", "--ambient nan",
          "--background 1e300", "--background nan", "--height-scale nan",
          "--collapse-pixels nan"}) {
        const Run r = run(render + option);
        INFO(option << " -> " << r.err);
        CHECK(r.status != 0);
        CHECK(count_lines(r.err) == 1);
        CHECK(r.err.find(option.substr(0, option.find(' '))) != std::string::npos);
        CHECK(r.err.size() < 200);  // no 300-digit bound
    }
    CHECK(gl::test::read_text_file(out) == before);
}

TEST_CASE("lvst render takes more lights and a sky, and refuses bad ones naming --add-light",
          "[gl][cli]") {
    const fs::path m = material_file();
    const fs::path one = test_dir() / "one_light.png", more = test_dir() / "more_lights.png";
    const std::string render = "-q render \"" + m.string() + "\" --size 8x8 -o ";
    REQUIRE(run(render + "\"" + one.string() + "\"").status == 0);
    REQUIRE(run(render + "\"" + more.string() +
                "\" --add-light point:0.5,0,2:3,3,3 --add-light dir:-1,0,1:0.2,0.2,0.6 --sky")
                .status == 0);
    // The lights and the sky change the picture.
    CHECK(gl::test::read_text_file(one) != gl::test::read_text_file(more));
    const std::string before = gl::test::read_text_file(more);
    for (const std::string option :
         {"--add-light dir:0,0,1:nan,1,1", "--add-light point:0,0,1:1,-1,1",
          "--add-light spot:0,0,1:1,1,1", "--add-light dir:0,0,1:1e30,1,1",
          "--add-light point:1e30,0,1:1,1,1",
          "--add-light dir:0,0,1:1,1,1 --add-light dir:0,0,1:1,1,1 --add-light dir:0,0,1:1,1,1 "
          "--add-light dir:0,0,1:1,1,1"}) {
        const Run r = run(render.substr(3) + "\"" + more.string() + "\" " + option);
        INFO(option << " -> " << r.err);
        CHECK(r.status != 0);
        CHECK(count_lines(r.err) == 1);
        CHECK(r.err.find("--add-light") != std::string::npos);
    }
    CHECK(gl::test::read_text_file(more) == before);
}

// --environment takes a latitude-longitude radiance map or SH coefficients; the property: a
// constant map of radiance A, and the coefficients of that constant, light the material as the
// constant ambient A does (the SH term reduces to it: docs/model.md, Lights and environment), so
// the pictures agree within one 8-bit code (float rounding of the SH evaluation), while a map
// with light from one side changes the picture. Bad files are one line naming them.
TEST_CASE("lvst render lights by an environment map or SH file, a constant one as the ambient",
          "[gl][cli]") {
    const fs::path m = material_file();
    const fs::path dir = test_dir() / "environment";
    fs::create_directories(dir);
    RgbImage grey(64, 32);
    std::fill(grey.rgb.begin(), grey.rgb.end(), 0.5f);  // exact in the EXR's half floats
    write_image(dir / "grey.exr", grey);
    RgbImage side = grey;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 8; ++x) side.pixel(x, y)[0] = 8.f;  // a red glow toward +X
    write_image(dir / "side.exr", side);
    std::ofstream(dir / "grey.json") << "{\"sh\": [[1.7724539, 1.7724539, 1.7724539], [0,0,0], "
                                        "[0,0,0], [0,0,0], [0,0,0], [0,0,0], [0,0,0], [0,0,0], "
                                        "[0,0,0]]}\n";
    const std::string render = "-q render \"" + m.string() + "\" --size 48x48 --mesh sphere -o ";
    const auto picture = [&](const std::string& name, const std::string& options) {
        const fs::path out = dir / (name + ".png");
        const Run r = run(render + "\"" + out.string() + "\" " + options);
        INFO(options << " -> " << r.err);
        REQUIRE(r.status == 0);
        auto in = OIIO::ImageInput::open(out.string());
        REQUIRE(in);
        std::vector<unsigned char> px(48 * 48 * 3);
        REQUIRE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()));
        return px;
    };
    const auto largest_difference = [](const std::vector<unsigned char>& a,
                                       const std::vector<unsigned char>& b) {
        int d = 0;
        for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(int(a[i]) - int(b[i])));
        return d;
    };
    const auto ambient = picture("ambient", "--ambient 0.5");
    const auto map = picture("map", "--environment \"" + (dir / "grey.exr").string() + "\"");
    const auto sh = picture("sh", "--environment \"" + (dir / "grey.json").string() + "\"");
    const auto lit = picture("side", "--environment \"" + (dir / "side.exr").string() + "\"");
    CHECK(largest_difference(ambient, map) <= 1);
    CHECK(largest_difference(ambient, sh) <= 1);
    CHECK(largest_difference(ambient, lit) > 8);
    // Refused, one line naming the file or the options, the picture kept.
    std::ofstream(dir / "short.json") << "{\"sh\": [[1, 1, 1]]}\n";
    std::ofstream(dir / "broken.json") << "{\"sh\": \n";
    RgbImage negative = grey;
    negative.pixel(3, 3)[1] = -1.f;
    write_image(dir / "negative.exr", negative);
    std::ofstream(dir / "not_an_image.exr") << "not an image\n";
    const std::string before = gl::test::read_text_file(dir / "map.png");
    for (const auto& [option, named] : std::vector<std::pair<std::string, std::string>>{
             {"--environment \"" + (dir / "missing.exr").string() + "\"", "missing.exr"},
             {"--environment \"" + (dir / "short.json").string() + "\"", "short.json"},
             {"--environment \"" + (dir / "broken.json").string() + "\"", "broken.json"},
             {"--environment \"" + (dir / "negative.exr").string() + "\"", "negative.exr"},
             {"--environment \"" + (dir / "not_an_image.exr").string() + "\"", "not_an_image.exr"},
             {"--sky --environment \"" + (dir / "grey.exr").string() + "\"", "--sky"}}) {
        const Run r = run(render + "\"" + (dir / "map.png").string() + "\" " + option);
        INFO(option << " -> " << r.err);
        CHECK(r.status != 0);
        CHECK(count_lines(r.err) == 1);
        CHECK(r.err.find(named) != std::string::npos);
    }
    CHECK(gl::test::read_text_file(dir / "map.png") == before);
}

TEST_CASE("lvst render on a full disk fails naming it and keeps the existing image",
          "[gl][cli]") {
    // A 64 KiB tmpfs, filled: needs root and a kernel that lets this process mount.
    const fs::path mnt = test_dir() / "full_disk";
    fs::create_directories(mnt);
    if (std::system(("mount -t tmpfs -o size=64k tmpfs \"" + mnt.string() + "\" 2>/dev/null").c_str()) !=
        0) {
        std::printf("LVST_TEST_SKIPPED: cannot mount a small tmpfs here; the full disk is not "
                    "exercised\n");
        return;
    }
    const fs::path out = mnt / "render.png";
    const std::string render = "-q render \"" + material_file().string() + "\" -o \"" +
                               out.string() + "\" --size 32x32";
    const Run first = run(render);
    INFO(first.err);
    CHECK(first.status == 0);
    const std::string before = gl::test::read_text_file(out);
    // Fill what is left (dd stops at the full disk).
    std::system(("dd if=/dev/zero of=\"" + (mnt / "fill").string() +
                 "\" bs=1024 count=1024 2>/dev/null")
                    .c_str());
    const Run r = run(render + " --light 10,10");
    INFO(r.err);
    CHECK(r.status != 0);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find("No space left on device") != std::string::npos);  // errno's text
    CHECK(r.err.find("/.") == std::string::npos);  // the user's path, not the temporary
    CHECK(gl::test::read_text_file(out) == before);
    CHECK(!before.empty());
    // The other writers on the same full disk: one line with the reason, named as the user
    // gave the output, nothing left behind.
    for (const std::string& args :
         {"-q gen plane --size 32 --views 2 --lights 2 -o \"" + (mnt / "set").string() + "\"",
          "-q export \"" + material_file().string() + "\" --format png16 -o \"" +
              (mnt / "m.lvst").string() + "\""}) {
        const Run w = run(args);
        INFO(args << " -> " << w.err);
        CHECK(w.status != 0);
        CHECK(count_lines(w.err) == 1);
        CHECK(w.err.find("No space left on device") != std::string::npos);
        CHECK(w.err.find("/.") == std::string::npos);
    }
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(mnt)) ++entries;
    CHECK(entries == 2);  // render.png and the filler
    std::system(("umount \"" + mnt.string() + "\"").c_str());
}

TEST_CASE("lvst view without a display fails with one clear line", "[gl][cli]") {
    const Run r =
        run("view \"" + material_file().string() + "\"", "env -u DISPLAY -u WAYLAND_DISPLAY");
    INFO(r.err);
    CHECK(r.status != 0);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.err.find("display") != std::string::npos);
}

TEST_CASE("lvst view opens a window and draws under Xvfb", "[gl][cli][xvfb]") {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) {
        // ctest reports the case as skipped on this text (tests/CMakeLists.txt).
        std::printf("LVST_TEST_SKIPPED: xvfb-run not found (scripts/setup.sh installs xvfb and "
                    "xauth); lvst view's window is not exercised\n");
        return;
    }
    const Run r = run("-q view \"" + material_file().string() + "\" --size 64x48 --frames 3 --fins",
                      "xvfb-run -a -s '-screen 0 320x240x24'");
    INFO(r.err);
    CHECK(r.status == 0);
}
