// The glTF 2.0 asset (material_gltf.hpp): what the LVST_layered_material extension says matches
// the material and the KTX2 files, the fallback material names the baseline texture, and
// `lvst export --format gltf` writes an asset the Khronos glTF-Validator (npm gltf-validator,
// tools/npm) reports no errors in, with the extension in extensionsUsed; likewise a .glb on a
// sample mesh and a .gltf on an OBJ, their meshes checked here too.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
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
    const nlohmann::json& pa = p.json["accessors"][int(attributes["POSITION"])];
    for (std::size_t c = 0; c < 3; ++c) {
        float lo = pos[c], hi = pos[c];
        for (std::size_t v = 0; v < n; ++v) {
            lo = std::min(lo, pos[3 * v + c]);
            hi = std::max(hi, pos[3 * v + c]);
        }
        CHECK(float(pa["min"][c]) == lo);
        CHECK(float(pa["max"][c]) == hi);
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
    // The handedness: glTF's bitangent w * cross(N, T) points up the texture, so against dP/dv
    // of every triangle with a uv area (the renderer's frame has it along dP/dv; a sign left
    // unflipped fails here). 16-bit indices: the sample meshes have fewer than 65535 vertices.
    const nlohmann::json& ia =
        p.json["accessors"][int(p.json["meshes"][0]["primitives"][0]["indices"])];
    REQUIRE(ia["componentType"] == 5123);
    const nlohmann::json& iv = p.json["bufferViews"][int(ia["bufferView"])];
    const std::size_t at = iv.value("byteOffset", std::size_t(0));
    std::vector<std::uint16_t> idx(ia["count"].get<std::size_t>());
    REQUIRE(at + 2 * idx.size() <= p.bin.size());
    std::memcpy(idx.data(), p.bin.data() + at, 2 * idx.size());
    int checked = 0;
    for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
        const std::size_t a = idx[t], b = idx[t + 1], c = idx[t + 2];
        const auto d = [&](std::size_t i, std::size_t j, std::size_t k) {
            return double(pos[3 * j + k]) - double(pos[3 * i + k]);
        };
        const double du1 = uv[2 * b] - uv[2 * a], dv1 = uv[2 * b + 1] - uv[2 * a + 1];
        const double du2 = uv[2 * c] - uv[2 * a], dv2 = uv[2 * c + 1] - uv[2 * a + 1];
        const double det = du1 * dv2 - du2 * dv1;
        double dpdv[3], bit[3];
        for (std::size_t k = 0; k < 3; ++k) dpdv[k] = (d(a, c, k) * du1 - d(a, b, k) * du2) / det;
        if (std::abs(det) < 1e-12 || std::hypot(dpdv[0], dpdv[1], dpdv[2]) < 1e-9) continue;
        const float* nn = &nor[3 * a];
        const float* tt = &tan[4 * a];
        bit[0] = tt[3] * (nn[1] * tt[2] - nn[2] * tt[1]);
        bit[1] = tt[3] * (nn[2] * tt[0] - nn[0] * tt[2]);
        bit[2] = tt[3] * (nn[0] * tt[1] - nn[1] * tt[0]);
        REQUIRE(bit[0] * dpdv[0] + bit[1] * dpdv[1] + bit[2] * dpdv[2] < 0.0);
        ++checked;
    }
    CHECK(checked > 0);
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
    for (std::size_t l = 0; l < 3; ++l) {
        CHECK(e["layers"][l]["height"] == Approx(m.layers[l].height));
        CHECK(e["layers"][l]["extent"] == nlohmann::json::array({0, 0, 24, 16}));
    }
    REQUIRE(e["planes"].size() == ktx.kinds.size());
    for (std::size_t i = 0; i < ktx.kinds.size(); ++i) {
        const nlohmann::json& p = e["planes"][std::string(plane_kind_info(ktx.kinds[i].kind).name)];
        CHECK(p["uri"] == ktx.names[i]);
        CHECK(p["format"] == std::string(format_info(ktx.kinds[i].format).name));
        CHECK(p["offset"] == Approx(ktx.kinds[i].offset[0]));
        CHECK(p["scale"] == Approx(ktx.kinds[i].scale[0]));
    }
    CHECK(e["planes"]["normal"]["channels"] == nlohmann::json::array({"N.x", "N.y"}));
    // The plane keeps the window's aspect: 1 wide, 16 / 24 tall.
    const nlohmann::json& pos =
        g["accessors"][int(g["meshes"][0]["primitives"][0]["attributes"]["POSITION"])];
    CHECK(pos["max"][0] == Approx(0.5));
    CHECK(pos["max"][1] == Approx(0.5 * 16 / 24));
    // --tiles U,V: U wide, V * 16 / 24 tall (square texels), uv up to (U, V) at the bottom-right.
    const GltfMesh tiled = gltf_plane(m, 2.f, 3.f);
    CHECK(tiled.positions[3] == 1.f);          // the top-right corner: x = U / 2
    CHECK(tiled.positions[1] == Approx(1.0));  // y = V / 2 * 16 / 24
    CHECK(tiled.uvs[4] == 2.f);                // the bottom-right corner's uv
    CHECK(tiled.uvs[5] == 3.f);
    CHECK(tiled.positions[7] == -tiled.positions[1]);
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
    // Exported again over its own output (the output rule knows a .glb folder): the same bytes.
    const std::vector<std::uint8_t> first = file_bytes(glb / "material.glb");
    r = lvst_run(
        "export " + quoted(m) + " --format glb --mesh sphere --samples 1 -o " + quoted(glb),
        dir / "glb2.txt");
    REQUIRE(r.status == 0);
    CHECK(file_bytes(glb / "material.glb") == first);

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
