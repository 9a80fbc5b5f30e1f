// `lvst view` scripted under Xvfb (--frames, --keys, --screenshot) on a material made by the
// project's own commands (`lvst gen` + `lvst fit`, small), and its bad-input messages.
// Without xvfb-run the windowed cases print LVST_TEST_SKIPPED, which ctest reports as skipped
// (tests/CMakeLists.txt, SKIP_REGULAR_EXPRESSION).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "gl/gl_test_support.hpp"

namespace fs = std::filesystem;

namespace {

fs::path view_dir() {
    const fs::path d = fs::path(LVST_TEST_TMP) / "view";
    fs::create_directories(d);
    return d;
}

// A path quoted for the shell (built by appending: GCC 12 reports a false -Wrestrict on
// "\"" + std::string).
std::string quoted(const fs::path& p) {
    std::string s(1, '"');
    s.append(p.string()).push_back('"');
    return s;
}

struct Run {
    int status = 0;
    std::string output;  // stdout and stderr together
};

// `PREFIX lvst ARGS` with both streams into a log file.
Run run_lvst(const std::string& args, const std::string& prefix = "") {
    const fs::path log = view_dir() / "log.txt";
    std::string cmd = prefix;
    cmd.append(" ").append(quoted(LVST_EXE)).append(" ").append(args);
    cmd.append(" > ").append(quoted(log)).append(" 2>&1");
    Run r;
    r.status = std::system(cmd.c_str());
    r.output = lvst::gl::test::read_text_file(log);
    return r;
}

bool have_xvfb_run() { return std::system("command -v xvfb-run > /dev/null 2>&1") == 0; }

void skip_without_xvfb() {
    // ctest matches this text (SKIP_REGULAR_EXPRESSION) and reports the case as skipped.
    std::printf("LVST_TEST_SKIPPED: xvfb-run not found (scripts/setup.sh installs xvfb and "
                "xauth); lvst view's window is not exercised\n");
    std::fflush(stdout);
}

// A 16x16 capture window of the carpet preset with 9 views x 9 lights, fitted with two
// layers and two sweeps: a real fitted material in about two seconds (made once a process).
fs::path fitted_material() {
    static const fs::path material = [] {
        const fs::path btf = view_dir() / "carpet_btf";
        const fs::path m = view_dir() / "carpet.lvst";
        fs::remove_all(btf);
        fs::remove_all(m);
        Run r = run_lvst("-q gen carpet --size 16 --views 9 --lights 9 -o " + quoted(btf));
        INFO(r.output);
        REQUIRE(r.status == 0);
        r = run_lvst("-q fit " + quoted(btf) + " -o " + quoted(m) + " --layers 2 --sweeps 2 --refine off");
        INFO(r.output);
        REQUIRE(r.status == 0);
        return m;
    }();
    return material;
}

struct Picture {
    int width = 0, height = 0;
    std::vector<unsigned char> rgb;  // 8-bit sRGB
};

Picture read_picture(const fs::path& file) {
    Picture p;
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    const OIIO::ImageSpec& spec = in->spec();
    REQUIRE(spec.nchannels >= 3);
    p.width = spec.width;
    p.height = spec.height;
    std::vector<unsigned char> all(static_cast<std::size_t>(spec.width) * spec.height *
                                   spec.nchannels);
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, all.data()));
    p.rgb.reserve(static_cast<std::size_t>(spec.width) * spec.height * 3);
    for (std::size_t i = 0; i < all.size(); i += static_cast<std::size_t>(spec.nchannels)) {
        p.rgb.push_back(all[i]);
        p.rgb.push_back(all[i + 1]);
        p.rgb.push_back(all[i + 2]);
    }
    return p;
}

// Share of pixels brighter than the viewer's background (linear 0.05 = sRGB code 63) by more
// than 12 codes in some channel: the lit mesh.
double lit_fraction(const Picture& p) {
    std::size_t lit = 0;
    for (std::size_t i = 0; i + 2 < p.rgb.size(); i += 3) {
        const int m = std::max({int(p.rgb[i]), int(p.rgb[i + 1]), int(p.rgb[i + 2])});
        lit += m > 63 + 12;
    }
    return double(lit) / double(p.rgb.size() / 3);
}

// Share of pixels that differ by more than `codes` in some channel.
double differing_fraction(const Picture& a, const Picture& b, int codes) {
    REQUIRE(a.rgb.size() == b.rgb.size());
    std::size_t n = 0;
    for (std::size_t i = 0; i + 2 < a.rgb.size(); i += 3) {
        bool d = false;
        for (int c = 0; c < 3; ++c) d = d || std::abs(int(a.rgb[i + c]) - int(b.rgb[i + c])) > codes;
        n += d;
    }
    return double(n) / double(a.rgb.size() / 3);
}

// `lvst view M ARGS --frames N --screenshot FILE` under a fresh Xvfb server (M: the fitted
// material unless given); the picture.
Picture view_screenshot(const std::string& name, const std::string& args, int frames,
                        std::string* log = nullptr, const fs::path& material = {}) {
    const fs::path shot = view_dir() / (name + ".png");
    fs::remove(shot);
    std::string a = "view ";
    a.append(quoted(material.empty() ? fitted_material() : material)).append(" --size 96x72 --frames ");
    a.append(std::to_string(frames)).append(" --screenshot ").append(quoted(shot));
    a.append(" ").append(args);
    const Run r = run_lvst(a, "xvfb-run -a -s '-screen 0 320x240x24'");
    INFO(name << ": " << r.output);
    REQUIRE(r.status == 0);
    REQUIRE(fs::exists(shot));
    if (log) *log = r.output;
    return read_picture(shot);
}

}  // namespace

TEST_CASE("lvst view's screenshot is the picture lvst render draws of the same view",
          "[gl][cli][view][xvfb][slow]") {
    if (!have_xvfb_run()) return skip_without_xvfb();
    // With a light added and the sky in place of the ambient: the viewer draws them as render
    // does (the key light stays the one the keys move).
    const std::string lights = " --add-light dir:-1,0.5,1:0.6,0.4,0.3 --sky";
    const Picture viewed =
        view_screenshot("same_as_render", "--mode shells --light 40,20" + lights, 2);
    CHECK(viewed.width == 96);
    CHECK(viewed.height == 72);
    // lvst render with the viewer's defaults spelled out: perspective camera 60,-90 at 3
    // bounding radii, background 0.05, the sphere's own tiling.
    const fs::path rendered = view_dir() / "rendered.png";
    std::string args = "-q render ";
    args.append(quoted(fitted_material())).append(" -o ").append(quoted(rendered));
    args.append(" --mesh sphere --size 96x72 --camera 60,-90,3 --background 0.05"
                " --mode shells --light 40,20");
    args.append(lights);
    const Run r = run_lvst(args);
    INFO(r.output);
    REQUIRE(r.status == 0);
    const Picture expected = read_picture(rendered);
    // Both run the same shaders on Mesa's llvmpipe (GLX window, OSMesa), both into an RGBA32F
    // target: the pictures are the same but for rounding (1 code).
    CHECK(differing_fraction(viewed, expected, 1) == 0.0);
    CHECK(lit_fraction(viewed) > 0.2);
}


TEST_CASE("lvst view --planes draws a glTF asset's compressed arrays as lvst render --planes does",
          "[gl][cli][view][xvfb][slow]") {
    if (!have_xvfb_run()) return skip_without_xvfb();
    const fs::path asset = view_dir() / "asset_astc";
    fs::remove_all(asset);
    Run r = run_lvst("-q export " + quoted(fitted_material()) +
                     " --format gltf --compress astc4x4 -o " + quoted(asset));
    INFO(r.output);
    REQUIRE(r.status == 0);
    const fs::path gltf = asset / "material.gltf";
    const Picture viewed = view_screenshot("planes", "--planes --light 40,20", 2, nullptr, gltf);
    const fs::path rendered = view_dir() / "planes_rendered.png";
    std::string args = "-q render ";
    args.append(quoted(gltf)).append(" -o ").append(quoted(rendered));
    args.append(" --planes --mesh sphere --size 96x72 --camera 60,-90,3 --background 0.05"
                " --light 40,20");
    r = run_lvst(args);
    INFO(r.output);
    REQUIRE(r.status == 0);
    // The same shaders and planes on llvmpipe both ways: the same picture but for rounding.
    CHECK(differing_fraction(viewed, read_picture(rendered), 1) == 0.0);
    CHECK(lit_fraction(viewed) > 0.2);
    // Only an asset has planes.
    r = run_lvst("view " + quoted(fitted_material()) + " --planes --frames 1",
                 "xvfb-run -a -s '-screen 0 320x240x24'");
    CHECK(r.status != 0);
    CHECK(r.output.find("--planes") != std::string::npos);
}

TEST_CASE("lvst view's keys switch the mode, fins and tiling, and each changes the frame",
          "[gl][cli][view][xvfb][slow]") {
    if (!have_xvfb_run()) return skip_without_xvfb();
    std::string log;
    const Picture parallax = view_screenshot("parallax", "", 2, &log);
    // The state line names what is drawn: layer count, mode and tiling.
    CHECK(log.find("parallax layers, shadows | 2 diffuse layers | tiles 4x2") != std::string::npos);
    // The bindings are printed at start.
    CHECK(log.find("lvst view: keys") != std::string::npos);
    const Picture shells = view_screenshot("key_shells", "--keys 2", 2, &log);
    CHECK(log.find("2 frames, shells") != std::string::npos);
    const Picture diffuse = view_screenshot("key_diffuse", "--keys 2,3", 3, &log);
    CHECK(log.find("3 frames, plain diffuse") != std::string::npos);
    const Picture tiled = view_screenshot("key_more_tiles", "--keys +,+", 3, &log);
    CHECK(log.find("tiles 8x4 (scale 2)") != std::string::npos);
    const Picture fins = view_screenshot("key_fins", "--keys f --camera 90,-90,3", 2, &log);
    CHECK(log.find("parallax layers + fins") != std::string::npos);
    const Picture no_fins = view_screenshot("no_fins", "--camera 90,-90,3", 2);
    view_screenshot("key_lod", "--keys d", 2, &log);
    CHECK(log.find("2 frames, parallax layers, shadows, no level of detail") != std::string::npos);
    // M cycles plane, sphere, cylinder, torus from the --mesh one (the sphere).
    const Picture torus = view_screenshot("key_mesh", "--keys m,m", 3, &log);
    CHECK(log.find("3 frames, parallax layers, shadows | 2 diffuse layers | tiles 8x2 (scale 1) | "
                   "torus") != std::string::npos);

    for (const Picture* p : {&parallax, &shells, &diffuse, &tiled, &fins, &torus}) {
        // The sphere (or torus) fills much of the frame: 0.19-0.2 of it lit above 75 codes on
        // this small fitted carpet; a blank or black frame has none.
        CHECK(lit_fraction(*p) > 0.15);
    }
    // Each key changes what is drawn, on more than a few pixels (8 codes: well above
    // rounding).
    CHECK(differing_fraction(parallax, shells, 8) > 0.05);
    CHECK(differing_fraction(parallax, diffuse, 8) > 0.05);
    CHECK(differing_fraction(shells, diffuse, 8) > 0.05);
    CHECK(differing_fraction(parallax, tiled, 8) > 0.05);
    CHECK(differing_fraction(parallax, torus, 8) > 0.05);
    // Fins add relief at the silhouette only: a thin ring, so a smaller share of the frame.
    CHECK(differing_fraction(fins, no_fins, 8) > 0.005);
    // A key gives the frame the option gives: the script runs through the keyboard's handler.
    const Picture shells_option = view_screenshot("option_shells", "--mode shells", 2);
    CHECK(differing_fraction(shells, shells_option, 0) == 0.0);
}

TEST_CASE("lvst view rejects bad input with one line naming the problem, before any window",
          "[gl][cli][view][slow]") {
    // No display: each error must come from the check of the input, not from the window.
    const std::string env = "env -u DISPLAY -u WAYLAND_DISPLAY";
    const fs::path missing = view_dir() / "missing.lvst";
    const fs::path existing = view_dir();  // exists; the option errors come first
    struct Case {
        std::string args, expected;
    };
    const std::vector<Case> cases{
        {"view " + quoted(missing), "missing.lvst: no such material"},
        {"view " + quoted(existing) + " --keys 2,x", "unknown key 'x'"},
        {"view " + quoted(existing) + " --keys 2,3 --frames 2", "--frames 2: too few"},
        {"view " + quoted(existing) + " --screenshot " + quoted(view_dir() / "shot.bmp"),
         "shot.bmp: the screenshot must be"},
        {"view " + quoted(existing) + " --screenshot " +
             quoted(view_dir().parent_path() / "no_view_shots" / "s.png"),
         "no_view_shots/s.png: its folder "},
        {"view " + quoted(existing) + " --mesh cube", "cube: unknown mesh"},
        {"view " + quoted(existing) + " --camera 60,-90,0.5", "must be a number > 1"},
        {"view " + quoted(existing) + " --add-light spot:0,0,1:1,1,1", "kind must be dir or point"},
        {"view " + quoted(existing) + " --add-light dir:0,0,1:1,1,1 --add-light dir:1,0,1:1,1,1" +
             " --add-light dir:0,1,1:1,1,1 --add-light dir:1,1,1:1,1,1",
         "at most 3 besides the key light"},
    };
    for (const Case& c : cases) {
        const Run r = run_lvst(c.args, env);
        INFO(c.args << " -> " << r.output);
        CHECK(r.status != 0);
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
        CHECK(r.output.find("error") != std::string::npos);
        CHECK(r.output.find(c.expected) != std::string::npos);
    }
}
