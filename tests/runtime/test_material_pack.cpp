// The packed in-memory form (material_pack.hpp): exact round trips, and a status (never a
// crash, never a partly written material) for every truncated, corrupted or hostile buffer.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material_pack.hpp>

using namespace lvst;

namespace {

// A non-tileable two-BRDF-channel material with layers beyond the window and varied values.
Material sample_material(BrdfModel brdf) {
    const float heights[] = {3.f, 1.5f, 0.f};
    const TexelRect extents[] = {{-2, -1, 12, 9}, {-1, 0, 10, 7}, {0, 0, 8, 6}};
    Material m = Material::create(8, 6, brdf, heights, false, extents);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB, Channel::Ld})
            for (float& v : layer.plane(c)) v = u(rng);
        for (float& v : layer.plane(Channel::Nx)) v = 0.5f * (u(rng) - 0.5f);
        if (l + 1 < m.layers.size())
            for (float& v : layer.plane(Channel::A)) v = u(rng);
        if (brdf == BrdfModel::Lafortune)
            for (float& v : layer.plane(Channel::K)) v = 1.f + 20.f * u(rng);
    }
    return m;
}

void require_equal(const Material& a, const Material& b) {
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    REQUIRE(a.tileable == b.tileable);
    REQUIRE(a.brdf == b.brdf);
    REQUIRE(a.surface_height == b.surface_height);
    REQUIRE(a.transmittance == b.transmittance);
    REQUIRE(a.shadow_correlation == b.shadow_correlation);
    REQUIRE(a.phase_weight == b.phase_weight);
    REQUIRE(a.slope_variance == b.slope_variance);
    REQUIRE(a.layers.size() == b.layers.size());
    for (std::size_t l = 0; l < a.layers.size(); ++l) {
        REQUIRE(a.layers[l].height == b.layers[l].height);
        REQUIRE(a.layers[l].extent == b.layers[l].extent);
        for (int c = 0; c < kChannelCount; ++c)
            REQUIRE(a.layers[l].planes[c] == b.layers[l].planes[c]);
    }
}

// Rewrites the trailing FNV-1a 64 checksum of edited bytes.
void reseal(std::vector<std::uint8_t>& bytes) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i + 8 < bytes.size(); ++i) {
        h ^= bytes[i];
        h *= 0x100000001b3ull;
    }
    for (int i = 0; i < 8; ++i)
        bytes[bytes.size() - 8 + i] = static_cast<std::uint8_t>(h >> (8 * i));
}

}  // namespace

TEST_CASE("pack: a float32 round trip reproduces every value bit for bit", "[pack]") {
    for (BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        Material m = sample_material(brdf);
        if (brdf == BrdfModel::Lafortune) {
            m.surface_height = 0.75f;
            m.transmittance = Transmittance::Slab;
            m.shadow_correlation = 8.f;
            m.phase_weight = 0.5f;
            m.slope_variance = 0.25f;
        }
        const std::vector<std::uint8_t> bytes = pack_material(m, PackScalar::Float32);
        REQUIRE(bytes.size() == packed_size(m, PackScalar::Float32));
        Material back;
        std::string detail;
        REQUIRE(unpack_material(bytes, back, &detail) == PackStatus::Ok);
        require_equal(m, back);
    }
}

TEST_CASE("pack: half storage equals quantize_to_half and renders the same", "[pack]") {
    Material m = sample_material(BrdfModel::Diffuse);
    const std::vector<std::uint8_t> bytes = pack_material(m);
    REQUIRE(bytes.size() == packed_size(m));
    Material back;
    REQUIRE(unpack_material(bytes, back) == PackStatus::Ok);
    quantize_to_half(m);
    require_equal(m, back);
    const DirectionPair d{direction_from_degrees(40.f, 30.f), direction_from_degrees(60.f, 200.f)};
    REQUIRE(render_rectified(m, d, {}).rgb == render_rectified(back, d, {}).rgb);
}

TEST_CASE("pack: every truncation of a valid buffer is reported and leaves the output alone",
          "[pack]") {
    const std::vector<std::uint8_t> bytes = pack_material(sample_material(BrdfModel::Diffuse));
    Material untouched = Material::create(2, 2, BrdfModel::Diffuse, std::vector<float>{0.f}, true);
    const Material before = untouched;
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        const PackStatus s = unpack_material(std::span(bytes.data(), n), untouched);
        INFO("length " << n);
        REQUIRE(s == PackStatus::Truncated);
    }
    require_equal(untouched, before);
}

TEST_CASE("pack: corrupted bytes get a status, never a crash or a material", "[pack]") {
    const std::vector<std::uint8_t> good = pack_material(sample_material(BrdfModel::Lafortune));
    std::mt19937 rng(3);
    int rejected = 0;
    // One flipped bit anywhere: the header checks or the checksum catch every one (FNV-1a 64
    // changes with any single-bit change of its input).
    for (int trial = 0; trial < 400; ++trial) {
        std::vector<std::uint8_t> bad = good;
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, bad.size() - 1)(rng);
        bad[at] ^= static_cast<std::uint8_t>(1u << (trial % 8));
        Material out;
        const PackStatus s = unpack_material(bad, out);
        REQUIRE(s != PackStatus::Ok);
        REQUIRE(out.layers.empty());
        ++rejected;
    }
    REQUIRE(rejected == 400);
    // Random garbage with the right magic, of random lengths.
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<std::uint8_t> junk(std::uniform_int_distribution<std::size_t>(8, 4096)(rng));
        for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
        std::memcpy(junk.data(), "LVSTPACK", 8);
        Material out;
        REQUIRE(unpack_material(junk, out) != PackStatus::Ok);
    }
}

TEST_CASE("pack: hostile headers are refused before anything is allocated", "[pack]") {
    std::vector<std::uint8_t> bytes = pack_material(sample_material(BrdfModel::Diffuse));
    auto put_u32 = [&](std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) bytes[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
    };
    Material out;
    std::string detail;
    SECTION("a huge layer count") {
        put_u32(24, 0xffffffffu);
        REQUIRE(unpack_material(bytes, out, &detail) == PackStatus::BadHeader);
        REQUIRE(detail.find("layers") != std::string::npos);
    }
    SECTION("a layer extent of 4 billion texels per side") {
        put_u32(44 + 12, 0xffffffffu);
        REQUIRE(unpack_material(bytes, out, &detail) == PackStatus::BadHeader);
        REQUIRE(detail.find("layer 0") != std::string::npos);
    }
    SECTION("a newer version") {
        put_u32(8, kPackVersion + 1);
        REQUIRE(unpack_material(bytes, out) == PackStatus::UnsupportedVersion);
    }
    SECTION("not a packed material") {
        bytes[0] = 'X';
        REQUIRE(unpack_material(bytes, out) == PackStatus::NotPacked);
    }
    SECTION("bytes after the checksum") {
        bytes.push_back(0);
        REQUIRE(unpack_material(bytes, out) == PackStatus::SizeMismatch);
    }
    REQUIRE(out.layers.empty());
}

TEST_CASE("pack: a well-formed buffer of an invalid material says which invariant", "[pack]") {
    // Packing refuses invalid materials, so build the bytes of one by hand: pack a valid
    // material as float32, break the bottom layer's opacity, and fix the checksum.
    const Material m = sample_material(BrdfModel::Diffuse);
    std::vector<std::uint8_t> bytes = pack_material(m, PackScalar::Float32);
    // The first value of the bottom layer's attenuation plane.
    std::size_t at = 44 + 20 * m.layers.size();
    for (std::size_t l = 0; l + 1 < m.layers.size(); ++l)
        at += m.layers[l].texel_count() * m.channels() * 4;
    at += static_cast<std::size_t>(Channel::A) * m.layers.back().texel_count() * 4;
    const float one = 1.f;
    std::memcpy(bytes.data() + at, &one, 4);  // little-endian hosts, as everywhere this runs
    reseal(bytes);
    Material out;
    std::string detail;
    REQUIRE(unpack_material(bytes, out, &detail) == PackStatus::InvalidMaterial);
    REQUIRE(detail.find("bottom layer must be opaque") != std::string::npos);
}

TEST_CASE("pack: pack_material refuses a material that breaks an invariant", "[pack]") {
    Material m = sample_material(BrdfModel::Diffuse);
    m.layers[0].plane(Channel::A)[0] = 2.f;
    REQUIRE_THROWS_AS(pack_material(m), std::invalid_argument);
}

TEST_CASE("pack: a version 1 buffer (no slope variance) reads as one normal for every view",
          "[pack]") {
    // Version 1 is version 2 without the 4 bytes at offset 40: build one from a packed
    // material and re-seal its checksum.
    Material m = sample_material(BrdfModel::Diffuse);
    m.phase_weight = 0.5f;
    std::vector<std::uint8_t> bytes = pack_material(m, PackScalar::Float32);
    bytes.erase(bytes.begin() + 40, bytes.begin() + 44);
    bytes[8] = 1;
    reseal(bytes);
    Material back;
    std::string detail;
    REQUIRE(unpack_material(bytes, back, &detail) == PackStatus::Ok);
    CHECK(back.slope_variance == 0.f);
    require_equal(m, back);
}
