// The GPU formats' codecs (block_codec.hpp) and the KTX2 writer's layout (ktx2_file.hpp): every
// format decodes what it encoded within a bound that follows from how the format stores values,
// and the file puts levels, descriptor and key/value data where the KTX 2.0 specification does.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

#include <lvst/asset/block_codec.hpp>
#include <lvst/asset/ktx2_file.hpp>

#include "asset/asset_test_support.hpp"

using namespace lvst;
using namespace lvst::asset;

namespace {

constexpr int kW = 37, kH = 29;  // no multiple of 4, 6 or 8: partial blocks at the edges

// A gradient in each component (spanning [0.05, 0.95] over the image, different directions).
std::vector<float> gradient(int comps) {
    std::vector<float> v(std::size_t(kW * kH * comps));
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (int c = 0; c < comps; ++c) {
                const float u = c == 0   ? float(x) / (kW - 1)
                                : c == 1 ? float(y) / (kH - 1)
                                         : float(x + y) / (kW + kH - 2);
                v[std::size_t((y * kW + x) * comps + c)] = 0.05f + 0.9f * u;
            }
    return v;
}

struct Error {
    double rmse = 0, max = 0;
};
Error error_of(const std::vector<float>& a, const std::vector<float>& b) {
    Error e;
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double d = std::abs(double(a[i]) - double(b[i]));
        sum += d * d;
        e.max = std::max(e.max, d);
    }
    e.rmse = std::sqrt(sum / double(a.size()));
    return e;
}

}  // namespace

TEST_CASE("ktx2 export codecs: uncompressed formats round within their quantisation step") {
    for (const int comps : {1, 2, 3}) {
        const std::vector<float> v = gradient(comps);
        const GpuFormat half = comps == 1   ? GpuFormat::R16F
                               : comps == 2 ? GpuFormat::RG16F
                                            : GpuFormat::RGBA16F;
        const GpuFormat unorm = comps == 1   ? GpuFormat::R8
                                : comps == 2 ? GpuFormat::RG8
                                             : GpuFormat::RGBA8;
        // Half floats: 11 significant bits, a relative rounding error of at most 2^-11.
        const auto hb = encode_image(half, kW, kH, comps, v);
        REQUIRE(hb.size() == std::size_t(kW * kH) * std::size_t(format_info(half).block_bytes));
        const std::vector<float> hd = decode_image(half, kW, kH, comps, hb);
        for (std::size_t i = 0; i < v.size(); ++i)
            REQUIRE(std::abs(hd[i] - v[i]) <= std::ldexp(std::abs(v[i]), -11));
        // 8-bit UNORM: the nearest of 256 steps, at most half a step off.
        const std::vector<float> ud =
            decode_image(unorm, kW, kH, comps, encode_image(unorm, kW, kH, comps, v));
        CHECK(error_of(v, ud).max <= 0.5 / 255 + 1e-6);
    }
}

// Block formats on gradients: within a block the values span little (at most 0.9 * 7 / 28 for an
// 8x8 block), and every format here interpolates between two endpoints per block (or per
// partition for ASTC), so the error is a fraction of that span plus the endpoints' rounding.
// The bounds (measured values about 2/3 of them): BC4/BC5 store 8 levels between 8-bit
// endpoints per component: half of a step of span/7 plus half of 1/255. BC1 (and BC3's colour)
// put a block's colours on one line in RGB; here red grows with x and green with y, so a
// block's colours fill a plane and the distance to the best line, up to the smaller span
// (0.075 over 4 texels) gives about 0.02 RMS. ASTC quantises weights and endpoints more coarsely
// as the block grows (8, 3.56, 2 bits per texel) but may split a block into partitions. ASTC
// HDR spends part of a block on its floating-point endpoints, so the same gradient comes back
// less closely than with LDR at its size (1.1-1.6x the RMSE measured; the bounds are 1.5x what
// HDR measured). A decoder that read the wrong component or the wrong block order is off by
// far more (up to 0.9).
TEST_CASE("ktx2 export codecs: block formats decode a gradient within their stated bound") {
    struct Case {
        GpuFormat format;
        int comps;
        double rmse, max;
    };
    const Case cases[] = {
        {GpuFormat::BC4, 1, 0.004, 0.012},        {GpuFormat::BC5, 2, 0.004, 0.012},
        {GpuFormat::BC1, 3, 0.03, 0.08},          {GpuFormat::BC3, 3, 0.03, 0.08},
        {GpuFormat::Astc4x4, 1, 0.004, 0.015},    {GpuFormat::Astc4x4, 3, 0.012, 0.035},
        {GpuFormat::Astc6x6, 2, 0.007, 0.055},    {GpuFormat::Astc8x8, 3, 0.025, 0.09},
        {GpuFormat::Astc4x4Hdr, 1, 0.002, 0.006}, {GpuFormat::Astc4x4Hdr, 3, 0.016, 0.085},
        {GpuFormat::Astc6x6Hdr, 2, 0.01, 0.056},  {GpuFormat::Astc8x8Hdr, 3, 0.03, 0.135},
    };
    for (const Case& c : cases) {
        INFO(format_info(c.format).name << " with " << c.comps << " components");
        const std::vector<float> v = gradient(c.comps);
        const auto bytes = encode_image(c.format, kW, kH, c.comps, v);
        REQUIRE(bytes.size() == image_bytes(c.format, kW, kH));
        const Error e = error_of(v, decode_image(c.format, kW, kH, c.comps, bytes));
        INFO("rmse " << e.rmse << " max " << e.max);
        CHECK(e.rmse <= c.rmse);
        CHECK(e.max <= c.max);
    }
}

TEST_CASE("ktx2 export writer: header, level order and alignment, descriptor, sorted keys") {
    Ktx2Texture t;
    t.format = GpuFormat::BC4;
    t.width = 9;
    t.height = 5;
    t.layers = 3;
    for (int l = 0; l < 4; ++l) {
        const int w = std::max(1, 9 >> l), h = std::max(1, 5 >> l);
        t.levels.emplace_back(image_bytes(t.format, w, h) * 3, std::uint8_t(l + 1));
    }
    t.key_values = {{"LVSTmaterial", "{\"format\":\"bc4\",\"heights\":[0,1,2]}"},
                    {"KTXwriter", "lvst test"},
                    {"KTXorientation", "rd"}};
    const std::vector<std::uint8_t> file = encode_ktx2(t);
    const std::uint8_t id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
    REQUIRE(std::equal(id, id + 12, file.begin()));
    const test_asset::Ktx2View k = test_asset::view_ktx2(file);
    CHECK(k.vk_format == 139);
    CHECK(k.type_size == 1);
    CHECK(k.width == 9);
    CHECK(k.height == 5);
    CHECK(k.depth == 0);
    CHECK(k.layers == 3);
    CHECK(k.faces == 1);
    CHECK(k.level_count == 4);
    CHECK(k.supercompression == 0);
    CHECK(k.keys == std::vector<std::string>{"KTXorientation", "KTXwriter", "LVSTmaterial"});
    CHECK(k.material["format"] == "bc4");
    for (std::size_t l = 0; l < 4; ++l) {
        CHECK(k.level_offsets[l] % 8 == 0);  // lcm(8-byte blocks, 4)
        CHECK(std::all_of(k.levels[l].begin(), k.levels[l].end(),
                          [&](std::uint8_t b) { return b == l + 1; }));
        if (l > 0) CHECK(k.level_offsets[l] < k.level_offsets[l - 1]);  // smallest level first
    }
    // The descriptor: dfdTotalSize, basic block of 24 + 16 bytes, model BC4 (131), 4x4 blocks
    // of 8 bytes, one sample of 64 bits.
    const std::vector<std::uint32_t> dfd = data_format_descriptor(GpuFormat::BC4, false);
    REQUIRE(dfd.size() == 11);
    CHECK(dfd[0] == 44);
    CHECK((dfd[2] >> 16) == 40);
    CHECK((dfd[3] & 0xFF) == 131);
    CHECK((dfd[4] & 0xFFFF) == 0x0303);
    CHECK(dfd[5] == 8);
    CHECK(((dfd[7] >> 16) & 0xFF) == 63);
    CHECK(data_format_descriptor(GpuFormat::RG16F, false).size() == 7 + 2 * 4);

    Ktx2Texture bad = t;
    bad.levels[2].pop_back();
    CHECK_THROWS_AS(encode_ktx2(bad), std::invalid_argument);
    bad = t;
    bad.levels.resize(5, bad.levels.back());  // 9x5 has a chain of 4 levels
    CHECK_THROWS_AS(encode_ktx2(bad), std::invalid_argument);
}
