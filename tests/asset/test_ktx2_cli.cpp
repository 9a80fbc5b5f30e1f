// `lvst export --format ktx2`: the folder of KTX2 files it writes parses with an independent
// reader (ktx-parse from npm, tools/npm), its report names each kind's format with bytes and
// errors, and bad input is one error line that leaves nothing behind.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <lvst/io/material_folder.hpp>

#include "asset/asset_test_support.hpp"
#include "fit/cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::test_cli;

namespace {

fs::path material_in(const fs::path& dir, BrdfModel brdf) {
    const fs::path m = dir / "m.lvst";
    write_material(test_asset::smooth_material(26, 19, brdf), m);
    return m;
}

int lines_of(const std::string& s) {
    int n = 0;
    for (const char c : s) n += c == '\n';
    return n;
}

// Whether node and ktx-parse (installed by scripts/setup.sh into tools/npm) are here.
bool have_ktx_parse() {
    return std::system("node --version > /dev/null 2>&1") == 0 &&
           fs::exists(fs::path(LVST_NPM_DIR) / "node_modules" / "ktx-parse" / "package.json");
}

}  // namespace

TEST_CASE("ktx2 export cli: files parse with ktx-parse and the report lists every kind", "[slow]") {
    const fs::path dir = scratch_dir("ktx2_cli", "parse");
    const fs::path m = material_in(dir, BrdfModel::Lafortune);
    for (const std::string compress : {"auto", "bc", "astc8x8", "astc6x6hdr", "none"}) {
        INFO("--compress " << compress);
        const fs::path out = dir / ("k_" + compress);
        const Run r = lvst_run(
            "export " + quoted(m) + " --format ktx2 --compress " + compress + " -o " + quoted(out),
            dir / "log.txt");
        INFO(r.output);
        REQUIRE(r.status == 0);
        for (const char* kind :
             {"colour", "attenuation", "normal", "radiance", "specular", "lobe"}) {
            CHECK(fs::exists(out / (std::string(kind) + ".ktx2")));
            CHECK(
                std::regex_search(r.output, std::regex(std::string("\\n  ") + kind +
                                                       ": +[a-z0-9]+ +[0-9.]+ bits/texel +[0-9.]+ "
                                                       "KiB .*rmse [0-9.e-]+ +max [0-9.e-]+")));
        }
        if (compress == "bc") CHECK(r.output.find("colour:      bc1") != std::string::npos);
        // The renders of what the files decode to, against the material's (half floats: the
        // material was written as half floats, so they are identical).
        CHECK(std::regex_search(
            r.output, std::regex("renders against the material's: ([0-9.]+ dB|identical)")));
        if (compress == "none") CHECK(r.output.find("material's: identical") != std::string::npos);
        // Nothing but the files: the temporary folder was renamed into place.
        int entries = 0;
        for (const auto& e : fs::directory_iterator(dir))
            entries += e.path().filename().string()[0] == '.';
        CHECK(entries == 0);
        if (!have_ktx_parse()) continue;
        // Built by appending: GCC 12 reports a false -Wrestrict on " " + std::string.
        std::string cmd = "node ";
        cmd.append(quoted(fs::path(LVST_NPM_DIR) / "check_ktx2.mjs"));
        for (const auto& e : fs::directory_iterator(out)) cmd.append(" ").append(quoted(e.path()));
        cmd.append(" > ").append(quoted(dir / "node.txt")).append(" 2>&1");
        const int status = std::system(cmd.c_str());
        std::ifstream log(dir / "node.txt");
        std::stringstream ss;
        ss << log.rdbuf();
        const std::string text = ss.str();
        INFO(text);
        CHECK(status == 0);
        CHECK(lines_of(text) == 6);
    }
    if (!have_ktx_parse())
        WARN(
            "LVST_TEST_SKIPPED: node or ktx-parse missing (scripts/setup.sh installs them into "
            "tools/npm); the files were not read by ktx-parse");
}

TEST_CASE("ktx2 export cli: bad input is one error line and writes nothing", "[slow]") {
    const fs::path dir = scratch_dir("ktx2_cli", "bad");
    const fs::path m = material_in(dir, BrdfModel::Diffuse);
    const fs::path out = dir / "out";
    std::ofstream(dir / "plain.txt") << "not a folder\n";
    fs::create_directories(dir / "other");
    std::ofstream(dir / "other" / "keep.txt") << "someone's file\n";
    struct Case {
        std::string args, message;
    };
    const Case cases[] = {
        {quoted(m) + " --format ktx2 --compress bc7 -o " + quoted(out), "--compress 'bc7'"},
        {quoted(dir / "missing") + " --format ktx2 -o " + quoted(out), "missing"},
        {quoted(dir / "plain.txt") + " --format ktx2 -o " + quoted(out), "plain.txt"},
        {quoted(m) + " --format ktx2 -o " + quoted(dir / "plain.txt"), "is not a folder"},
        {quoted(m) + " --format ktx2 -o " + quoted(dir / "other"), "not a KTX2 export folder"},
        {quoted(m) + " --format ktx2 -o " + quoted(m), "not overwriting an input"},
        {quoted(m) + " --format ktx2 --compress bc --kind-psnr 45 -o " + quoted(out),
         "--kind-psnr: only --compress auto and auto-hdr"},
        {quoted(m) + " --format png8 --kind-psnr 45 -o " + quoted(out),
         "--kind-psnr: only --format ktx2"},
        {quoted(m) + " --format ktx2 --kind-psnr 90 -o " + quoted(out), "--kind-psnr"},
    };
    for (const Case& c : cases) {
        const Run r = lvst_run("export " + c.args, dir / "log.txt");
        INFO(c.args << "\n" << r.output);
        CHECK(r.status != 0);
        CHECK(lines_of(r.output) == 1);
        CHECK(r.output.find(c.message) != std::string::npos);
        CHECK_FALSE(fs::exists(out));
    }
    CHECK(fs::exists(dir / "other" / "keep.txt"));
    // A second export replaces the first.
    REQUIRE(lvst_quiet("export " + quoted(m) + " --format ktx2 -o " + quoted(out)) == 0);
    REQUIRE(lvst_quiet("export " + quoted(m) + " --format ktx2 --compress none -o " +
                       quoted(out)) == 0);
    CHECK(fs::exists(out / "colour.ktx2"));
    // A higher --kind-psnr keeps more of the planes: never fewer bytes, and here more.
    const auto gpu_kib = [&](const std::string& psnr) {
        const Run r = lvst_run("export " + quoted(m) + " --format ktx2 --kind-psnr " + psnr +
                                   " -o " + quoted(out),
                               dir / "log.txt");
        INFO(r.output);
        REQUIRE(r.status == 0);
        std::smatch match;
        REQUIRE(std::regex_search(r.output, match, std::regex("levels: ([0-9.]+) KiB on GPU")));
        return std::stod(match[1]);
    };
    const double low = gpu_kib("30"), high = gpu_kib("60");
    CHECK(high > low);
}
