#include <lvst/runtime/material_pack.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

#include <lvst/runtime/half_float.hpp>

namespace lvst {

namespace {

constexpr char kMagic[8] = {'L', 'V', 'S', 'T', 'P', 'A', 'C', 'K'};
// The fixed header before the layer records: version 1 ends after the phase weight, version 2
// adds the slope variance.
constexpr std::size_t kHeaderBytes = 44;
constexpr std::size_t kVersion1HeaderBytes = 40;
constexpr std::size_t kLayerRecordBytes = 20;
constexpr std::size_t kChecksumBytes = 8;
// Far beyond any material a renderer holds; keeps hostile headers from asking for more
// (sizes are also checked against the buffer before anything is allocated).
constexpr std::uint32_t kMaxLayers = 256;

std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t size) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i < size; ++i) {
        h ^= data[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

// Byte-order independent encoding: every field is written and read byte by byte.
class Writer {
public:
    explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
    void bytes(const void* p, std::size_t n) {
        // Byte by byte: GCC 12 reports a false -Wstringop-overflow for a range insert here.
        const auto* b = static_cast<const std::uint8_t*>(p);
        for (std::size_t i = 0; i < n; ++i) out_.push_back(b[i]);
    }
    void u8(std::uint8_t v) { out_.push_back(v); }
    void u16(std::uint16_t v) {
        u8(static_cast<std::uint8_t>(v));
        u8(static_cast<std::uint8_t>(v >> 8));
    }
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f32(float v) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, 4);
        u32(bits);
    }

private:
    std::vector<std::uint8_t>& out_;
};

// Reads at checked offsets; callers have verified the total length first, so every read is in
// bounds by construction (and asserts it again cheaply).
class Reader {
public:
    explicit Reader(std::span<const std::uint8_t> bytes) : b_(bytes) {}
    bool has(std::size_t n) const { return n <= b_.size() - pos_; }
    std::uint8_t u8() { return b_[pos_++]; }
    std::uint16_t u16() {
        const std::uint16_t v = static_cast<std::uint16_t>(b_[pos_] | (b_[pos_ + 1] << 8));
        pos_ += 2;
        return v;
    }
    std::uint32_t u32() {
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= std::uint32_t{b_[pos_ + i]} << (8 * i);
        pos_ += 4;
        return v;
    }
    std::uint64_t u64() {
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= std::uint64_t{b_[pos_ + i]} << (8 * i);
        pos_ += 8;
        return v;
    }
    std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
    float f32() {
        const std::uint32_t bits = u32();
        float v;
        std::memcpy(&v, &bits, 4);
        return v;
    }
    std::size_t position() const { return pos_; }

private:
    std::span<const std::uint8_t> b_;
    std::size_t pos_ = 0;
};

std::size_t scalar_bytes(PackScalar s) { return s == PackScalar::Half ? 2 : 4; }

// Bytes of the planes of `texels` texels with `channels` channels, or 0 on overflow.
std::size_t plane_bytes(std::uint64_t texels, int channels, PackScalar s) {
    const std::uint64_t per = static_cast<std::uint64_t>(channels) * scalar_bytes(s);
    if (texels != 0 && per > std::numeric_limits<std::uint64_t>::max() / texels) return 0;
    const std::uint64_t total = texels * per;
    if (total > std::numeric_limits<std::size_t>::max() / 2) return 0;
    return static_cast<std::size_t>(total);
}

PackStatus fail(PackStatus s, std::string* detail, std::string text) {
    if (detail) *detail = std::move(text);
    return s;
}

}  // namespace

std::string_view pack_status_text(PackStatus status) noexcept {
    switch (status) {
        case PackStatus::Ok:
            return "ok";
        case PackStatus::Truncated:
            return "buffer truncated";
        case PackStatus::NotPacked:
            return "not a packed LVST material (no LVSTPACK magic)";
        case PackStatus::UnsupportedVersion:
            return "unsupported packed-material version";
        case PackStatus::BadHeader:
            return "malformed header";
        case PackStatus::SizeMismatch:
            return "buffer length disagrees with its header";
        case PackStatus::ChecksumMismatch:
            return "checksum mismatch (corrupted buffer)";
        case PackStatus::InvalidMaterial:
            return "invalid material";
        case PackStatus::OutOfMemory:
            return "out of memory";
    }
    return "unknown status";
}

std::size_t packed_size(const Material& m, PackScalar scalar) noexcept {
    std::size_t total = kHeaderBytes + kLayerRecordBytes * m.layers.size() + kChecksumBytes;
    for (const Layer& layer : m.layers) {
        const std::size_t b = plane_bytes(layer.texel_count(), m.channels(), scalar);
        if (b == 0 && layer.texel_count() != 0) return 0;
        total += b;
    }
    return total;
}

std::vector<std::uint8_t> pack_material(const Material& m, PackScalar scalar) {
    const std::string problem = material_problem(m);
    if (!problem.empty()) throw std::invalid_argument("pack_material: " + problem);
    if (m.layers.size() > kMaxLayers) throw std::length_error("pack_material: too many layers");
    const std::size_t size = packed_size(m, scalar);
    if (size == 0) throw std::length_error("pack_material: material too large");
    std::vector<std::uint8_t> out;
    out.reserve(size);
    Writer w(out);
    w.bytes(kMagic, sizeof kMagic);
    w.u32(kPackVersion);
    w.u32(static_cast<std::uint32_t>(m.width));
    w.u32(static_cast<std::uint32_t>(m.height));
    w.u8(m.tileable ? 1 : 0);
    w.u8(m.brdf == BrdfModel::Lafortune ? 1 : 0);
    w.u8(static_cast<std::uint8_t>(scalar));
    w.u8(m.transmittance == Transmittance::Slab ? 1 : 0);
    w.u32(static_cast<std::uint32_t>(m.layers.size()));
    w.f32(m.surface_height ? *m.surface_height : std::numeric_limits<float>::quiet_NaN());
    w.f32(m.shadow_correlation);
    w.f32(m.phase_weight);
    w.f32(m.slope_variance);
    for (const Layer& layer : m.layers) {
        w.f32(layer.height);
        w.i32(layer.extent.x);
        w.i32(layer.extent.y);
        w.u32(static_cast<std::uint32_t>(layer.extent.width));
        w.u32(static_cast<std::uint32_t>(layer.extent.height));
    }
    for (const Layer& layer : m.layers)
        for (int c = 0; c < m.channels(); ++c)
            for (float v : layer.planes[c]) {
                if (scalar == PackScalar::Half)
                    w.u16(float_to_half(v));
                else
                    w.f32(v);
            }
    w.u64(fnv1a64(out.data(), out.size()));
    return out;
}

PackStatus unpack_material(std::span<const std::uint8_t> bytes, Material& out,
                           std::string* detail) noexcept {
    try {
        if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
            return fail(
                bytes.size() < sizeof kMagic ? PackStatus::Truncated : PackStatus::NotPacked,
                detail, "the buffer does not start with LVSTPACK");
        if (bytes.size() < kVersion1HeaderBytes + kChecksumBytes)
            return fail(PackStatus::Truncated, detail,
                        std::to_string(bytes.size()) + " bytes: shorter than the header");
        Reader r(bytes);
        for (std::size_t i = 0; i < sizeof kMagic; ++i) r.u8();
        const std::uint32_t version = r.u32();
        if (version == 0 || version > kPackVersion)
            return fail(PackStatus::UnsupportedVersion, detail,
                        "version " + std::to_string(version) + ", this reader knows up to " +
                            std::to_string(kPackVersion));
        const std::uint32_t width = r.u32(), height = r.u32();
        const std::uint8_t tileable = r.u8(), brdf = r.u8(), scalar = r.u8(),
                           transmittance = r.u8();
        const std::uint32_t layers = r.u32();
        const float surface = r.f32();
        const float shadow_correlation = r.f32();
        const float phase_weight = r.f32();
        // Version 1 buffers predate visible normals: one normal for every view.
        float slope_variance = 0.f;
        if (version >= 2) {
            if (!r.has(4 + kChecksumBytes))
                return fail(PackStatus::Truncated, detail, "shorter than the header");
            slope_variance = r.f32();
        }
        if (width == 0 || height == 0 || width > 65536 || height > 65536)
            return fail(PackStatus::BadHeader, detail,
                        "size " + std::to_string(width) + "x" + std::to_string(height));
        if (tileable > 1 || brdf > 1 || scalar > 1 || transmittance > 1)
            return fail(PackStatus::BadHeader, detail, "unknown flag values");
        if (layers == 0 || layers > kMaxLayers)
            return fail(PackStatus::BadHeader, detail,
                        std::to_string(layers) + " layers (1 to " + std::to_string(kMaxLayers) +
                            " allowed)");
        const std::size_t records = kLayerRecordBytes * layers;
        if (!r.has(records + kChecksumBytes))
            return fail(PackStatus::Truncated, detail, "the layer records are cut off");

        Material m;
        m.width = static_cast<int>(width);
        m.height = static_cast<int>(height);
        m.tileable = tileable == 1;
        m.brdf = brdf == 1 ? BrdfModel::Lafortune : BrdfModel::Diffuse;
        if (!std::isnan(surface)) m.surface_height = surface;
        m.transmittance = transmittance == 1 ? Transmittance::Slab : Transmittance::Discrete;
        m.shadow_correlation = shadow_correlation;  // ranges: material_problem() below
        m.phase_weight = phase_weight;
        m.slope_variance = slope_variance;
        const PackScalar s = static_cast<PackScalar>(scalar);
        // Every record first: the planes' total size is known before anything is allocated.
        std::size_t planes_total = 0;
        std::vector<Layer> read_layers(layers);
        for (std::uint32_t l = 0; l < layers; ++l) {
            Layer& layer = read_layers[l];
            layer.height = r.f32();
            const std::int32_t x = r.i32(), y = r.i32();
            const std::uint32_t w = r.u32(), h = r.u32();
            // The same plausibility bound as material_problem(), applied before the product
            // of the two can overflow or be allocated.
            if (w == 0 || h == 0 || w > 16 * width + 4096 || h > 16 * height + 4096)
                return fail(PackStatus::BadHeader, detail,
                            "layer " + std::to_string(l) + ": extent " + std::to_string(w) + "x" +
                                std::to_string(h) + " out of range");
            layer.extent = {x, y, static_cast<int>(w), static_cast<int>(h)};
            const std::size_t b = plane_bytes(std::uint64_t{w} * h, channel_count(m.brdf), s);
            if (b == 0 || planes_total > std::numeric_limits<std::size_t>::max() / 2 - b)
                return fail(PackStatus::BadHeader, detail,
                            "layer " + std::to_string(l) + ": planes too large");
            planes_total += b;
        }
        const std::size_t expected = r.position() + planes_total + kChecksumBytes;
        if (bytes.size() < expected)
            return fail(PackStatus::Truncated, detail,
                        std::to_string(bytes.size()) + " bytes, the header announces " +
                            std::to_string(expected));
        if (bytes.size() > expected)
            return fail(PackStatus::SizeMismatch, detail,
                        std::to_string(bytes.size() - expected) + " bytes after the checksum");
        // The checksum covers everything before it; checked before the planes are decoded.
        std::uint64_t stored = 0;
        for (int i = 0; i < 8; ++i)
            stored |= std::uint64_t{bytes[expected - kChecksumBytes + i]} << (8 * i);
        if (stored != fnv1a64(bytes.data(), expected - kChecksumBytes))
            return fail(PackStatus::ChecksumMismatch, detail,
                        "the stored FNV-1a 64 does not match the bytes");

        for (Layer& layer : read_layers)
            for (int c = 0; c < channel_count(m.brdf); ++c) {
                std::vector<float>& plane = layer.planes[c];
                plane.resize(layer.texel_count());
                for (float& v : plane)
                    v = s == PackScalar::Half ? half_to_float(r.u16()) : r.f32();
            }
        m.layers = std::move(read_layers);
        const std::string problem = material_problem(m);
        if (!problem.empty()) return fail(PackStatus::InvalidMaterial, detail, problem);
        out = std::move(m);
        return PackStatus::Ok;
    } catch (const std::bad_alloc&) {
        return PackStatus::OutOfMemory;
    } catch (...) {
        // Nothing else throws here; a noexcept reader must not let anything escape.
        return PackStatus::OutOfMemory;
    }
}

}  // namespace lvst
