#include <lvst/asset/ktx2_file.hpp>

#include <algorithm>
#include <iterator>
#include <numeric>
#include <stdexcept>

namespace lvst::asset {

namespace {

// Khronos Data Format Specification 1.3 values.
constexpr std::uint32_t kModelRgbsda = 1, kModelBc1a = 128, kModelBc3 = 130, kModelBc4 = 131,
                        kModelBc5 = 132, kModelAstc = 162;
constexpr std::uint32_t kPrimariesUnspecified = 0, kPrimariesBt709 = 1;
constexpr std::uint32_t kTransferLinear = 1;
constexpr std::uint32_t kChannelRed = 0, kChannelGreen = 1, kChannelBlue = 2, kChannelAlpha = 15;
constexpr std::uint32_t kQualifierSigned = 0x40, kQualifierFloat = 0x80;
constexpr std::uint32_t kFloatMinusOne = 0xBF800000u, kFloatOne = 0x3F800000u;

struct Sample {
    std::uint32_t offset, bits, channel, lower, upper;
};

void put32(std::vector<std::uint8_t>& out, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}
void put64(std::vector<std::uint8_t>& out, std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}
std::size_t align_up(std::size_t v, std::size_t a) { return (v + a - 1) / a * a; }

}  // namespace

std::vector<std::uint32_t> data_format_descriptor(GpuFormat f, bool colour) {
    const GpuFormatInfo& info = format_info(f);
    std::uint32_t model = kModelRgbsda;
    std::vector<Sample> samples;
    if (!info.is_compressed) {
        const std::uint32_t bits = std::uint32_t(info.type_size) * 8;
        const std::uint32_t channels[4] = {kChannelRed, kChannelGreen, kChannelBlue, kChannelAlpha};
        for (int c = 0; c < info.components; ++c) {
            Sample s{std::uint32_t(c) * bits, bits, channels[c], 0, (1u << bits) - 1};
            if (info.is_float) {
                s.channel |= kQualifierFloat | kQualifierSigned;
                s.lower = kFloatMinusOne;
                s.upper = kFloatOne;
            }
            samples.push_back(s);
        }
    } else {
        const std::uint32_t all = 0xFFFFFFFFu;
        switch (f) {
            case GpuFormat::BC1:
                model = kModelBc1a;
                samples = {{0, 64, 0, 0, all}};  // KHR_DF_CHANNEL_BC1A_COLOR
                break;
            case GpuFormat::BC3:
                model = kModelBc3;
                samples = {{0, 64, 15, 0, all}, {64, 64, 0, 0, all}};  // BC3_ALPHA, BC3_COLOR
                break;
            case GpuFormat::BC4:
                model = kModelBc4;
                samples = {{0, 64, 0, 0, all}};  // BC4_DATA
                break;
            case GpuFormat::BC5:
                model = kModelBc5;
                samples = {{0, 64, 0, 0, all}, {64, 64, 1, 0, all}};  // BC5_RED, BC5_GREEN
                break;
            default:
                model = kModelAstc;
                samples = {{0, 128, 0, 0, all}};  // ASTC_DATA
                break;
        }
    }
    const auto block_size = std::uint32_t(24 + 16 * samples.size());
    std::vector<std::uint32_t> w;
    w.push_back(4 + block_size);           // dfdTotalSize
    w.push_back(0);                        // vendorId 0 (Khronos), descriptorType 0
    w.push_back(2u | (block_size << 16));  // versionNumber 2, descriptorBlockSize
    w.push_back(model | ((colour ? kPrimariesBt709 : kPrimariesUnspecified) << 8) |
                (kTransferLinear << 16));  // flags 0: straight alpha
    w.push_back(std::uint32_t(info.block_width - 1) | (std::uint32_t(info.block_height - 1) << 8));
    w.push_back(std::uint32_t(info.block_bytes));  // bytesPlane0
    w.push_back(0);                                // bytesPlane4..7
    for (const Sample& s : samples) {
        w.push_back(s.offset | ((s.bits - 1) << 16) | (s.channel << 24));
        w.push_back(0);  // sample position 0, 0, 0, 0
        w.push_back(s.lower);
        w.push_back(s.upper);
    }
    return w;
}

std::vector<std::uint8_t> encode_ktx2(const Ktx2Texture& t) {
    const GpuFormatInfo& info = format_info(t.format);
    if (t.width < 1 || t.height < 1 || t.layers < 1)
        throw std::invalid_argument("encode_ktx2: empty texture");
    int chain = 1;
    while ((t.width >> chain) > 0 || (t.height >> chain) > 0) ++chain;
    if (t.levels.empty() || int(t.levels.size()) > chain)
        throw std::invalid_argument("encode_ktx2: " + std::to_string(t.levels.size()) +
                                    " levels for a chain of " + std::to_string(chain));
    for (std::size_t l = 0; l < t.levels.size(); ++l) {
        const int w = std::max(1, t.width >> l), h = std::max(1, t.height >> l);
        if (t.levels[l].size() != image_bytes(t.format, w, h) * std::size_t(t.layers))
            throw std::invalid_argument("encode_ktx2: level " + std::to_string(l) +
                                        " has the wrong length");
    }
    auto kv = t.key_values;
    std::sort(kv.begin(), kv.end());
    for (const auto& [k, v] : kv)
        if (k.empty() || k.find('\0') != std::string::npos || v.find('\0') != std::string::npos)
            throw std::invalid_argument("encode_ktx2: bad key/value entry '" + k + "'");

    const std::size_t levels = t.levels.size();
    const std::size_t index_end = 80 + 24 * levels;
    const std::vector<std::uint32_t> dfd = data_format_descriptor(t.format, t.colour);
    const std::size_t dfd_offset = index_end, dfd_length = dfd.size() * 4;
    const std::size_t kvd_offset = dfd_offset + dfd_length;
    std::vector<std::uint8_t> kvd;
    for (const auto& [k, v] : kv) {
        const auto length = std::uint32_t(k.size() + 1 + v.size() + 1);
        const std::size_t at = kvd.size();
        kvd.resize(at + 4);
        put32(kvd, at, length);
        kvd.insert(kvd.end(), k.begin(), k.end());
        kvd.push_back(0);
        kvd.insert(kvd.end(), v.begin(), v.end());
        kvd.push_back(0);
        kvd.resize(align_up(kvd.size(), 4), 0);  // valuePadding
    }
    // Mip levels from the smallest to the base, each aligned to lcm(texel block size, 4).
    const std::size_t alignment = std::lcm(std::size_t(info.block_bytes), std::size_t(4));
    std::vector<std::size_t> level_offset(levels);
    std::size_t end = kvd_offset + kvd.size();
    for (std::size_t l = levels; l-- > 0;) {
        end = align_up(end, alignment);
        level_offset[l] = end;
        end += t.levels[l].size();
    }

    static const std::uint8_t kIdentifier[12] = {0xAB, 'K',  'T',  'X',  ' ',  '2',
                                                 '0',  0xBB, '\r', '\n', 0x1A, '\n'};
    std::vector<std::uint8_t> out(end, 0);
    for (std::size_t i = 0; i < sizeof kIdentifier; ++i) out[i] = kIdentifier[i];
    put32(out, 12, info.vk_format);
    put32(out, 16, std::uint32_t(info.type_size));
    put32(out, 20, std::uint32_t(t.width));
    put32(out, 24, std::uint32_t(t.height));
    put32(out, 28, 0);                        // pixelDepth: 2D
    put32(out, 32, std::uint32_t(t.layers));  // layerCount
    put32(out, 36, 1);                        // faceCount
    put32(out, 40, std::uint32_t(levels));    // levelCount
    put32(out, 44, 0);                        // supercompressionScheme: none
    put32(out, 48, std::uint32_t(dfd_offset));
    put32(out, 52, std::uint32_t(dfd_length));
    put32(out, 56, kvd.empty() ? 0u : std::uint32_t(kvd_offset));
    put32(out, 60, std::uint32_t(kvd.size()));
    put64(out, 64, 0);  // no supercompression global data
    put64(out, 72, 0);
    for (std::size_t l = 0; l < levels; ++l) {
        put64(out, 80 + 24 * l, level_offset[l]);
        put64(out, 88 + 24 * l, t.levels[l].size());
        put64(out, 96 + 24 * l, t.levels[l].size());  // uncompressedByteLength
    }
    for (std::size_t i = 0; i < dfd.size(); ++i) put32(out, dfd_offset + 4 * i, dfd[i]);
    std::copy(kvd.begin(), kvd.end(), out.begin() + std::ptrdiff_t(kvd_offset));
    for (std::size_t l = 0; l < levels; ++l)
        std::copy(t.levels[l].begin(), t.levels[l].end(),
                  out.begin() + std::ptrdiff_t(level_offset[l]));
    return out;
}

}  // namespace lvst::asset
