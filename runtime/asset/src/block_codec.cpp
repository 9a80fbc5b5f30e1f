#include <lvst/asset/block_codec.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <astcenc.h>
#include <squish.h>

#include <lvst/runtime/half_float.hpp>

namespace lvst::asset {

namespace {

std::uint8_t to_unorm8(float v) {
    return std::uint8_t(std::lround(std::clamp(v, 0.f, 1.f) * 255.f));
}

// The texels as RGBA, missing components 0 (green, blue) and 1 (alpha).
std::vector<float> expand_rgba(int components, std::span<const float> texels, std::size_t n,
                               bool replicate) {
    std::vector<float> rgba(n * 4);
    for (std::size_t t = 0; t < n; ++t)
        for (int c = 0; c < 4; ++c) {
            float v = c == 3 ? 1.f : 0.f;
            if (c < components)
                v = texels[t * std::size_t(components) + std::size_t(c)];
            else if (replicate && components == 1 && c < 3)
                v = texels[t];
            rgba[t * 4 + std::size_t(c)] = v;
        }
    return rgba;
}

int squish_flags(GpuFormat f) {
    switch (f) {
        case GpuFormat::BC1:
            return squish::kDxt1;
        case GpuFormat::BC3:
            return squish::kDxt5;
        case GpuFormat::BC4:
            return squish::kBc4;
        default:
            return squish::kBc5;
    }
}

// One BC4 block (also each half of a BC5 block), decoded as the BC4 UNORM definition of the
// Khronos Data Format Specification gives it. libsquish 1.15 compresses BC4 and BC5 but its
// Decompress() decodes such blocks as BC1 colour, so the decoding is done here.
void decode_bc4_block(const std::uint8_t* b, float out[16]) {
    const float r0 = b[0], r1 = b[1];
    float palette[8] = {r0, r1};
    if (b[0] > b[1]) {
        for (int i = 1; i < 7; ++i) palette[i + 1] = (float(7 - i) * r0 + float(i) * r1) / 7.f;
    } else {
        for (int i = 1; i < 5; ++i) palette[i + 1] = (float(5 - i) * r0 + float(i) * r1) / 5.f;
        palette[6] = 0.f;
        palette[7] = 255.f;
    }
    std::uint64_t bits = 0;
    for (int i = 0; i < 6; ++i) bits |= std::uint64_t(b[2 + i]) << (8 * i);
    for (int t = 0; t < 16; ++t) out[t] = palette[(bits >> (3 * t)) & 7u] / 255.f;
}

// BC4 (one component) or BC5 (two, red block then green block) into RGBA.
void decode_rgtc(GpuFormat f, int width, int height, std::span<const std::uint8_t> data,
                 std::vector<float>& rgba) {
    const int comps = f == GpuFormat::BC5 ? 2 : 1;
    const int bw = (width + 3) / 4, bh = (height + 3) / 4;
    const std::uint8_t* block = data.data();
    float values[16];
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx)
            for (int c = 0; c < comps; ++c, block += 8) {
                decode_bc4_block(block, values);
                for (int t = 0; t < 16; ++t) {
                    const int x = bx * 4 + t % 4, y = by * 4 + t / 4;
                    if (x < width && y < height)
                        rgba[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4 +
                             std::size_t(c)] = values[t];
                }
            }
}

struct AstcContext {
    astcenc_context* context = nullptr;
    AstcContext() = default;
    AstcContext(const AstcContext&) = delete;
    AstcContext& operator=(const AstcContext&) = delete;
    ~AstcContext() {
        if (context) astcenc_context_free(context);
    }
};

void check_astc(astcenc_error e, const char* what) {
    if (e != ASTCENC_SUCCESS)
        throw std::runtime_error(std::string("astcenc ") + what + ": " +
                                 astcenc_get_error_string(e));
}

void make_astc_context(AstcContext& ctx, GpuFormat f, int components);

// A context per format and component count, per thread (a context is costly to make: it
// builds the block mode tables; it must not be used by two threads at once).
astcenc_context* astc_context(GpuFormat f, int components) {
    thread_local std::map<std::pair<int, int>, std::unique_ptr<AstcContext>> contexts;
    auto& slot = contexts[{int(f), components}];
    if (!slot) {
        auto ctx = std::make_unique<AstcContext>();
        make_astc_context(*ctx, f, components);
        slot = std::move(ctx);
    }
    return slot->context;
}

void make_astc_context(AstcContext& ctx, GpuFormat f, int components) {
    const GpuFormatInfo& info = format_info(f);
    astcenc_config config{};
    // The HDR profile holds floating-point values in every component, alpha included.
    check_astc(astcenc_config_init(info.is_hdr ? ASTCENC_PRF_HDR : ASTCENC_PRF_LDR,
                                   unsigned(info.block_width), unsigned(info.block_height), 1,
                                   ASTCENC_PRE_MEDIUM, 0, &config),
               "configuration");
    // Error weights on the components that carry data only.
    config.cw_g_weight = components >= 2 ? 1.f : 0.f;
    config.cw_b_weight = components >= 3 ? 1.f : 0.f;
    config.cw_a_weight = components >= 4 ? 1.f : 0.f;
    check_astc(astcenc_context_alloc(&config, 1, &ctx.context), "context");
}

}  // namespace

std::vector<std::uint8_t> encode_image(GpuFormat f, int width, int height, int components,
                                       std::span<const float> texels) {
    const GpuFormatInfo& info = format_info(f);
    const std::size_t n = std::size_t(width) * std::size_t(height);
    if (width < 1 || height < 1 || components < 1 || components > info.components ||
        texels.size() != n * std::size_t(components))
        throw std::invalid_argument("encode_image: " + std::string(info.name) + " of " +
                                    std::to_string(components) + " components, sizes disagree");
    std::vector<std::uint8_t> out(image_bytes(f, width, height));
    if (!info.is_compressed) {
        const std::vector<float> rgba = expand_rgba(components, texels, n, false);
        for (std::size_t t = 0; t < n; ++t)
            for (int c = 0; c < info.components; ++c) {
                const float v = rgba[t * 4 + std::size_t(c)];
                if (info.is_float) {
                    const std::uint16_t h = float_to_half(v);
                    const std::size_t at = (t * std::size_t(info.components) + std::size_t(c)) * 2;
                    out[at] = std::uint8_t(h & 0xFF);
                    out[at + 1] = std::uint8_t(h >> 8);
                } else {
                    out[t * std::size_t(info.components) + std::size_t(c)] = to_unorm8(v);
                }
            }
        return out;
    }
    // BC4 reads red, BC5 red and green; a single component goes into all three colour
    // components so that BC1 and ASTC see a grey image.
    const std::vector<float> rgba = expand_rgba(components, texels, n, true);
    if (f == GpuFormat::BC1 || f == GpuFormat::BC3 || f == GpuFormat::BC4 || f == GpuFormat::BC5) {
        std::vector<squish::u8> bytes(n * 4);
        for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = to_unorm8(rgba[i]);
        squish::CompressImage(bytes.data(), width, height, out.data(), squish_flags(f));
        return out;
    }
    astcenc_context* ctx = astc_context(f, components);
    // LDR holds [0, 1]; HDR non-negative half floats.
    const float high = info.is_hdr ? 65504.f : 1.f;
    std::vector<float> clamped(rgba.size());
    for (std::size_t i = 0; i < rgba.size(); ++i) clamped[i] = std::clamp(rgba[i], 0.f, high);
    void* slices[1] = {clamped.data()};
    astcenc_image image{unsigned(width), unsigned(height), 1, ASTCENC_TYPE_F32, slices};
    const astcenc_swizzle swizzle{ASTCENC_SWZ_R, ASTCENC_SWZ_G, ASTCENC_SWZ_B, ASTCENC_SWZ_A};
    const astcenc_error e =
        astcenc_compress_image(ctx, &image, &swizzle, out.data(), out.size(), 0);
    astcenc_compress_reset(ctx);
    check_astc(e, "compression");
    return out;
}

std::vector<float> decode_image(GpuFormat f, int width, int height, int components,
                                std::span<const std::uint8_t> data) {
    const GpuFormatInfo& info = format_info(f);
    const std::size_t n = std::size_t(width) * std::size_t(height);
    if (width < 1 || height < 1 || components < 1 || components > info.components ||
        data.size() != image_bytes(f, width, height))
        throw std::invalid_argument("decode_image: " + std::string(info.name) + ": sizes disagree");
    std::vector<float> rgba(n * 4);
    if (!info.is_compressed) {
        for (std::size_t t = 0; t < n; ++t)
            for (int c = 0; c < info.components; ++c) {
                const std::size_t i = t * std::size_t(info.components) + std::size_t(c);
                rgba[t * 4 + std::size_t(c)] =
                    info.is_float
                        ? half_to_float(std::uint16_t(data[2 * i] | (data[2 * i + 1] << 8)))
                        : float(data[i]) / 255.f;
            }
    } else if (f == GpuFormat::BC4 || f == GpuFormat::BC5) {
        decode_rgtc(f, width, height, data, rgba);
    } else if (f == GpuFormat::BC1 || f == GpuFormat::BC3) {
        std::vector<squish::u8> bytes(n * 4);
        squish::DecompressImage(bytes.data(), width, height, data.data(), squish_flags(f));
        for (std::size_t i = 0; i < bytes.size(); ++i) rgba[i] = float(bytes[i]) / 255.f;
    } else {
        astcenc_context* ctx = astc_context(f, components);
        void* slices[1] = {rgba.data()};
        astcenc_image image{unsigned(width), unsigned(height), 1, ASTCENC_TYPE_F32, slices};
        const astcenc_swizzle swizzle{ASTCENC_SWZ_R, ASTCENC_SWZ_G, ASTCENC_SWZ_B, ASTCENC_SWZ_A};
        const astcenc_error e =
            astcenc_decompress_image(ctx, data.data(), data.size(), &image, &swizzle, 0);
        astcenc_decompress_reset(ctx);
        check_astc(e, "decompression");
    }
    std::vector<float> out(n * std::size_t(components));
    for (std::size_t t = 0; t < n; ++t)
        for (int c = 0; c < components; ++c)
            out[t * std::size_t(components) + std::size_t(c)] = rgba[t * 4 + std::size_t(c)];
    return out;
}

}  // namespace lvst::asset
