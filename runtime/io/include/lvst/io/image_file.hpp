#pragma once
// Writing a rendered linear-RGB image as a picture: 8-bit sRGB PNG or JPEG, or linear half-float
// OpenEXR (zip), chosen by the extension, through OpenImageIO; and reading one (an environment
// map). For renders and previews; BTF
// data sets have their own writer (lvst::btf).
#include <filesystem>

#include <lvst/runtime/image.hpp>

namespace lvst {

// True for the extensions write_image() takes (.png, .jpg, .jpeg, .exr; any case).
bool is_picture_extension(const std::filesystem::path& file);

// Reads a picture as linear RGB: any format OpenImageIO reads (EXR, Radiance .hdr, TIFF, PNG,
// JPEG, ...). Floating-point files hold linear values; integer ones are 8- or 16-bit sRGB and
// are decoded; one channel is grey, a fourth (alpha) is dropped. Throws InputError naming the
// file when it cannot be read, is empty, or holds values that are not finite.
RgbImage read_image(const std::filesystem::path& file);

// Writes atomically (a temporary sibling, then rename; missing parent folders are created).
// Throws InputError naming the file for an unsupported extension or a failed write.
void write_image(const std::filesystem::path& file, const RgbImage& linear);

}  // namespace lvst
