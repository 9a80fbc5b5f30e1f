#pragma once
// Writing a rendered linear-RGB image as a picture: 8-bit sRGB PNG or JPEG, or linear half-float
// OpenEXR (zip), chosen by the extension, through OpenImageIO. For renders and previews; BTF
// data sets have their own writer (lvst::btf).
#include <filesystem>

#include <lvst/runtime/image.hpp>

namespace lvst {

// True for the extensions write_image() takes (.png, .jpg, .jpeg, .exr; any case).
bool is_picture_extension(const std::filesystem::path& file);

// Writes atomically (a temporary sibling, then rename; missing parent folders are created).
// Throws InputError naming the file for an unsupported extension or a failed write.
void write_image(const std::filesystem::path& file, const RgbImage& linear);

}  // namespace lvst
