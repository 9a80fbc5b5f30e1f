// `lvst pack` and packed files through lvst::io: the file an engine ships reads back as the
// material, and a damaged one is one clear error line naming the file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/packed_file.hpp>
#include <lvst/runtime/error.hpp>

#include "fit/cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::test_cli;

namespace {

Material small_material() {
    const float heights[] = {2.f, 1.f, 0.f};
    const TexelRect extents[] = {{-2, -2, 12, 12}, {-1, -1, 10, 10}, {0, 0, 8, 8}};
    Material m = Material::create(8, 8, BrdfModel::Diffuse, heights, false, extents);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (std::size_t l = 0; l + 1 < m.layers.size(); ++l)
        for (float& v : m.layers[l].plane(Channel::A)) v = u(rng);
    for (Layer& layer : m.layers)
        for (float& v : layer.plane(Channel::KdG)) v = u(rng);
    m.surface_height = 0.5f;
    quantize_to_half(m);
    return m;
}

}  // namespace

TEST_CASE("lvst pack writes the material's packed form, which reads back exactly", "[pack][cli]") {
    const fs::path dir = scratch_dir("pack", "roundtrip");
    const Material m = small_material();
    write_material(m, dir / "m.lvst");
    const Run r = lvst_run("pack " + quoted(dir / "m.lvst") + " -o " + quoted(dir / "m.lvstpack"),
                           dir / "log.txt");
    REQUIRE(r.status == 0);
    REQUIRE(is_packed_material_file(dir / "m.lvstpack"));
    const Material back = read_packed_material(dir / "m.lvstpack");
    REQUIRE(back.surface_height == m.surface_height);
    REQUIRE(back.layers.size() == m.layers.size());
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        REQUIRE(back.layers[l].extent == m.layers[l].extent);
        REQUIRE(back.layers[l].planes == m.layers[l].planes);
    }
    const Run info = lvst_run("info " + quoted(dir / "m.lvstpack"), dir / "info.txt");
    REQUIRE(info.status == 0);
    CHECK(info.output.find("(packed)") != std::string::npos);
    CHECK(info.output.find("mesh surface at height +0.500") != std::string::npos);
}

TEST_CASE("a damaged packed file is one error line naming it, and pack keeps what exists",
          "[pack][cli]") {
    const fs::path dir = scratch_dir("pack", "damaged");
    write_material(small_material(), dir / "m.lvst");
    REQUIRE(lvst_quiet("pack " + quoted(dir / "m.lvst") + " -o " + quoted(dir / "m.lvstpack")) ==
            0);
    // Flip one byte in the middle of the planes.
    {
        std::FILE* f = std::fopen((dir / "m.lvstpack").string().c_str(), "r+b");
        REQUIRE(f);
        std::fseek(f, 400, SEEK_SET);
        const int c = std::fgetc(f);
        std::fseek(f, 400, SEEK_SET);
        std::fputc(c ^ 0x10, f);
        std::fclose(f);
    }
    const Run r = lvst_run("info " + quoted(dir / "m.lvstpack"), dir / "log.txt");
    CHECK(r.status != 0);
    CHECK(r.output.find((dir / "m.lvstpack").string()) != std::string::npos);
    CHECK(r.output.find("checksum mismatch") != std::string::npos);
    // A failed pack (unreadable input) leaves an existing output as it was.
    const auto before = fs::file_size(dir / "m.lvstpack");
    const Run bad = lvst_run("pack " + quoted(dir / "missing.lvst") + " -o " +
                                 quoted(dir / "m.lvstpack"),
                             dir / "bad.txt");
    CHECK(bad.status != 0);
    CHECK(fs::file_size(dir / "m.lvstpack") == before);
    // The output may not be a folder.
    CHECK(lvst_quiet("pack " + quoted(dir / "m.lvst") + " -o " + quoted(dir)) != 0);
    // A folder named like a material without its material.json: info says which file is
    // missing (not "an empty data set").
    fs::create_directories(dir / "empty.lvst");
    const Run empty = lvst_run("info " + quoted(dir / "empty.lvst"), dir / "empty.txt");
    CHECK(empty.status != 0);
    CHECK(empty.output.find("material.json") != std::string::npos);
}

TEST_CASE("lvst info states the compression against the raw BTF the material was fitted on",
          "[info][cli]") {
    const fs::path dir = scratch_dir("info", "compression");
    Material m = small_material();
    m.fit.samples = 100;  // 100 RGB images of the 8 x 8 window: 19,200 values
    m.fit.rmse = 0.05;
    m.fit.psnr_srgb = 25.0;
    m.fit.source = "captures/sample";
    write_material(m, dir / "m.lvst");
    const Run info = lvst_run("info " + quoted(dir / "m.lvst"), dir / "info.txt");
    REQUIRE(info.status == 0);
    // Stored: (12^2 + 10^2 + 8^2) texels x 7 channels = 2,156 values, 4,312 bytes as halves.
    INFO(info.output);
    CHECK(info.output.find("8.9x fewer values than the raw BTF of the fit (100 images of 8 x 8 "
                           "RGB, 19200 values), 4.5x fewer bytes") != std::string::npos);
}

namespace {

std::string bytes_of(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Every file of a folder with its bytes.
std::map<std::string, std::string> folder_bytes(const fs::path& folder) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::directory_iterator(folder))
        if (e.is_regular_file()) files[e.path().filename().string()] = bytes_of(e.path());
    return files;
}

}  // namespace

TEST_CASE("values beyond half precision are refused by the half-float writers before an "
          "existing output is touched",
          "[pack][cli][bad-input]") {
    const fs::path dir = scratch_dir("pack", "beyond_half");
    const Material good = small_material();
    write_material(good, dir / "m.lvst");
    write_packed_material(good, dir / "m.lvstpack");
    const auto material_before = folder_bytes(dir / "m.lvst");
    const std::string pack_before = bytes_of(dir / "m.lvstpack");

    // Fits a float, not a half: a png16 material (whose range reaches 1e30) holds it.
    Material big = good;
    for (float& v : big.layers[0].plane(Channel::KdG)) v = 1e30f;
    CHECK_THROWS_AS(write_material(big, dir / "m.lvst"), InputError);
    CHECK_THROWS_AS(write_packed_material(big, dir / "m.lvstpack"), InputError);
    write_material(big, dir / "big.lvst", PlaneEncoding::Png16);
    write_packed_material(big, dir / "big_float.lvstpack", PackScalar::Float32);

    // export to half floats failed with exit 1 after replacing the material; pack and synth
    // wrote infinities with exit 0.
    const std::string big_m = quoted(dir / "big.lvst");
    for (const std::string& args : std::vector<std::string>{
             "export " + big_m + " -o " + quoted(dir / "m.lvst") + " --format exr-half",
             "pack " + big_m + " -o " + quoted(dir / "m.lvstpack"),
             "-q synth " + big_m + " -o " + quoted(dir / "m.lvst") + " --size 12"}) {
        const Run r = lvst_run(args, dir / "log.txt");
        INFO(args << " -> " << r.output);
        CHECK(r.status != 0);
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
        CHECK(r.output.find("beyond half precision") != std::string::npos);
        CHECK(r.output.find("layer 0 channel Kd.G holds 1e+30") != std::string::npos);
    }
    CHECK(folder_bytes(dir / "m.lvst") == material_before);
    CHECK(bytes_of(dir / "m.lvstpack") == pack_before);
    CHECK(read_material(dir / "m.lvst").layers[0].plane(Channel::KdG)[5] ==
          good.layers[0].plane(Channel::KdG)[5]);
}

TEST_CASE("a material whose fit record is not finite is not written over an existing one",
          "[pack][bad-input]") {
    const fs::path dir = scratch_dir("pack", "fit_record");
    const Material good = small_material();
    write_material(good, dir / "m.lvst");
    const auto before = folder_bytes(dir / "m.lvst");
    for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
        Material m = good;
        m.fit.rmse = bad;  // written as "rmse": null, which every reader refuses
        try {
            write_material(m, dir / "m.lvst");
            FAIL("written");
        } catch (const InputError& e) {
            CHECK(std::string(e.what()).find("rmse is not finite") != std::string::npos);
        }
    }
    CHECK(folder_bytes(dir / "m.lvst") == before);
    CHECK_NOTHROW(read_material(dir / "m.lvst"));
}
