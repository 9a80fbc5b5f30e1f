// `lvst synth` end to end: files in, files out, bad input rejected without damage.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <lvst/io/material_folder.hpp>
#include <lvst/synth/coord_map.hpp>

#include "synth/procedural_exemplar.hpp"

namespace fs = std::filesystem;
using namespace lvst;

namespace {

int run_lvst(const std::string& args) {
    const std::string cmd = std::string(LVST_EXE) + " --quiet " + args + " 2>/dev/null";
    return std::system(cmd.c_str());
}

}  // namespace

TEST_CASE("lvst synth writes a material of the asked size and the map that made it", "[synth][cli]") {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "cli";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Material ex = synth::testing::make_exemplar({32, 32, 3, false, BrdfModel::Lafortune, 5});
    write_material(ex, dir / "ex.lvst");
    const Material stored = read_material(dir / "ex.lvst");

    REQUIRE(run_lvst("synth " + (dir / "ex.lvst").string() + " -o " + (dir / "big.lvst").string() +
                     " --size 70x45 --tileable --seed 3 --patch 12 --overlap 3 --map " +
                     (dir / "map.exr").string()) == 0);
    const Material big = read_material(dir / "big.lvst");
    CHECK(big.width == 70);
    CHECK(big.height == 45);
    CHECK(big.tileable);
    CHECK(big.layer_count() == 3);
    CHECK(big.brdf == BrdfModel::Lafortune);
    const synth::CoordMap map = synth::read_coord_map(dir / "map.exr");
    REQUIRE(map.width == 70);
    // The material is the exemplar gathered through the map, exactly (both half floats).
    const Material again = synth::apply_coord_map(stored, map, true);
    std::size_t differ = 0;
    for (int l = 0; l < 3; ++l)
        for (int c = 0; c < big.channels(); ++c)
            differ += big.layers[l].planes[c] != again.layers[l].planes[c];
    CHECK(differ == 0);

    // Without --map the map goes into the material folder; the same seed gives the same map.
    REQUIRE(run_lvst("synth " + (dir / "ex.lvst").string() + " -o " + (dir / "big2.lvst").string() +
                     " --size 70x45 --tileable --seed 3 --patch 12 --overlap 3") == 0);
    const synth::CoordMap inner = synth::read_coord_map(dir / "big2.lvst" / "synth_map.exr");
    CHECK(inner.x == map.x);
    CHECK(inner.y == map.y);
}

TEST_CASE("lvst synth rejects bad input and leaves existing output alone", "[synth][cli]") {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "cli_bad";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Material ex = synth::testing::make_exemplar({16, 16, 2, false, BrdfModel::Diffuse, 5});
    write_material(ex, dir / "ex.lvst");
    write_material(ex, dir / "keep.lvst");
    const auto before = fs::last_write_time(dir / "keep.lvst" / "material.json");
    CHECK(run_lvst("synth " + (dir / "missing.lvst").string() + " -o " + (dir / "keep.lvst").string() +
                   " --size 32") != 0);
    CHECK(run_lvst("synth " + (dir / "ex.lvst").string() + " -o " + (dir / "keep.lvst").string() +
                   " --size 0x5") != 0);
    CHECK(run_lvst("synth " + (dir / "ex.lvst").string() + " -o " + (dir / "keep.lvst").string() +
                   " --size 32 --patch 40") != 0);
    // An output no machine of today holds (65536^2 texels of 2 layers, about 335 GB) is refused
    // before any work, not swapped for minutes.
    // (An allocation failure would also end it non-zero, so the message is checked.)
    const std::string huge = std::string(LVST_EXE) + " --quiet synth " +
                             (dir / "ex.lvst").string() + " -o " + (dir / "keep.lvst").string() +
                             " --size 65536 2> " + (dir / "huge.log").string();
    CHECK(std::system(huge.c_str()) != 0);
    std::ifstream log(dir / "huge.log");
    std::stringstream text;
    text << log.rdbuf();
    const std::string message = text.str();
    INFO(message);
    CHECK(message.find("--size 65536") != std::string::npos);
    CHECK(message.find("needs about") != std::string::npos);
    CHECK(fs::last_write_time(dir / "keep.lvst" / "material.json") == before);
    CHECK(read_material(dir / "keep.lvst").width == 16);
}
