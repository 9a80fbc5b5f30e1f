#pragma once
// The texel formats the KTX2 export writes (docs/format.md, KTX2 containers): uncompressed half
// floats and 8-bit normalised integers, and the block-compressed BC, ASTC LDR and ASTC HDR
// formats, with their Vulkan format numbers and block geometry. No I/O, no compression library.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace lvst::asset {

enum class GpuFormat {
    R16F,
    RG16F,
    RGBA16F,  // half floats: the parameter values themselves
    R8,
    RG8,
    RGBA8,  // UNORM: offset + scale * stored (docs/format.md)
    BC1,
    BC3,
    BC4,
    BC5,  // S3TC / RGTC, UNORM
    Astc4x4,
    Astc6x6,
    Astc8x8,  // ASTC LDR, UNORM
    Astc4x4Hdr,
    Astc6x6Hdr,
    Astc8x8Hdr,  // ASTC HDR (SFLOAT blocks): floating-point, so relative precision; values >= 0
};

struct GpuFormatInfo {
    std::string_view name;          // "rgba16f", "bc1", "astc6x6", ...
    std::uint32_t vk_format;        // VkFormat value (Vulkan 1.0 numbering)
    int components;                 // colour components it holds (1, 2, 3 or 4)
    int block_width, block_height;  // 1 x 1 for uncompressed formats
    int block_bytes;                // bytes of a block (of a texel when uncompressed)
    int type_size;                  // KTX2 typeSize: bytes of the data type (1 for block formats)
    bool is_float;                  // half floats: stores values, not offset + scale * stored
    bool is_compressed;
    // ASTC's HDR profile: the stored values (offset + scale * stored as for the UNORM formats)
    // are decoded as floating point, their error in proportion to their size, so small values
    // keep their precision; GPUs sample it with the ASTC HDR extension
    // (VK_EXT_texture_compression_astc_hdr, GL_KHR_texture_compression_astc_hdr).
    bool is_hdr = false;
};

const GpuFormatInfo& format_info(GpuFormat f);

// How OpenGL (and WebGL2, with the same enum values) takes a format: the internal format, and
// for the uncompressed ones the pixel format and type of glTexImage3D. BC1/BC3 need
// GL_EXT_texture_compression_s3tc, BC4/BC5 RGTC (core since 3.0), the ASTC formats
// GL_KHR_texture_compression_astc_ldr (its _hdr profile for the HDR ones, the same enums).
struct GlUploadFormat {
    unsigned internal_format;
    bool compressed;
    unsigned format, type;       // 0 for compressed formats
    std::string_view extension;  // the GL extension it needs, empty for core GL 3.3
};
GlUploadFormat gl_upload_format(GpuFormat f);
std::optional<GpuFormat> format_from_name(std::string_view name);

// Bytes of one width x height image in `f` (whole blocks).
std::size_t image_bytes(GpuFormat f, int width, int height);

// Bits per texel (block bytes * 8 / texels of a block).
double bits_per_texel(GpuFormat f);

}  // namespace lvst::asset
