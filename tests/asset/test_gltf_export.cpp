// The glTF 2.0 asset (material_gltf.hpp): what the LVST_layered_material extension says matches
// the material and the KTX2 files, the fallback material names the baseline texture, and
// `lvst export --format gltf` writes an asset the Khronos glTF-Validator (npm gltf-validator,
// tools/npm) reports no errors in, with the extension in extensionsUsed.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <lvst/asset/material_gltf.hpp>
#include <lvst/io/material_folder.hpp>

#include "asset/asset_test_support.hpp"
#include "fit/cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::asset;
using namespace lvst::test_cli;

TEST_CASE("gltf export: the extension carries the stack and the KTX2 files' decoding") {
    Material m = test_asset::smooth_material(24, 16, BrdfModel::Diffuse, 3);
    m.surface_height = 0.5f;
    m.transmittance = Transmittance::Slab;
    const MaterialKtx2 ktx = export_material_ktx2(m, Compression::Bc);
    const nlohmann::json g = nlohmann::json::parse(material_gltf(m, ktx, "baseline.png"));
    const std::string ext(kGltfExtension);
    CHECK(g["asset"]["version"] == "2.0");
    REQUIRE(g["extensionsUsed"] == nlohmann::json::array({ext}));
    CHECK_FALSE(g.contains("extensionsRequired"));  // viewers without it show the fallback
    const nlohmann::json& mat = g["materials"][0];
    const int texture = mat["pbrMetallicRoughness"]["baseColorTexture"]["index"];
    CHECK(g["images"][int(g["textures"][texture]["source"])]["uri"] == "baseline.png");
    const nlohmann::json& e = mat["extensions"][ext];
    CHECK(e["version"] == 1);
    CHECK(e["transmittance"] == "slab");
    CHECK(e["surface_height"] == Approx(0.5));
    CHECK(e["window"] == nlohmann::json::array({24, 16}));
    REQUIRE(e["layers"].size() == 3);
    for (std::size_t l = 0; l < 3; ++l)
        CHECK(e["layers"][l]["height"] == Approx(m.layers[l].height));
    REQUIRE(e["planes"].size() == ktx.kinds.size());
    for (std::size_t i = 0; i < ktx.kinds.size(); ++i) {
        const nlohmann::json& p = e["planes"][std::string(plane_kind_info(ktx.kinds[i].kind).name)];
        CHECK(p["uri"] == ktx.names[i]);
        CHECK(p["format"] == std::string(format_info(ktx.kinds[i].format).name));
        CHECK(p["offset"] == Approx(ktx.kinds[i].offset));
        CHECK(p["scale"] == Approx(ktx.kinds[i].scale));
    }
    CHECK(e["planes"]["normal"]["channels"] == nlohmann::json::array({"N.x", "N.y"}));
    // The plane keeps the window's aspect: 1 wide, 16 / 24 tall.
    const nlohmann::json& pos =
        g["accessors"][int(g["meshes"][0]["primitives"][0]["attributes"]["POSITION"])];
    CHECK(pos["max"][0] == Approx(0.5));
    CHECK(pos["max"][1] == Approx(0.5 * 16 / 24));
}

TEST_CASE("gltf export cli: the asset passes the glTF-Validator with the extension listed") {
    const fs::path dir = scratch_dir("gltf_cli", "validate");
    const fs::path m = dir / "m.lvst";
    write_material(test_asset::smooth_material(26, 19, BrdfModel::Lafortune), m);
    const fs::path out = dir / "asset";
    const Run r =
        lvst_run("export " + quoted(m) + " --format gltf -o " + quoted(out), dir / "log.txt");
    INFO(r.output);
    REQUIRE(r.status == 0);
    for (const char* f : {"material.gltf", "baseline.png", "colour.ktx2", "lobe.ktx2"})
        CHECK(fs::exists(out / f));
    CHECK(r.output.find("glTF 2.0: material.gltf") != std::string::npos);
    const bool have =
        std::system("node --version > /dev/null 2>&1") == 0 &&
        fs::exists(fs::path(LVST_NPM_DIR) / "node_modules" / "gltf-validator" / "package.json");
    if (!have) {
        WARN(
            "LVST_TEST_SKIPPED: node or gltf-validator missing (scripts/setup.sh installs them "
            "into tools/npm); the asset was not validated");
        return;
    }
    // Built by appending: GCC 12 reports a false -Wrestrict on " " + std::string.
    std::string cmd = "node ";
    cmd.append(quoted(fs::path(LVST_NPM_DIR) / "check_gltf.mjs")).append(" ");
    cmd.append(quoted(out / "material.gltf")).append(" ").append(std::string(kGltfExtension));
    cmd.append(" > ").append(quoted(dir / "validator.txt")).append(" 2>&1");
    const int status = std::system(cmd.c_str());
    std::ifstream log(dir / "validator.txt");
    std::stringstream ss;
    ss << log.rdbuf();
    INFO(ss.str());
    CHECK(status == 0);
    CHECK(ss.str().find("\"errors\":0") != std::string::npos);
    CHECK(ss.str().find("\"extensionsUsed\":[\"LVST_layered_material\"]") != std::string::npos);
}
