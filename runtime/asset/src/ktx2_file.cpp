#include <lvst/asset/ktx2_file.hpp>

#include <algorithm>
#include <iterator>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string_view>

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

constexpr std::uint8_t kIdentifier[12] = {0xAB, 'K',  'T',  'X',  ' ',  '2',
                                          '0',  0xBB, '\r', '\n', 0x1A, '\n'};
constexpr std::size_t kHeaderBytes = 80, kLevelEntryBytes = 24;
constexpr std::uint32_t kMaxSide = 65536, kMaxLayers = 65536;

// Bounds-checked little-endian reads of the file being decoded; `what` names the field.
struct Reader {
    std::span<const std::uint8_t> b;
    std::uint64_t le(std::uint64_t at, int bytes, std::string_view what) const {
        if (at > b.size() || std::uint64_t(bytes) > b.size() - at)
            throw Ktx2Error("KTX2 file truncated: " + std::string(what) + " at byte " +
                            std::to_string(at) + " lies past its end (" + std::to_string(b.size()) +
                            " bytes)");
        std::uint64_t v = 0;
        for (int i = 0; i < bytes; ++i)
            v |= std::uint64_t(b[std::size_t(at) + std::size_t(i)]) << (8 * i);
        return v;
    }
    std::uint32_t u32(std::uint64_t at, std::string_view what) const {
        return std::uint32_t(le(at, 4, what));
    }
    std::uint64_t u64(std::uint64_t at, std::string_view what) const { return le(at, 8, what); }
    // Throws unless [offset, offset + length) lies within the file.
    void range(std::uint64_t offset, std::uint64_t length, std::string_view what) const {
        if (offset > b.size() || length > b.size() - offset)
            throw Ktx2Error("KTX2 file truncated or corrupt: " + std::string(what) + " (" +
                            std::to_string(length) + " bytes at " + std::to_string(offset) +
                            ") ends past the end of the file (" + std::to_string(b.size()) +
                            " bytes)");
    }
};

std::optional<GpuFormat> format_of_vk(std::uint32_t vk) {
    for (int i = 0; i <= int(GpuFormat::Astc8x8Hdr); ++i)
        if (format_info(GpuFormat(i)).vk_format == vk) return GpuFormat(i);
    return std::nullopt;
}

std::string formats_written() {
    std::string names;
    for (int i = 0; i <= int(GpuFormat::Astc8x8Hdr); ++i)
        names.append(i ? ", " : "").append(format_info(GpuFormat(i)).name);
    return names;
}

// The descriptor at [offset, offset + length): its colour flag, after checking that it is the
// one lvst writes for `f`.
bool read_descriptor(const Reader& r, std::uint64_t offset, std::uint64_t length, GpuFormat f) {
    r.range(offset, length, "the data format descriptor");
    if (length < 28 || length % 4)
        throw Ktx2Error("KTX2 data format descriptor of " + std::to_string(length) +
                        " bytes is too short for a basic descriptor block");
    if (r.u32(offset, "dfdTotalSize") != length)
        throw Ktx2Error("KTX2 dfdTotalSize " + std::to_string(r.u32(offset, "dfdTotalSize")) +
                        " disagrees with the header's dfdByteLength " + std::to_string(length));
    const std::uint32_t model_word = r.u32(offset + 12, "the descriptor's colour model");
    const std::uint32_t primaries = (model_word >> 8) & 0xFF, transfer = (model_word >> 16) & 0xFF;
    if (transfer != kTransferLinear)
        throw Ktx2Error("KTX2 transfer function " + std::to_string(transfer) +
                        " is not linear (1): lvst's planes are linear values");
    const bool colour = primaries == kPrimariesBt709;
    if (!colour && primaries != kPrimariesUnspecified)
        throw Ktx2Error("KTX2 colour primaries " + std::to_string(primaries) +
                        " are neither unspecified (0) nor BT.709 (1)");
    const std::vector<std::uint32_t> expected = data_format_descriptor(f, colour);
    if (expected.size() * 4 != length)
        throw Ktx2Error("KTX2 data format descriptor of " + std::to_string(length) +
                        " bytes is not the " + std::to_string(expected.size() * 4) +
                        "-byte one lvst writes for " + std::string(format_info(f).name));
    for (std::size_t i = 0; i < expected.size(); ++i)
        if (r.u32(offset + 4 * i, "the data format descriptor") != expected[i])
            throw Ktx2Error("KTX2 data format descriptor differs in word " + std::to_string(i) +
                            " from the one lvst writes for " + std::string(format_info(f).name));
    return colour;
}

// The key/value entries at [offset, offset + length), in file order.
std::vector<std::pair<std::string, std::string>> read_key_values(const Reader& r,
                                                                 std::uint64_t offset,
                                                                 std::uint64_t length) {
    r.range(offset, length, "the key/value data");
    std::vector<std::pair<std::string, std::string>> out;
    const std::uint64_t end = offset + length;
    for (std::uint64_t at = offset; at < end;) {
        if (end - at < 4) throw Ktx2Error("KTX2 key/value data ends inside an entry's length");
        const std::uint64_t n = r.u32(at, "keyAndValueByteLength");
        // kvdByteLength includes every entry's valuePadding, the last one's too.
        if (n > end - at - 4 || align_up(std::size_t(n), 4) > end - at - 4)
            throw Ktx2Error("KTX2 key/value entry of " + std::to_string(n) + " bytes at byte " +
                            std::to_string(at) + " runs past the key/value data");
        const auto* p = reinterpret_cast<const char*>(r.b.data() + at + 4);
        const std::string_view entry(p, std::size_t(n));
        const std::size_t nul = entry.find('\0');
        if (nul == 0 || nul == std::string_view::npos)
            throw Ktx2Error("KTX2 key/value entry at byte " + std::to_string(at) +
                            " has an empty or unterminated key");
        std::string_view value = entry.substr(nul + 1);
        if (!value.empty() && value.back() == '\0') value.remove_suffix(1);
        out.emplace_back(std::string(entry.substr(0, nul)), std::string(value));
        at += 4 + align_up(std::size_t(n), 4);
    }
    return out;
}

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
                // SFLOAT blocks: the sample is float and signed, its range [-1, 1] as floats,
                // as the Khronos Data Format Specification describes the SFLOAT formats.
                if (info.is_hdr)
                    samples = {
                        {0, 128, kQualifierFloat | kQualifierSigned, kFloatMinusOne, kFloatOne}};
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

Ktx2Texture decode_ktx2(std::span<const std::uint8_t> file) {
    const Reader r{file};
    if (file.size() < sizeof kIdentifier ||
        !std::equal(std::begin(kIdentifier), std::end(kIdentifier), file.begin()))
        throw Ktx2Error("not a KTX 2.0 file (no KTX2 identifier)");
    if (file.size() < kHeaderBytes)
        throw Ktx2Error("KTX2 file truncated: " + std::to_string(file.size()) +
                        " bytes, less than its 80-byte header");
    const std::uint32_t vk = r.u32(12, "vkFormat");
    const std::optional<GpuFormat> format = format_of_vk(vk);
    if (!format)
        throw Ktx2Error("KTX2 vkFormat " + std::to_string(vk) + " is not one lvst writes (" +
                        formats_written() + ")");
    const GpuFormatInfo& info = format_info(*format);
    Ktx2Texture t;
    t.format = *format;
    const std::uint32_t type_size = r.u32(16, "typeSize"), width = r.u32(20, "pixelWidth"),
                        height = r.u32(24, "pixelHeight"), depth = r.u32(28, "pixelDepth"),
                        layers = r.u32(32, "layerCount"), faces = r.u32(36, "faceCount"),
                        levels = r.u32(40, "levelCount"), scheme = r.u32(44, "supercompression");
    if (type_size != std::uint32_t(info.type_size))
        throw Ktx2Error("KTX2 typeSize " + std::to_string(type_size) + " is wrong for " +
                        std::string(info.name) + " (" + std::to_string(info.type_size) + ")");
    if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide)
        throw Ktx2Error("KTX2 size " + std::to_string(width) + "x" + std::to_string(height) +
                        " is not a 2D image of 1 to 65536 texels a side");
    if (depth != 0)
        throw Ktx2Error("KTX2 file is a 3D texture (pixelDepth " + std::to_string(depth) +
                        "); lvst writes 2D arrays");
    if (faces != 1)
        throw Ktx2Error("KTX2 faceCount " + std::to_string(faces) + ": lvst writes no cube maps");
    if (layers > kMaxLayers)
        throw Ktx2Error("KTX2 layerCount " + std::to_string(layers) + " exceeds 65536");
    if (scheme != 0)
        throw Ktx2Error("KTX2 supercompression scheme " + std::to_string(scheme) +
                        " is not supported (lvst writes none)");
    int chain = 1;
    while ((width >> chain) > 0 || (height >> chain) > 0) ++chain;
    if (levels == 0)
        throw Ktx2Error("KTX2 levelCount 0 leaves the mip levels to the loader; lvst writes them");
    if (levels > std::uint32_t(chain))
        throw Ktx2Error("KTX2 levelCount " + std::to_string(levels) + " exceeds the " +
                        std::to_string(chain) + " levels of a " + std::to_string(width) + "x" +
                        std::to_string(height) + " chain");
    t.width = int(width);
    t.height = int(height);
    t.layers = layers == 0 ? 1 : int(layers);
    const std::uint64_t index_end = kHeaderBytes + kLevelEntryBytes * levels;
    r.range(0, index_end, "the level index");
    if (r.u64(64, "sgdByteOffset") != 0 || r.u64(72, "sgdByteLength") != 0)
        throw Ktx2Error("KTX2 supercompression global data present without supercompression");

    const std::uint64_t dfd_offset = r.u32(48, "dfdByteOffset"),
                        dfd_length = r.u32(52, "dfdByteLength");
    if (dfd_offset < index_end)
        throw Ktx2Error("KTX2 data format descriptor at byte " + std::to_string(dfd_offset) +
                        " overlaps the header or level index");
    t.colour = read_descriptor(r, dfd_offset, dfd_length, t.format);
    const std::uint64_t kvd_offset = r.u32(56, "kvdByteOffset"),
                        kvd_length = r.u32(60, "kvdByteLength");
    if (kvd_length > 0) {
        if (kvd_offset < dfd_offset + dfd_length)
            throw Ktx2Error("KTX2 key/value data at byte " + std::to_string(kvd_offset) +
                            " overlaps the header, level index or descriptor");
        t.key_values = read_key_values(r, kvd_offset, kvd_length);
    }

    // The levels follow the metadata, smallest first (the specification's order), each apart
    // from the next: a level pointing into another is damage, not a layout lvst reads.
    const std::uint64_t metadata_end =
        kvd_length > 0 ? kvd_offset + kvd_length : dfd_offset + dfd_length;
    std::uint64_t next_start = file.size();  // where the next larger level begins
    const std::uint64_t alignment = std::lcm(std::uint64_t(info.block_bytes), std::uint64_t(4));
    for (std::uint32_t l = 0; l < levels; ++l) {
        const std::uint64_t at = kHeaderBytes + kLevelEntryBytes * l;
        const std::uint64_t offset = r.u64(at, "byteOffset"), length = r.u64(at + 8, "byteLength"),
                            raw = r.u64(at + 16, "uncompressedByteLength");
        const int w = std::max(1, t.width >> l), h = std::max(1, t.height >> l);
        // At most 2^32 blocks of 16 bytes a layer, 2^16 layers: no overflow in 64 bits.
        const std::uint64_t expected =
            std::uint64_t(image_bytes(t.format, w, h)) * std::uint64_t(t.layers);
        const std::string level = "level " + std::to_string(l);
        if (length != expected || raw != length)
            throw Ktx2Error("KTX2 " + level + " holds " + std::to_string(length) + " bytes (" +
                            std::to_string(raw) + " uncompressed); " + std::to_string(t.layers) +
                            " layers of " + std::to_string(w) + "x" + std::to_string(h) + " " +
                            std::string(info.name) + " take " + std::to_string(expected));
        if (offset < metadata_end || offset % alignment)
            throw Ktx2Error("KTX2 " + level + " at byte " + std::to_string(offset) +
                            " overlaps the header, descriptor or key/value data, or is not " +
                            std::to_string(alignment) + "-byte aligned");
        r.range(offset, length, level);
        if (l > 0 && offset + length > next_start)
            throw Ktx2Error("KTX2 " + level + " at byte " + std::to_string(offset) +
                            " overlaps level " + std::to_string(l - 1));
        next_start = offset;
        const auto* p = file.data() + offset;
        t.levels.emplace_back(p, p + length);
    }
    return t;
}

}  // namespace lvst::asset
