#include <lvst/io/image_file.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include <lvst/io/output_policy.hpp>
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

// OpenImageIO's messages name the file it wrote: the hidden temporary, not the user's path.
std::string shown_as(std::string why, const fs::path& temp, const fs::path& file) {
    const std::string hidden = temp.string();
    for (std::size_t at = why.find(hidden); at != std::string::npos; at = why.find(hidden, at))
        why.replace(at, hidden.size(), file.string());
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    return why.empty() ? "no reason given" : why;
}

// Reads the written temporary back whole: a full disk or a short write that the encoder did
// not report shows here, before the old file is replaced.
std::string read_back_problem(const fs::path& temp, const RgbImage& expected) {
    auto in = OIIO::ImageInput::open(temp.string());
    if (!in) return OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != expected.width || spec.height != expected.height || spec.nchannels < 3)
        return "the written file reads back with another size";
    std::vector<float> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
        return "the written file does not read back: " + in->geterror();
    return {};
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
    // Every value finite, and for half-float EXR within half precision: a NaN or overflowing
    // render option or material is refused here, before an existing file is touched.
    const bool exr_out = lower_extension(file) == ".exr";
    std::size_t bad = 0;
    for (float v : linear.rgb) bad += !std::isfinite(v) || (exr_out && std::fabs(v) > 65504.f);
    if (bad > 0)
        throw InputError(file, std::to_string(bad) + " of the image's " +
                                   std::to_string(linear.rgb.size()) + " values are " +
                                   (exr_out ? "not finite or beyond half precision (65504)"
                                            : "not finite (NaN or infinite)") +
                                   "; not writing it");
    std::error_code ec;
    if (!file.parent_path().empty()) fs::create_directories(file.parent_path(), ec);
    // The temporary keeps the extension: OpenImageIO picks the format by it.
    const fs::path tmp = io::sibling_temp(file, "tmp", /*keep_extension=*/true);
    const bool exr = lower_extension(file) == ".exr";
    OIIO::ImageSpec spec(linear.width, linear.height, 3,
                         exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
    if (exr) spec.attribute("compression", "zip");
    spec.attribute("Software", io::kWrittenBy);  // the mark output_policy.hpp replaces by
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
        throw InputError(file, "cannot write image: " + shown_as(why, tmp, file));
    }
    if (std::string problem = read_back_problem(tmp, linear); !problem.empty()) {
        fs::remove(tmp, ec);
        // The encoders do not pass on a failed write's errno; a full disk is the usual cause.
        const fs::space_info space = fs::space(tmp.parent_path().empty() ? "." : tmp.parent_path(), ec);
        if (!ec && space.available < linear.rgb.size())
            problem = "no space left on the device (" + std::to_string(space.available) +
                      " bytes free; the file read back as: " + shown_as(problem, tmp, file) + ")";
        throw InputError(file, "cannot write image: " + shown_as(problem, tmp, file));
    }
    io::replace_with(tmp, file);
}

}  // namespace lvst
