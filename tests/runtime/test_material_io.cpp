// The .lvst folder format (docs/format.md).
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <chrono>
#include <cstdio>
#include <thread>
#include <fstream>
#include <random>
#include <cstring>
#include <limits>

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/image_file.hpp>
#include <lvst/runtime/half_float.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

using namespace lvst;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
    const fs::path dir = fs::path(LVST_TEST_TMP) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

Material sample_material(BrdfModel brdf) {
    const std::vector<float> heights{2.5f, 0.75f, -1.f};
    Material m = Material::create(13, 7, brdf, heights, true);
    float v = 0.f;
    for (auto& layer : m.layers)
        for (int c = 0; c < m.channels(); ++c)
            for (auto& x : layer.planes[c]) {
                v += 0.618034f;
                const float u = v - std::floor(v);
                const auto ch = static_cast<Channel>(c);
                x = (ch == Channel::Nx || ch == Channel::Ny) ? 0.6f * (u - 0.5f)
                    : ch == Channel::K                      ? 1.f + 50.f * u
                                                            : u;
            }
    auto a = m.layers.back().plane(Channel::A);
    std::fill(a.begin(), a.end(), 0.f);
    m.fit.source = "unit test";
    m.fit.rmse = 0.01;
    return m;
}

std::string read_bytes(const fs::path& file) {
    std::string bytes(fs::file_size(file), '\0');
    std::ifstream(file, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
}

bool same_bits(const Material& a, const Material& b) {
    if (a.width != b.width || a.height != b.height || a.tileable != b.tileable ||
        a.brdf != b.brdf || a.layers.size() != b.layers.size())
        return false;
    for (std::size_t l = 0; l < a.layers.size(); ++l) {
        if (a.layers[l].height != b.layers[l].height) return false;
        if (a.layers[l].planes != b.layers[l].planes) return false;
    }
    return true;
}

}  // namespace

TEST_CASE("lvst files round-trip bit-exactly", "[io]") {
    for (auto brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const fs::path dir = scratch("roundtrip");
        Material m = sample_material(brdf);
        quantize_to_half(m);  // what the file stores
        write_material(m, dir / "m.lvst");
        const Material back = read_material(dir / "m.lvst");
        REQUIRE(same_bits(m, back));
        REQUIRE(back.fit.source == "unit test");
        // And a second generation is identical again.
        write_material(back, dir / "m2.lvst");
        REQUIRE(same_bits(back, read_material(dir / "m2.lvst")));
    }
}

TEST_CASE("writing stores half floats: values differ by at most half precision", "[io]") {
    const fs::path dir = scratch("half");
    const Material m = sample_material(BrdfModel::Lafortune);
    write_material(m, dir / "m.lvst");
    const Material back = read_material(dir / "m.lvst");
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        for (int c = 0; c < m.channels(); ++c)
            for (std::size_t t = 0; t < m.texel_count(); ++t) {
                const float x = m.layers[l].planes[c][t];
                // Half has an 11-bit significand: relative error <= 2^-11.
                REQUIRE(std::abs(back.layers[l].planes[c][t] - x) <=
                        std::abs(x) * (1.f / 2048.f) + 1e-7f);
            }
}

TEST_CASE("a failed write leaves the existing material untouched", "[io]") {
    const fs::path dir = scratch("atomic");
    Material good = sample_material(BrdfModel::Diffuse);
    quantize_to_half(good);
    write_material(good, dir / "m.lvst");
    Material bad = good;
    bad.layers[0].plane(Channel::KdR)[3] = std::nanf("");
    REQUIRE_THROWS_AS(write_material(bad, dir / "m.lvst"), InputError);
    REQUIRE(same_bits(good, read_material(dir / "m.lvst")));
    // No temporary folders are left behind.
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
    REQUIRE(entries == 1);
}

TEST_CASE("writing refuses to replace a folder that is not a material", "[io]") {
    const fs::path dir = scratch("refuse");
    fs::create_directories(dir / "photos");
    std::ofstream(dir / "photos" / "keep.txt") << "precious";
    REQUIRE_THROWS_AS(write_material(sample_material(BrdfModel::Diffuse), dir / "photos"),
                      InputError);
    REQUIRE(fs::exists(dir / "photos" / "keep.txt"));
}

TEST_CASE("a folder or a FIFO in place of a material's file is named as such, and read "
          "without waiting",
          "[io]") {
    const fs::path dir = scratch("io_not_a_file");
    const Material m = sample_material(BrdfModel::Diffuse);
    for (const char* name : {"layer_00.exr", "material.json"}) {
        for (const bool fifo : {false, true}) {
            const fs::path folder = dir / (std::string(fifo ? "fifo_" : "folder_") + name);
            write_material(m, folder);
            fs::remove(folder / name);
            if (fifo)
                REQUIRE(::mkfifo((folder / name).c_str(), 0600) == 0);  // opening it blocked
            else
                fs::create_directory(folder / name);
            INFO(folder / name);
            try {
                (void)read_material(folder);
                FAIL("read");
            } catch (const InputError& e) {
                const std::string what = e.what();
                CHECK(what.find((folder / name).string()) == 0);
                CHECK(what.find(fifo ? "is not a regular file (a FIFO" : "is a folder, not a file") !=
                      std::string::npos);
            }
        }
    }
}

TEST_CASE("reading rejects broken material folders with a message naming the file", "[io]") {
    const fs::path dir = scratch("broken");
    Material m = sample_material(BrdfModel::Diffuse);
    write_material(m, dir / "m.lvst");
    SECTION("missing folder") {
        REQUIRE_THROWS_WITH(read_material(dir / "nope.lvst"), Catch::Contains("nope.lvst"));
    }
    SECTION("invalid json") {
        std::ofstream(dir / "m.lvst" / "material.json") << "{ not json";
        REQUIRE_THROWS_WITH(read_material(dir / "m.lvst"),
                            Catch::Contains("material.json") && Catch::Contains("invalid JSON"));
    }
    SECTION("missing layer file") {
        fs::remove(dir / "m.lvst" / "layer_01.exr");
        REQUIRE_THROWS_WITH(read_material(dir / "m.lvst"), Catch::Contains("layer_01.exr"));
    }
    SECTION("truncated layer file") {
        const fs::path f = dir / "m.lvst" / "layer_00.exr";
        fs::resize_file(f, fs::file_size(f) / 2);
        REQUIRE_THROWS_WITH(read_material(dir / "m.lvst"), Catch::Contains("layer_00.exr"));
    }
}

namespace {

// Rewrites `file` (a layer EXR) with one more channel, `name`, holding zeros.
void add_layer_channel(const fs::path& file, const std::string& name) {
    auto in = OIIO::ImageInput::open(file.string());
    REQUIRE(in);
    OIIO::ImageSpec spec = in->spec();
    const int n = spec.nchannels;
    std::vector<float> px(std::size_t(spec.width) * spec.height * n);
    REQUIRE(in->read_image(0, 0, 0, n, OIIO::TypeDesc::FLOAT, px.data()));
    in->close();
    std::vector<float> more(std::size_t(spec.width) * spec.height * (n + 1), 0.f);
    for (std::size_t t = 0; t < std::size_t(spec.width) * spec.height; ++t)
        for (int c = 0; c < n; ++c) more[t * (n + 1) + c] = px[t * n + c];
    spec.nchannels = n + 1;
    spec.channelnames.push_back(name);
    spec.channelformats.clear();
    spec.set_format(OIIO::TypeDesc::HALF);
    auto out = OIIO::ImageOutput::create(file.string());
    REQUIRE(out);
    REQUIRE(out->open(file.string(), spec));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, more.data()));
    out->close();
}

}  // namespace

TEST_CASE("a layer EXR with a renamed channel is refused naming it", "[io]") {
    const fs::path dir = scratch("exr_layers");
    const Material m = sample_material(BrdfModel::Diffuse);
    const fs::path folder = dir / "m.lvst", layer = folder / "layer_00.exr";
    write_material(m, folder);
    // A channel that is none of the model's parameters (a renamed one: "Kd.r" for "Kd.R" in a
    // file that still holds the others) used to be read around without a word.
    SECTION("a channel that is no LVST parameter") {
        add_layer_channel(layer, "Kd.r");
        REQUIRE_THROWS_WITH(read_material(folder), Catch::Contains("layer_00.exr") &&
                                                       Catch::Contains("unexpected channel 'Kd.r'"));
    }
    SECTION("a channel of a richer model is read around (a Lafortune layer read as diffuse)") {
        add_layer_channel(layer, "Ks.R");
        CHECK_NOTHROW(read_material(folder));
    }
}

TEST_CASE("material.json of the wrong shape or with numbers out of range is an InputError",
          "[io]") {
    const fs::path dir = scratch("shape");
    write_material(sample_material(BrdfModel::Diffuse), dir / "m.lvst");
    const fs::path json_file = dir / "m.lvst" / "material.json";
    nlohmann::json doc;
    std::ifstream(json_file) >> doc;
    REQUIRE_NOTHROW(read_material(dir / "m.lvst"));
    const auto rejects = [&](const std::string& text, const std::string& message) {
        std::ofstream(json_file, std::ios::trunc) << text;
        REQUIRE_THROWS_AS(read_material(dir / "m.lvst"), InputError);
        REQUIRE_THROWS_WITH(read_material(dir / "m.lvst"),
                            Catch::Contains("material.json") && Catch::Contains(message));
    };
    const auto with = [&](const nlohmann::json::json_pointer& at, const nlohmann::json& value) {
        nlohmann::json changed = doc;
        changed[at] = value;
        return changed.dump();
    };
    using ptr = nlohmann::json::json_pointer;
    SECTION("not an object") {
        rejects("1", "not a JSON object");
        rejects("[" + doc.dump() + "]", "not a JSON object");
        rejects(with(ptr("/format"), 5), "field 'format'");
    }
    SECTION("integers that do not fit, or are not integers") {
        // 2^32 + 13 once read as the window's 13 texels through a plain cast.
        rejects(with(ptr("/width"), 4294967309ull), "field 'width'");
        rejects(with(ptr("/width"), 1e20), "field 'width'");
        rejects(with(ptr("/height"), 7.5), "field 'height'");
        rejects(with(ptr("/height"), -7), "field 'height'");
        rejects(with(ptr("/version"), 0), "field 'version'");
        rejects(with(ptr("/version"), 2.5), "field 'version'");
    }
    SECTION("a fit record of the wrong types") {
        rejects(with(ptr("/fit/source"), 5), "field 'fit.source'");
        rejects(with(ptr("/fit/rmse"), "low"), "field 'fit.rmse'");
        rejects(with(ptr("/fit/samples"), -1), "field 'fit.samples'");
        rejects(with(ptr("/fit/samples"), 1.5), "field 'fit.samples'");
    }
}

TEST_CASE("validation rejects materials that break the model's invariants", "[io]") {
    Material m = sample_material(BrdfModel::Diffuse);
    SECTION("heights must decrease") {
        m.layers[1].height = 5.f;
        REQUIRE_THROWS_WITH(validate(m, "x"), Catch::Contains("strictly decrease"));
    }
    SECTION("bottom opaque") {
        m.layers.back().plane(Channel::A)[0] = 0.5f;
        REQUIRE_THROWS_WITH(validate(m, "x"), Catch::Contains("opaque"));
    }
    SECTION("attenuation range") {
        m.layers[0].plane(Channel::A)[0] = 1.5f;
        REQUIRE_THROWS_WITH(validate(m, "x"), Catch::Contains("attenuation"));
    }
    SECTION("plane length") {
        m.layers[0].planes[0].pop_back();
        REQUIRE_THROWS_WITH(validate(m, "x"), Catch::Contains("Kd.R"));
    }
    SECTION("slope variance range") {
        m.slope_variance = -0.1f;
        REQUIRE_THROWS_WITH(validate(m, "x"), Catch::Contains("slope variance"));
        m.slope_variance = std::numeric_limits<float>::quiet_NaN();
        REQUIRE_THROWS_WITH(validate(m, "x"), Catch::Contains("slope variance"));
    }
}

TEST_CASE("writing the same material twice gives byte-identical layer files", "[io]") {
    const fs::path dir = scratch("reproducible");
    const Material m = sample_material(BrdfModel::Lafortune);
    write_material(m, dir / "a.lvst");
    // A time stamp has one-second resolution: write the second copy in a later second.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    write_material(m, dir / "b.lvst");
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        char name[32];
        std::snprintf(name, sizeof name, "layer_%02zu.exr", l);
        const std::string bytes_a = read_bytes(dir / "a.lvst" / name);
        const std::string bytes_b = read_bytes(dir / "b.lvst" / name);
        REQUIRE(!bytes_a.empty());
        REQUIRE(bytes_a == bytes_b);  // no time stamp or other run-dependent header
    }
}

TEST_CASE("the attenuation reading round-trips, and files without it read as discrete", "[io]") {
    const fs::path dir = scratch("reading");
    Material m = sample_material(BrdfModel::Diffuse);
    m.transmittance = Transmittance::Slab;
    m.shadow_correlation = 1.5f;
    m.phase_weight = 0.75f;
    m.slope_variance = 0.125f;
    quantize_to_half(m);
    write_material(m, dir / "slab.lvst");
    const Material back = read_material(dir / "slab.lvst");
    CHECK(back.transmittance == Transmittance::Slab);
    CHECK(back.shadow_correlation == 1.5f);
    CHECK(back.phase_weight == 0.75f);
    CHECK(back.slope_variance == 0.125f);
    CHECK(same_bits(m, back));

    // A material written before the fields existed: the same file without them.
    Material old = sample_material(BrdfModel::Lafortune);
    write_material(old, dir / "old.lvst");
    nlohmann::json doc;
    std::ifstream(dir / "old.lvst" / "material.json") >> doc;
    REQUIRE(doc.at("transmittance") == "discrete");
    REQUIRE(doc.at("shadow_correlation") == 0.0);
    REQUIRE(doc.at("phase_weight") == 0.0);
    REQUIRE(doc.at("slope_variance") == 0.0);
    doc.erase("transmittance");
    doc.erase("shadow_correlation");
    doc.erase("phase_weight");
    doc.erase("slope_variance");
    std::ofstream(dir / "old.lvst" / "material.json") << doc.dump(2) << "\n";
    const Material read = read_material(dir / "old.lvst");
    CHECK(read.transmittance == Transmittance::Discrete);
    CHECK(read.shadow_correlation == 0.f);
    CHECK(read.phase_weight == 0.f);
    CHECK(read.slope_variance == 0.f);
    // ...and renders bit for bit as the material it was written from.
    quantize_to_half(old);
    for (float vt : {0.f, 60.f, 84.f}) {
        const auto dirs = DirectionPair::from_degrees(55.f, 20.f, vt, 200.f);
        CHECK(render_rectified(read, dirs, {}).rgb == render_rectified(old, dirs, {}).rgb);
    }

    doc["transmittance"] = "thick";
    std::ofstream(dir / "old.lvst" / "material.json") << doc.dump(2) << "\n";
    CHECK_THROWS_WITH(read_material(dir / "old.lvst"), Catch::Contains("transmittance"));
}

TEST_CASE("round_to_half rounds exactly as the OpenEXR files store (Imath::half)", "[io]") {
    // quantize_to_half() and the packed form must hold what a written layer holds, bit for bit.
    std::mt19937 rng(13);
    std::vector<float> values = {0.f,      -0.f,    1.f,        -1.f,     0.5f,    65504.f,
                                 65519.f,  65520.f, 1e6f,       -1e6f,    6.1e-5f, 6.0e-8f,
                                 2.9e-8f,  3.0e-8f, 1.00048828f, 1.00146484f};
    std::uniform_int_distribution<std::uint32_t> bits;
    for (int i = 0; i < 200000; ++i) {
        std::uint32_t b = bits(rng);
        // Mostly the range the parameters use, plus every exponent now and then.
        if (i % 4) b = (b & 0x807fffffu) | ((100u + b % 45u) << 23);
        float v;
        std::memcpy(&v, &b, 4);
        if (std::isfinite(v)) values.push_back(v);
    }
    for (float v : values) {
        const float ours = round_to_half(v);
        const float imath = static_cast<float>(Imath::half(v));
        std::uint32_t a, b;
        std::memcpy(&a, &ours, 4);
        std::memcpy(&b, &imath, 4);
        INFO("value " << v);
        REQUIRE(a == b);
    }
}

TEST_CASE("the writers make no folder for an output whose folder does not exist",
          "[io][output-policy]") {
    const fs::path dir = scratch("missing_parent");
    const fs::path missing = dir / "no" / "such";
    RgbImage image(2, 2);
    CHECK_THROWS_WITH(write_image(missing / "a.png", image),
                      Catch::Contains("does not exist"));
    CHECK_THROWS_AS(write_material(sample_material(BrdfModel::Diffuse), missing / "m.lvst"),
                    InputError);
    // Neither the chain nor a temporary was made.
    CHECK_FALSE(fs::exists(dir / "no"));
    CHECK(fs::is_empty(dir));
}
