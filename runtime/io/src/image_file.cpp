#include <lvst/io/image_file.hpp>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include <lvst/io/temporary_names.hpp>

namespace lvst {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& file) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

}  // namespace

bool is_picture_extension(const fs::path& file) {
    const std::string ext = lower_extension(file);
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".exr";
}

void write_image(const fs::path& file, const RgbImage& linear) {
    if (!is_picture_extension(file))
        throw InputError(file, "unsupported image extension (use .png, .jpg or .exr)");
    if (linear.width <= 0 || linear.height <= 0 || linear.rgb.size() != linear.pixel_count() * 3)
        throw InputError(file, "image buffer does not match its size");
    std::error_code ec;
    if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);
    // The temporary keeps the extension: OpenImageIO picks the format by it.
    const fs::path tmp = io::sibling_temp(file, "tmp", /*keep_extension=*/true);
    const bool exr = lower_extension(file) == ".exr";
    OIIO::ImageSpec spec(linear.width, linear.height, 3,
                         exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
    if (exr) spec.attribute("compression", "zip");
    std::vector<unsigned char> srgb;
    if (!exr) {
        // Appended, not resized: GCC 12 reports a false -Wnull-dereference for resize here.
        srgb.reserve(linear.rgb.size());
        for (float v : linear.rgb) srgb.push_back(linear_to_srgb8(v));
    }
    auto out = OIIO::ImageOutput::create(tmp.string());
    bool ok = out && out->open(tmp.string(), spec) &&
              (exr ? out->write_image(OIIO::TypeDesc::FLOAT, linear.rgb.data())
                   : out->write_image(OIIO::TypeDesc::UINT8, srgb.data()));
    const std::string why = out ? out->geterror() : OIIO::geterror();
    if (out) ok = out->close() && ok;
    if (!ok) {
        fs::remove(tmp, ec);
        throw InputError(file, "cannot write image (" + why + ")");
    }
    io::replace_with(tmp, file);
}

}  // namespace lvst
