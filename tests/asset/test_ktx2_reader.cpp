// The KTX2 reader (decode_ktx2, ktx2_file.hpp): it gives back what encode_ktx2 wrote for every
// GpuFormat, and refuses every truncation and every damaged header, index or descriptor with
// a Ktx2Error (bounds are checked before each read: a finding here would be a crash or an
// out-of-bounds read, which the sanitizer run of this suite reports).
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <lvst/asset/ktx2_file.hpp>

using namespace lvst;
using namespace lvst::asset;

namespace {

constexpr GpuFormat kAllFormats[] = {
    GpuFormat::R16F,    GpuFormat::RG16F,      GpuFormat::RGBA16F,    GpuFormat::R8,
    GpuFormat::RG8,     GpuFormat::RGBA8,      GpuFormat::BC1,        GpuFormat::BC3,
    GpuFormat::BC4,     GpuFormat::BC5,        GpuFormat::Astc4x4,    GpuFormat::Astc6x6,
    GpuFormat::Astc8x8, GpuFormat::Astc4x4Hdr, GpuFormat::Astc6x6Hdr, GpuFormat::Astc8x8Hdr};

// A texture of `f` whose bytes are all distinct from level to level (a reader that took bytes
// from the wrong place would not give them back), with `levels` levels of `layers` layers.
Ktx2Texture texture(GpuFormat f, int width, int height, int layers, int levels, bool colour) {
    Ktx2Texture t;
    t.format = f;
    t.width = width;
    t.height = height;
    t.layers = layers;
    t.colour = colour;
    std::uint32_t state = 12345u + std::uint32_t(f);
    for (int l = 0; l < levels; ++l) {
        std::vector<std::uint8_t> bytes(
            image_bytes(f, std::max(1, width >> l), std::max(1, height >> l)) *
            std::size_t(layers));
        for (auto& b : bytes) {
            state = state * 1664525u + 1013904223u;
            b = std::uint8_t(state >> 24);
        }
        t.levels.push_back(std::move(bytes));
    }
    t.key_values = {{"KTXorientation", "rd"},
                    {"LVSTmaterial", "{\"kind\":\"colour\"}"},
                    {"KTXwriter", "lvst test"}};
    return t;
}

// The problem decode_ktx2 reports, or "" when it accepts the bytes.
std::string refusal(const std::vector<std::uint8_t>& bytes) {
    try {
        decode_ktx2(bytes);
    } catch (const Ktx2Error& e) {
        return e.what();
    }
    return {};
}

void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

std::uint32_t get32(const std::vector<std::uint8_t>& b, std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(b[at + std::size_t(i)]) << (8 * i);
    return v;
}

}  // namespace

TEST_CASE("ktx2 reader: decode_ktx2 gives back what encode_ktx2 wrote, for every format") {
    for (const GpuFormat f : kAllFormats)
        for (const bool colour : {false, true}) {
            INFO(format_info(f).name << (colour ? " colour" : " data"));
            // 13 x 7: partial blocks of every block size, a full chain of 4 levels, and one of 2.
            for (const int levels : {4, 2}) {
                const Ktx2Texture t = texture(f, 13, 7, 3, levels, colour);
                const Ktx2Texture back = decode_ktx2(encode_ktx2(t));
                CHECK(back.format == f);
                CHECK(back.width == 13);
                CHECK(back.height == 7);
                CHECK(back.layers == 3);
                CHECK(back.colour == colour);
                REQUIRE(back.levels.size() == t.levels.size());
                for (std::size_t l = 0; l < t.levels.size(); ++l)
                    CHECK(back.levels[l] == t.levels[l]);
                // In file order, which is sorted by key.
                const std::vector<std::pair<std::string, std::string>> sorted = {
                    {"KTXorientation", "rd"},
                    {"KTXwriter", "lvst test"},
                    {"LVSTmaterial", "{\"kind\":\"colour\"}"}};
                CHECK(back.key_values == sorted);
            }
        }
    // A single layer, a single texel, no key/value data.
    Ktx2Texture one = texture(GpuFormat::BC4, 1, 1, 1, 1, false);
    one.key_values.clear();
    const Ktx2Texture back = decode_ktx2(encode_ktx2(one));
    CHECK(back.levels == one.levels);
    CHECK(back.key_values.empty());
}

// One case (one process: most of a case's time here is the process's start), three sections.
TEST_CASE("ktx2 reader: truncations, damage and what lvst does not write are refused") {
    SECTION("every truncation") {
        for (const GpuFormat f : {GpuFormat::BC1, GpuFormat::RGBA16F, GpuFormat::Astc6x6}) {
            const std::vector<std::uint8_t> file = encode_ktx2(texture(f, 9, 5, 2, 3, true));
            for (std::size_t n = 0; n < file.size(); ++n) {
                const std::vector<std::uint8_t> cut(file.begin(), file.begin() + std::ptrdiff_t(n));
                INFO(format_info(f).name << " cut to " << n << " of " << file.size() << " bytes");
                REQUIRE_FALSE(refusal(cut).empty());
            }
        }
    }
    SECTION("every bit flip before the texel data; in it, the flip is read back") {
        // 8 x 4: whole blocks, so that a flip of any bit of the width or height changes the number
        // of blocks and with it a level's length (10 -> 11 texels would keep 3 blocks a row).
        const Ktx2Texture t = texture(GpuFormat::BC5, 8, 4, 2, 2, false);
        const std::vector<std::uint8_t> file = encode_ktx2(t);
        const std::size_t dfd_end = get32(file, 48) + get32(file, 52);
        const std::size_t kvd_offset = get32(file, 56), kvd_end = kvd_offset + get32(file, 60);
        std::size_t refused_in_kvd = 0, kvd_bits = 0;
        for (std::size_t byte = 0; byte < file.size(); ++byte)
            for (int bit = 0; bit < 8; ++bit) {
                std::vector<std::uint8_t> damaged = file;
                damaged[byte] ^= std::uint8_t(1u << bit);
                INFO("byte " << byte << " bit " << bit);
                const std::string problem = refusal(damaged);
                // Primaries: 0 (unspecified) and 1 (BT.709) are both what lvst writes; the flip of
                // that one bit reads back as the other colour flag.
                const bool primaries_bit = byte == std::size_t(get32(file, 48)) + 13 && bit == 0;
                if (byte < dfd_end && !primaries_bit) {
                    REQUIRE_FALSE(problem.empty());
                } else if (byte >= kvd_offset && byte < kvd_end) {
                    // A flip in a key or value changes text, not structure; one in a length or a
                    // terminating NUL is refused or reads other text. Either way, no crash.
                    ++kvd_bits;
                    refused_in_kvd += !problem.empty();
                } else if (byte >= kvd_end) {
                    // Texel data: accepted, and read back with the flip where it was.
                    REQUIRE(problem.empty());
                    const Ktx2Texture back = decode_ktx2(damaged);
                    std::size_t changed = 0;
                    for (std::size_t l = 0; l < back.levels.size(); ++l)
                        for (std::size_t i = 0; i < back.levels[l].size(); ++i)
                            changed += back.levels[l][i] != t.levels[l][i];
                    REQUIRE(changed <= 1);  // the padding between levels holds no texel
                }
            }
        CHECK(kvd_bits > 0);
        CHECK(refused_in_kvd > 0);
    }
    SECTION("what lvst does not write, by name") {
        const std::vector<std::uint8_t> file =
            encode_ktx2(texture(GpuFormat::BC1, 8, 8, 2, 2, true));
        REQUIRE(refusal(file).empty());
        const auto with = [&](std::size_t at, std::uint32_t v) {
            std::vector<std::uint8_t> b = file;
            put32(b, at, v);
            return refusal(b);
        };
        CHECK_THAT(with(12, 145), Catch::Contains("vkFormat 145 is not one lvst writes"));  // BC7
        CHECK_THAT(with(12, 132), Catch::Contains("vkFormat 132"));  // BC1 sRGB
        CHECK_THAT(with(36, 6), Catch::Contains("no cube maps"));
        CHECK_THAT(with(28, 4), Catch::Contains("3D texture"));
        CHECK_THAT(with(40, 0), Catch::Contains("levelCount 0"));
        CHECK_THAT(with(40, 5), Catch::Contains("exceeds the 4 levels"));
        CHECK_THAT(with(44, 2), Catch::Contains("supercompression scheme 2"));  // Zstandard
        CHECK_THAT(with(20, 100000), Catch::Contains("1 to 65536 texels"));
        CHECK_THAT(with(32, 3), Catch::Contains("3 layers of 8x8 bc1 take"));
        // The transfer function byte of the descriptor's colour model word: sRGB (2).
        const std::size_t dfd = get32(file, 48);
        CHECK_THAT(with(dfd + 12, (get32(file, dfd + 12) & ~0xFF0000u) | (2u << 16)),
                   Catch::Contains("transfer function 2 is not linear"));
        CHECK_THAT(refusal({}), Catch::Contains("not a KTX 2.0 file"));
        const std::vector<std::uint8_t> png = {0x89, 'P',  'N', 'G', '\r', '\n',
                                               0x1A, '\n', 0,   0,   0,    13};
        CHECK_THAT(refusal(png), Catch::Contains("not a KTX 2.0 file"));
    }
}
