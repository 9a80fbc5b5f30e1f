#include <lvst/asset/gpu_format.hpp>

#include <array>
#include <stdexcept>

namespace lvst::asset {

namespace {

// VkFormat values from the Vulkan specification (vk.xml): R16_SFLOAT 76, R16G16_SFLOAT 83,
// R16G16B16A16_SFLOAT 97, R8_UNORM 9, R8G8_UNORM 16, R8G8B8A8_UNORM 37, BC1_RGB_UNORM_BLOCK 131,
// BC3_UNORM_BLOCK 137, BC4_UNORM_BLOCK 139, BC5_UNORM_BLOCK 141, ASTC_4x4_UNORM_BLOCK 157,
// ASTC_6x6_UNORM_BLOCK 165, ASTC_8x8_UNORM_BLOCK 171; from VK_EXT_texture_compression_astc_hdr
// (core in Vulkan 1.3): ASTC_4x4_SFLOAT_BLOCK 1000066000, ASTC_6x6_SFLOAT_BLOCK 1000066004,
// ASTC_8x8_SFLOAT_BLOCK 1000066007.
constexpr std::array<GpuFormatInfo, 16> kFormats{{
    {"r16f", 76, 1, 1, 1, 2, 2, true, false},
    {"rg16f", 83, 2, 1, 1, 4, 2, true, false},
    {"rgba16f", 97, 4, 1, 1, 8, 2, true, false},
    {"r8", 9, 1, 1, 1, 1, 1, false, false},
    {"rg8", 16, 2, 1, 1, 2, 1, false, false},
    {"rgba8", 37, 4, 1, 1, 4, 1, false, false},
    {"bc1", 131, 3, 4, 4, 8, 1, false, true},
    {"bc3", 137, 4, 4, 4, 16, 1, false, true},
    {"bc4", 139, 1, 4, 4, 8, 1, false, true},
    {"bc5", 141, 2, 4, 4, 16, 1, false, true},
    {"astc4x4", 157, 4, 4, 4, 16, 1, false, true},
    {"astc6x6", 165, 4, 6, 6, 16, 1, false, true},
    {"astc8x8", 171, 4, 8, 8, 16, 1, false, true},
    {"astc4x4hdr", 1000066000, 4, 4, 4, 16, 1, false, true, true},
    {"astc6x6hdr", 1000066004, 4, 6, 6, 16, 1, false, true, true},
    {"astc8x8hdr", 1000066007, 4, 8, 8, 16, 1, false, true, true},
}};

}  // namespace

const GpuFormatInfo& format_info(GpuFormat f) {
    const auto i = static_cast<std::size_t>(f);
    if (i >= kFormats.size()) throw std::invalid_argument("format_info: unknown format");
    return kFormats[i];
}

GlUploadFormat gl_upload_format(GpuFormat f) {
    // Khronos GL enum values (gl.xml): the sized formats, GL_RED 0x1903, GL_RG 0x8227,
    // GL_RGBA 0x1908, GL_UNSIGNED_BYTE 0x1401, GL_HALF_FLOAT 0x140B; the S3TC, RGTC and ASTC
    // block formats of their extensions (ASTC's HDR profile decodes the same formats).
    constexpr unsigned red = 0x1903, rg = 0x8227, rgba = 0x1908, u8 = 0x1401, half = 0x140B;
    constexpr std::string_view s3tc = "GL_EXT_texture_compression_s3tc",
                               astc = "GL_KHR_texture_compression_astc_ldr",
                               astc_hdr = "GL_KHR_texture_compression_astc_hdr";
    switch (f) {
        case GpuFormat::R16F:
            return {0x822D, false, red, half, {}};
        case GpuFormat::RG16F:
            return {0x822F, false, rg, half, {}};
        case GpuFormat::RGBA16F:
            return {0x881A, false, rgba, half, {}};
        case GpuFormat::R8:
            return {0x8229, false, red, u8, {}};
        case GpuFormat::RG8:
            return {0x822B, false, rg, u8, {}};
        case GpuFormat::RGBA8:
            return {0x8058, false, rgba, u8, {}};
        case GpuFormat::BC1:
            return {0x83F0, true, 0, 0, s3tc};  // COMPRESSED_RGB_S3TC_DXT1_EXT
        case GpuFormat::BC3:
            return {0x83F3, true, 0, 0, s3tc};  // COMPRESSED_RGBA_S3TC_DXT5_EXT
        case GpuFormat::BC4:
            return {0x8DBB, true, 0, 0, {}};  // COMPRESSED_RED_RGTC1
        case GpuFormat::BC5:
            return {0x8DBD, true, 0, 0, {}};  // COMPRESSED_RG_RGTC2
        // COMPRESSED_RGBA_ASTC_4x4_KHR, _6x6_KHR, _8x8_KHR
        case GpuFormat::Astc4x4:
            return {0x93B0, true, 0, 0, astc};
        case GpuFormat::Astc6x6:
            return {0x93B4, true, 0, 0, astc};
        case GpuFormat::Astc8x8:
            return {0x93B7, true, 0, 0, astc};
        case GpuFormat::Astc4x4Hdr:
            return {0x93B0, true, 0, 0, astc_hdr};
        case GpuFormat::Astc6x6Hdr:
            return {0x93B4, true, 0, 0, astc_hdr};
        case GpuFormat::Astc8x8Hdr:
            return {0x93B7, true, 0, 0, astc_hdr};
    }
    throw std::invalid_argument("gl_upload_format: unknown format");
}

std::optional<GpuFormat> format_from_name(std::string_view name) {
    for (std::size_t i = 0; i < kFormats.size(); ++i)
        if (kFormats[i].name == name) return static_cast<GpuFormat>(i);
    return std::nullopt;
}

std::size_t image_bytes(GpuFormat f, int width, int height) {
    const GpuFormatInfo& i = format_info(f);
    const auto bx = static_cast<std::size_t>((width + i.block_width - 1) / i.block_width);
    const auto by = static_cast<std::size_t>((height + i.block_height - 1) / i.block_height);
    return bx * by * static_cast<std::size_t>(i.block_bytes);
}

double bits_per_texel(GpuFormat f) {
    const GpuFormatInfo& i = format_info(f);
    return 8.0 * i.block_bytes / (i.block_width * i.block_height);
}

}  // namespace lvst::asset
