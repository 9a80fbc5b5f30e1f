// The glTF 2.0 asset (material_gltf.hpp): what the LVST_layered_material extension says matches
// the material and the KTX2 files, the fallback material names the baseline texture, and
// `lvst export --format gltf` writes an asset the Khronos glTF-Validator (npm gltf-validator,
// tools/npm) reports no errors in, with the extension in extensionsUsed; likewise a .glb on a
// sample mesh and a .gltf on an OBJ, their meshes checked here too.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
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

namespace {

// Runs the Khronos glTF-Validator (tools/npm/check_gltf.mjs) on `asset`: no errors, the
// extension in extensionsUsed. Skips with a warning where node or the validator is missing.
void run_validator(const fs::path& asset, const fs::path& log_file) {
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
    cmd.append(quoted(asset)).append(" ").append(std::string(kGltfExtension));
    cmd.append(" > ").append(quoted(log_file)).append(" 2>&1");
    const int status = std::system(cmd.c_str());
    std::ifstream log(log_file);
    std::stringstream ss;
    ss << log.rdbuf();
    INFO(asset.string() + ": " + ss.str());
    CHECK(status == 0);
    CHECK(ss.str().find("\"errors\":0") != std::string::npos);
    CHECK(ss.str().find("\"extensionsUsed\":[\"LVST_layered_material\"]") != std::string::npos);
}

std::vector<std::uint8_t> file_bytes(const fs::path& file) {
    std::ifstream f(file, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string b = ss.str();
    return std::vector<std::uint8_t>(b.begin(), b.end());
}

// What the validator checks of a mesh, checked here too (so that a machine without node still
// tests it): POSITION's min and max are the vertices' box, normals and tangents unit length,
// tangent w = +-1, texture coordinates finite; gives the vertex count.
std::size_t check_mesh(const test_asset::GlbParts& p) {
    const nlohmann::json& attributes = p.json["meshes"][0]["primitives"][0]["attributes"];
    const std::vector<float> pos = test_asset::accessor_floats(p, attributes["POSITION"]);
    const std::vector<float> nor = test_asset::accessor_floats(p, attributes["NORMAL"]);
    const std::vector<float> tan = test_asset::accessor_floats(p, attributes["TANGENT"]);
    const std::vector<float> uv = test_asset::accessor_floats(p, attributes["TEXCOORD_0"]);
    const std::size_t n = pos.size() / 3;
    REQUIRE(nor.size() == 3 * n);
    REQUIRE(tan.size() == 4 * n);
    REQUIRE(uv.size() == 2 * n);
    const nlohmann::json& a = p.json["accessors"][int(attributes["POSITION"])];
    for (std::size_t c = 0; c < 3; ++c) {
        float lo = pos[c], hi = pos[c];
        for (std::size_t v = 0; v < n; ++v) {
            lo = std::min(lo, pos[3 * v + c]);
            hi = std::max(hi, pos[3 * v + c]);
        }
        CHECK(float(a["min"][c]) == lo);
        CHECK(float(a["max"][c]) == hi);
    }
    // The validator's unit-length tolerance is 4e-4 (glTF-Validator, ACCESSOR_NON_UNIT).
    for (std::size_t v = 0; v < n; ++v) {
        const double ln = std::hypot(nor[3 * v], nor[3 * v + 1], nor[3 * v + 2]);
        const double lt = std::hypot(tan[4 * v], tan[4 * v + 1], tan[4 * v + 2]);
        REQUIRE(std::abs(ln - 1.0) < 4e-4);
        REQUIRE(std::abs(lt - 1.0) < 4e-4);
        REQUIRE(std::abs(tan[4 * v + 3]) == 1.f);
        REQUIRE((std::isfinite(uv[2 * v]) && std::isfinite(uv[2 * v + 1])));
    }
    return n;
}

}  // namespace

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
    run_validator(out / "material.gltf", dir / "validator.txt");
}

TEST_CASE("gltf export cli: a .glb on a sphere and a .gltf on an OBJ pass the validator") {
    const fs::path dir = scratch_dir("gltf_cli", "meshes");
    const fs::path m = dir / "m.lvst";
    write_material(test_asset::smooth_material(13, 11, BrdfModel::Diffuse, 2), m);
    // A quad of two triangles, texture coordinates but no normals (the reader computes them).
    const fs::path obj = dir / "quad.obj";
    std::ofstream(obj) << "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\n"
                          "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
    // --samples 1: the render comparison is not what this case tests.
    const fs::path glb = dir / "sphere";
    Run r = lvst_run(
        "export " + quoted(m) + " --format glb --mesh sphere --samples 1 -o " + quoted(glb),
        dir / "glb.txt");
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("material.glb (lvst sphere"));
    // One self-contained file.
    CHECK(std::distance(fs::directory_iterator(glb), fs::directory_iterator()) == 1);
    const test_asset::GlbParts parts = test_asset::split_glb(file_bytes(glb / "material.glb"));
    CHECK(parts.json["extensionsUsed"] == nlohmann::json::array({std::string(kGltfExtension)}));
    const nlohmann::json& e = parts.json["materials"][0]["extensions"][std::string(kGltfExtension)];
    for (const auto& item : e["planes"].items()) {
        const nlohmann::json& plane = item.value();
        INFO(item.key());
        CHECK(plane.contains("bufferView"));
        CHECK_FALSE(plane.contains("uri"));
    }
    CHECK(parts.json["images"][0].contains("bufferView"));
    CHECK(check_mesh(parts) == 65u * 33u);  // make_sphere's 64 x 32 grid with its seam
    run_validator(glb / "material.glb", dir / "validator_glb.txt");

    const fs::path gltf = dir / "obj";
    r = lvst_run("export " + quoted(m) + " --format gltf --mesh " + quoted(obj) +
                     " --tiles 2,3 --samples 1 -o " + quoted(gltf),
                 dir / "gltf.txt");
    INFO(r.output);
    REQUIRE(r.status == 0);
    const nlohmann::json g = nlohmann::json::parse(file_bytes(gltf / "material.gltf"));
    const nlohmann::json& uv =
        g["accessors"][int(g["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"])];
    CHECK(uv["count"] == 4);
    run_validator(gltf / "material.gltf", dir / "validator_obj.txt");
    // --mesh belongs to the glTF formats.
    r = lvst_run("export " + quoted(m) + " --format ktx2 --mesh sphere -o " + quoted(dir / "k"),
                 dir / "ktx2.txt");
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("--mesh, --tiles: only --format gltf and glb"));
}
