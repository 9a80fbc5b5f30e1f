// The glTF reader (load_material_gltf, material_gltf_reader.hpp): an asset export wrote loads
// back into the material decoded_material() gives (the export's own decoding), each layer over
// its own extent (an older asset without them: over the arrays' extent), the stack and the
// reading as they were; every damaged or foreign asset is one InputError line naming the file;
// a .glb of the same export loads to the same material and a damaged one is refused likewise;
// `lvst info` reads both forms and names each kind's format (the commands' error line for an
// InputError is tested for every command in tests/fit/test_bad_input_cli.cpp: main.cpp prints
// it for all of them).
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/asset/material_gltf.hpp>
#include <lvst/asset/material_gltf_reader.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>

#include "asset/asset_test_support.hpp"
#include "fit/cli_support.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::asset;
using namespace lvst::test_cli;

namespace {

void write_bytes(const fs::path& file, const std::string& bytes) {
    std::ofstream f(file, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
}

// C stdio: GCC 12 reports false null dereferences in istreambuf_iterator under
// -Wnull-dereference.
std::string read_bytes(const fs::path& file) {
    std::string text;
    if (std::FILE* f = std::fopen(file.string().c_str(), "rb")) {
        char buf[4096];
        std::size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
        std::fclose(f);
    }
    return text;
}

// Writes what `lvst export --format gltf` writes, but the fallback PNG (the reader does not
// read it), into `dir`; returns the .gltf.
fs::path write_asset(const Material& m, const MaterialKtx2& ktx, const fs::path& dir) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (std::size_t i = 0; i < ktx.files.size(); ++i)
        write_bytes(dir / ktx.names[i], std::string(ktx.files[i].begin(), ktx.files[i].end()));
    write_bytes(dir / "material.gltf", material_gltf(m, ktx, "baseline.png"));
    return dir / "material.gltf";
}

// A material whose layers hold different extents beyond the window.
Material extended_material() {
    const float heights[] = {2.5f, 1.f, -0.5f};
    const TexelRect extents[] = {{-3, -2, 17, 12}, {-1, -1, 13, 10}, {0, 0, 11, 8}};
    Material m = Material::create(11, 8, BrdfModel::Diffuse, heights, false, extents);
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        const TexelRect& e = layer.extent;
        for (int y = 0; y < e.height; ++y)
            for (int x = 0; x < e.width; ++x) {
                const std::size_t t = std::size_t(y * e.width + x);
                const float wx = float(x + e.x), wy = float(y + e.y);
                layer.plane(Channel::KdR)[t] = 0.3f + 0.02f * wx + 0.1f * float(l);
                layer.plane(Channel::KdG)[t] = 0.3f + 0.03f * wy;
                layer.plane(Channel::KdB)[t] = 0.2f + 0.01f * (wx + wy);
                layer.plane(Channel::Ld)[t] = 0.005f * (wx + 4.f) * (wy + 3.f);
                layer.plane(Channel::Nx)[t] = 0.02f * wx;
                layer.plane(Channel::Ny)[t] = -0.02f * wy;
                if (l + 1 < m.layers.size()) layer.plane(Channel::A)[t] = 0.5f + 0.03f * wy;
            }
    }
    m.transmittance = Transmittance::Slab;
    m.surface_height = 0.25f;
    m.shadow_correlation = 1.5f;
    m.phase_weight = 0.25f;
    m.slope_variance = 0.125f;
    return m;
}

// What `lvst export --format glb` writes into `dir` (its fallback PNG stood in for by a few
// bytes: the reader does not decode it); returns the .glb.
fs::path write_glb(const Material& m, const MaterialKtx2& ktx, const fs::path& dir) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::vector<std::uint8_t> glb = material_glb(m, ktx, {0x89, 'P', 'N', 'G'});
    write_bytes(dir / "material.glb", std::string(glb.begin(), glb.end()));
    return dir / "material.glb";
}

std::vector<std::uint8_t> byte_vector(const fs::path& file) {
    const std::string b = read_bytes(file);
    return std::vector<std::uint8_t>(b.begin(), b.end());
}

// The problem load_material_gltf reports for `file`, or "" when it loads.
std::string refusal(const fs::path& file) {
    try {
        load_material_gltf(file);
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}

// The asset's JSON with `edit` applied, written back.
template <class Edit>
void edit_gltf(const fs::path& file, Edit edit) {
    nlohmann::json g = nlohmann::json::parse(read_bytes(file));
    edit(g["materials"][0]["extensions"][std::string(kGltfExtension)]);
    write_bytes(file, g.dump());
}

}  // namespace

TEST_CASE("gltf load: the asset loads back into the export's decoded material") {
    const Material m = extended_material();
    REQUIRE(material_problem(m).empty());
    const fs::path dir = scratch_dir("gltf_load", "roundtrip");
    for (const Compression mode : {Compression::None, Compression::Bc, Compression::Astc8x8}) {
        INFO(compression_name(mode));
        const MaterialKtx2 ktx = export_material_ktx2(m, mode);
        const fs::path file = write_asset(m, ktx, dir / std::string(compression_name(mode)));
        GltfMaterialInfo info;
        const Material back = load_material_gltf(file, &info);
        CHECK(material_problem(back).empty());
        CHECK(back.width == 11);
        CHECK(back.height == 8);
        CHECK_FALSE(back.tileable);
        CHECK(back.brdf == BrdfModel::Diffuse);
        CHECK(back.transmittance == Transmittance::Slab);
        REQUIRE(back.surface_height);
        CHECK(*back.surface_height == 0.25f);
        CHECK(back.shadow_correlation == 1.5f);
        CHECK(back.phase_weight == 0.25f);
        CHECK(back.slope_variance == 0.125f);
        REQUIRE(back.layer_count() == 3);
        const TexelRect array = gl::texture_extent(m);
        CHECK(info.extent == array);
        REQUIRE(info.kinds.size() == ktx.kinds.size());
        for (std::size_t i = 0; i < ktx.kinds.size(); ++i) {
            CHECK(info.kinds[i].stored.kind == ktx.kinds[i].kind);
            CHECK(info.kinds[i].stored.format == ktx.kinds[i].format);
            CHECK(info.kinds[i].uri == ktx.names[i]);
            CHECK(info.kinds[i].file_bytes == ktx.files[i].size());
            CHECK(info.kinds[i].level_bytes == ktx.kinds[i].level_bytes);
            CHECK(info.kinds[i].levels == ktx.levels);
        }
        // Each layer over its own extent, exactly what the export's decoding gives.
        const Material want = decoded_material(m, ktx);
        for (std::size_t l = 0; l < 3; ++l) {
            CHECK(back.layers[l].height == m.layers[l].height);
            REQUIRE(back.layers[l].extent == m.layers[l].extent);
            for (int c = 0; c < m.channels(); ++c) {
                const auto got = back.layers[l].plane(Channel(c));
                const auto ref = want.layers[l].plane(Channel(c));
                REQUIRE(std::equal(got.begin(), got.end(), ref.begin(), ref.end()));
            }
        }
    }
}

TEST_CASE("gltf load: a Lafortune asset's per-component ranges load back into its decoding") {
    // The specular and lobe planes map each component from its own range: the extension lists
    // one offset and one scale per component, and the loader applies each to its own.
    const Material m = test_asset::smooth_material(16, 12, BrdfModel::Lafortune, 3);
    const fs::path dir = scratch_dir("gltf_load", "lafortune");
    const MaterialKtx2 ktx = export_material_ktx2(m, Compression::Astc6x6);
    const fs::path file = write_asset(m, ktx, dir / "astc6x6");
    const nlohmann::json g = nlohmann::json::parse(read_bytes(file));
    const nlohmann::json& planes =
        g["materials"][0]["extensions"][std::string(kGltfExtension)]["planes"];
    // (The specular components all start at 0, so their offsets are one number.)
    REQUIRE(planes["specular"]["scale"].is_array());
    CHECK(planes["specular"]["scale"].size() == 4);
    CHECK((planes["lobe"]["scale"].is_number() || planes["lobe"]["scale"].size() == 3));
    CHECK(planes["colour"]["scale"].is_number());
    const Material back = load_material_gltf(file);
    const Material want = decoded_material(m, ktx);
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        for (int c = 0; c < m.channels(); ++c) {
            INFO("layer " << l << " channel " << channel_name(Channel(c)));
            const auto got = back.layers[l].plane(Channel(c));
            const auto ref = want.layers[l].plane(Channel(c));
            REQUIRE(std::equal(got.begin(), got.end(), ref.begin(), ref.end()));
        }
    // The decoding is close to the material's own values in each component's units: the
    // exponent's steps are a share of its range, not of the albedos'.
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const auto ks = back.layers[l].plane(Channel::KsG), ks0 = m.layers[l].plane(Channel::KsG);
        for (std::size_t t = 0; t < ks.size(); ++t) REQUIRE(std::abs(ks[t] - ks0[t]) < 0.05f);
    }
}

TEST_CASE("gltf load: an asset whose layers carry no extent holds every layer over the arrays") {
    // What export wrote before the layers carried their extents: each layer then holds the
    // arrays' extent, its own texels exactly as decoded and, beyond them, its nearest edge
    // texel (what the arrays replicate there).
    const Material m = extended_material();
    const fs::path dir = scratch_dir("gltf_load", "no_layer_extents");
    for (const Compression mode : {Compression::None, Compression::Bc}) {
        INFO(compression_name(mode));
        const MaterialKtx2 ktx = export_material_ktx2(m, mode);
        const fs::path file = write_asset(m, ktx, dir / std::string(compression_name(mode)));
        edit_gltf(file, [](nlohmann::json& e) {
            for (nlohmann::json& layer : e["layers"]) layer.erase("extent");
        });
        const Material back = load_material_gltf(file);
        CHECK(material_problem(back).empty());
        const TexelRect array = gl::texture_extent(m);
        const Material want = decoded_material(m, ktx);
        for (std::size_t l = 0; l < 3; ++l) {
            const Layer& got = back.layers[l];
            const Layer& ref = want.layers[l];
            REQUIRE(got.extent == array);
            const TexelRect& e = ref.extent;
            for (int c = 0; c < m.channels(); ++c)
                for (int y = array.y; y < array.y_end(); ++y)
                    for (int x = array.x; x < array.x_end(); ++x) {
                        const int cx = std::clamp(x, e.x, e.x_end() - 1);
                        const int cy = std::clamp(y, e.y, e.y_end() - 1);
                        const float g = got.plane(
                            Channel(c))[std::size_t((y - array.y) * array.width + (x - array.x))];
                        const float r =
                            ref.plane(Channel(c))[std::size_t((cy - e.y) * e.width + (cx - e.x))];
                        if (x == cx && y == cy) {
                            REQUIRE(g == r);
                        } else if (c != int(Channel::A) && c != int(Channel::Nx) &&
                                   c != int(Channel::Ny)) {
                            // Replicated edges pass through compression as texels of their
                            // own blocks: close to the edge texel, not equal to it.
                            REQUIRE(std::abs(g - r) < 0.1f);
                        }
                    }
        }
    }
}

TEST_CASE("gltf load: damaged and foreign assets are one line naming the file") {
    const Material m = test_asset::smooth_material(12, 9, BrdfModel::Diffuse, 3);
    const MaterialKtx2 ktx = export_material_ktx2(m, Compression::Bc);
    const fs::path dir = scratch_dir("gltf_load", "refusals");
    int n = 0;
    // A fresh copy of the asset for each case.
    const auto fresh = [&] { return write_asset(m, ktx, dir / std::to_string(++n)); };
    const auto check = [](const std::string& problem, const fs::path& named,
                          const std::string& text) {
        INFO(problem);
        CHECK(problem.rfind(named.string() + ": ", 0) == 0);
        CHECK(problem.find('\n') == std::string::npos);
        CHECK_THAT(problem, Catch::Contains(text));
    };
    {
        const fs::path f = fresh();
        REQUIRE(refusal(f).empty());
    }
    {
        const fs::path f = fresh();
        check(refusal(f.parent_path() / "absent.gltf"), f.parent_path() / "absent.gltf",
              "no such file");
    }
    for (const char* uri : {"../colour.ktx2", "/tmp/colour.ktx2", "file:colour.ktx2",
                            "sub/../../colour.ktx2", "colour%2Ektx2"}) {
        const fs::path f = fresh();
        edit_gltf(f, [&](nlohmann::json& e) { e["planes"]["colour"]["uri"] = uri; });
        check(refusal(f), f, "planes.colour.uri");
    }
    {
        // A symbolic link out of the folder is refused like a `..`.
        const fs::path f = fresh();
        fs::create_directory_symlink(dir, f.parent_path() / "up");
        edit_gltf(f, [](nlohmann::json& e) { e["planes"]["colour"]["uri"] = "up/1/colour.ktx2"; });
        check(refusal(f), f, "leads outside the .gltf's folder");
    }
    {
        const fs::path f = fresh();
        fs::remove(f.parent_path() / "normal.ktx2");
        check(refusal(f), f.parent_path() / "normal.ktx2", "no such file");
    }
    {
        const fs::path f = fresh();
        const fs::path k = f.parent_path() / "attenuation.ktx2";
        const std::string bytes = read_bytes(k);
        write_bytes(k, bytes.substr(0, bytes.size() - 3));
        check(refusal(f), k, "truncated");
    }
    {
        // A valid KTX2 file of another kind in the place of this one.
        const fs::path f = fresh();
        fs::copy_file(f.parent_path() / "colour.ktx2", f.parent_path() / "normal.ktx2",
                      fs::copy_options::overwrite_existing);
        check(refusal(f), f.parent_path() / "normal.ktx2", "the .gltf says bc5");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["planes"]["normal"]["format"] = "bc4"; });
        check(refusal(f), f, "holds fewer than the kind's 2 components");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["layers"].erase(1); });
        check(refusal(f), f.parent_path() / "colour.ktx2", "3 layers of 12x9 (the .gltf says 2");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["layers"][1]["height"] = 5.0; });
        check(refusal(f), f, "heights must strictly decrease");
    }
    {
        // Per-component offsets and scales: one per component of the kind.
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["planes"]["normal"]["scale"] = {1.0, 1.0, 1.0}; });
        check(refusal(f), f, "planes.normal.scale is an array of 3, not one per component (2)");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["planes"]["normal"]["scale"] = {1.0, -1.0}; });
        check(refusal(f), f, "the scale must be positive");
    }
    {
        // The layers' extents: four integers, inside the arrays, holding the window.
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["layers"][1]["extent"] = {0, 0, 12}; });
        check(refusal(f), f, "layers[1].extent is not an array of 4");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["layers"][0]["extent"] = {0, 0, 13, 9}; });
        check(refusal(f), f, "layers[0].extent[2] is not an integer in [1, 12]");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["layers"][2]["extent"] = {0, 0, 11, 9}; });
        check(refusal(f), f, "layers[2].extent does not contain the window");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["version"] = 2; });
        check(refusal(f), f, "version 2");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["planes"].erase("radiance"); });
        check(refusal(f), f, "planes has no \"radiance\"");
    }
    {
        const fs::path f = fresh();
        edit_gltf(f, [](nlohmann::json& e) { e["planes"]["lobe"] = e["planes"]["colour"]; });
        check(refusal(f), f, "planes.lobe is not a kind of a diffuse material");
    }
    {
        const fs::path f = fresh();
        nlohmann::json g = nlohmann::json::parse(read_bytes(f));
        g["materials"][0].erase("extensions");
        write_bytes(f, g.dump());
        check(refusal(f), f, "no material carries the LVST_layered_material extension");
    }
    {
        const fs::path f = fresh();
        write_bytes(f, "{\"asset\": ");
        check(refusal(f), f, "not a glTF 2.0 asset");
    }
}

TEST_CASE("gltf load cli: info reads an exported asset and names each kind's format") {
    const fs::path dir = scratch_dir("gltf_load", "info");
    // Written in process (what export writes but its fallback PNG): export's own run compares
    // hundreds of CPU renders, which this case does not need.
    const Material m = test_asset::smooth_material(12, 8, BrdfModel::Diffuse, 3);
    const fs::path out = dir / "asset";
    write_asset(m, export_material_ktx2(m, Compression::Bc), out);
    const Run r = lvst_run("info " + quoted(out / "material.gltf"), dir / "info.txt");
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("(glTF 2.0"));
    CHECK_THAT(r.output, Catch::Contains("size       12 x 8 texels"));
    CHECK_THAT(r.output, Catch::Contains("layers     3"));
    for (const char* line :
         {"colour:      bc1", "attenuation: bc4", "normal:      bc5", "radiance:    bc4"})
        CHECK_THAT(r.output, Catch::Contains(line));
}

TEST_CASE("gltf load: a .glb loads to exactly the material of the .gltf of the same export") {
    const Material m = extended_material();
    const MaterialKtx2 ktx = export_material_ktx2(m, Compression::Bc);
    const fs::path dir = scratch_dir("gltf_load", "glb");
    GltfMaterialInfo text_info, binary_info;
    const Material text = load_material_gltf(write_asset(m, ktx, dir / "gltf"), &text_info);
    const fs::path glb = write_glb(m, ktx, dir / "glb");
    const Material binary = load_material_gltf(glb, &binary_info);
    // Same input, same bytes.
    CHECK(material_glb(m, ktx, {0x89, 'P', 'N', 'G'}) == byte_vector(glb));
    CHECK(binary.width == text.width);
    CHECK(binary.height == text.height);
    CHECK(binary.brdf == text.brdf);
    CHECK(binary.tileable == text.tileable);
    CHECK(binary.transmittance == text.transmittance);
    CHECK(binary.surface_height == text.surface_height);
    CHECK(binary.shadow_correlation == text.shadow_correlation);
    CHECK(binary.phase_weight == text.phase_weight);
    CHECK(binary.slope_variance == text.slope_variance);
    REQUIRE(binary.layer_count() == text.layer_count());
    for (std::size_t l = 0; l < text.layers.size(); ++l) {
        CHECK(binary.layers[l].height == text.layers[l].height);
        CHECK(binary.layers[l].extent == text.layers[l].extent);
        for (int c = 0; c < m.channels(); ++c) {
            const auto a = binary.layers[l].plane(Channel(c));
            const auto b = text.layers[l].plane(Channel(c));
            REQUIRE(std::vector<float>(a.begin(), a.end()) ==
                    std::vector<float>(b.begin(), b.end()));
        }
    }
    CHECK(binary_info.extent == text_info.extent);
    REQUIRE(binary_info.kinds.size() == text_info.kinds.size());
    for (std::size_t i = 0; i < text_info.kinds.size(); ++i) {
        CHECK(text_info.kinds[i].buffer_view == -1);
        CHECK(binary_info.kinds[i].buffer_view >= 0);
        CHECK(binary_info.kinds[i].uri.empty());
        CHECK(binary_info.kinds[i].file_bytes == text_info.kinds[i].file_bytes);
        CHECK(binary_info.kinds[i].stored.format == text_info.kinds[i].stored.format);
    }
    // The .glb is self-contained: nothing beside it is read.
    CHECK(std::distance(fs::directory_iterator(dir / "glb"), fs::directory_iterator()) == 1);
}

TEST_CASE("gltf load: a damaged .glb is one line naming the file") {
    const Material m = test_asset::smooth_material(12, 9, BrdfModel::Diffuse, 3);
    const MaterialKtx2 ktx = export_material_ktx2(m, Compression::Bc);
    const fs::path dir = scratch_dir("gltf_load", "glb_refusals");
    const fs::path good = write_glb(m, ktx, dir / "good");
    REQUIRE(refusal(good).empty());
    const std::vector<std::uint8_t> bytes = byte_vector(good);
    int n = 0;
    const auto write = [&](const std::vector<std::uint8_t>& b) {
        const fs::path f = dir / ("bad" + std::to_string(++n) + ".glb");
        write_bytes(f, std::string(b.begin(), b.end()));
        return f;
    };
    const auto check = [](const fs::path& f, const std::string& text) {
        const std::string problem = refusal(f);
        INFO(problem);
        CHECK(problem.rfind(f.string() + ": ", 0) == 0);
        CHECK(problem.find('\n') == std::string::npos);
        CHECK_THAT(problem, Catch::Contains(text));
    };
    // Truncated: in the header, in the JSON chunk, in the binary chunk, by its last word.
    for (const std::size_t keep :
         {std::size_t(8), std::size_t(30), bytes.size() / 2, bytes.size() - 4})
        check(write(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep))),
              "not a glTF 2.0 binary (.glb)");
    const test_asset::GlbParts parts = test_asset::split_glb(bytes);
    const nlohmann::json& planes =
        parts.json["materials"][0]["extensions"][std::string(kGltfExtension)]["planes"];
    const int colour = planes["colour"]["bufferView"];
    {
        // A buffer view that runs past its buffer.
        test_asset::GlbParts p = parts;
        p.json["bufferViews"][std::size_t(colour)]["byteLength"] =
            int(p.json["bufferViews"][std::size_t(colour)]["byteLength"]) + 1000000;
        check(write(test_asset::join_glb(p)),
              "bufferViews[" + std::to_string(colour) + "] (offset");
    }
    {
        // A plane naming a buffer view that does not exist.
        test_asset::GlbParts p = parts;
        p.json["materials"][0]["extensions"][std::string(kGltfExtension)]["planes"]["colour"]
              ["bufferView"] = 99;
        check(write(test_asset::join_glb(p)), "planes.colour.bufferView is not an integer in");
    }
    {
        // A plane naming the fallback image's view: no KTX2 file there.
        test_asset::GlbParts p = parts;
        p.json["materials"][0]["extensions"][std::string(kGltfExtension)]["planes"]["normal"]
              ["bufferView"] = int(parts.json["images"][0]["bufferView"]);
        check(write(test_asset::join_glb(p)), "planes.normal (bufferView");
    }
    {
        // The other kind's file in its place.
        test_asset::GlbParts p = parts;
        p.json["materials"][0]["extensions"][std::string(kGltfExtension)]["planes"]["normal"]
              ["bufferView"] = colour;
        check(write(test_asset::join_glb(p)), "(the extension says bc5)");
    }
    {
        // Both a URI and a buffer view.
        test_asset::GlbParts p = parts;
        p.json["materials"][0]["extensions"][std::string(kGltfExtension)]["planes"]["colour"]
              ["uri"] = "colour.ktx2";
        check(write(test_asset::join_glb(p)), "has both of \"uri\" and \"bufferView\"");
    }
}

TEST_CASE("gltf load cli: info reads a .glb and names each kind's buffer view") {
    const fs::path dir = scratch_dir("gltf_load", "info_glb");
    const Material m = test_asset::smooth_material(12, 8, BrdfModel::Diffuse, 3);
    const fs::path glb = write_glb(m, export_material_ktx2(m, Compression::Bc), dir / "asset");
    const Run r = lvst_run("info " + quoted(glb), dir / "info.txt");
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("(glTF 2.0"));
    CHECK_THAT(r.output, Catch::Contains("size       12 x 8 texels"));
    CHECK_THAT(r.output, Catch::Contains("layers     3"));
    CHECK_THAT(r.output, Catch::Contains("colour:      bc1"));
    CHECK_THAT(r.output, Catch::Contains("(bufferView "));
}
