#include <lvst/io/image_file.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include <lvst/io/output_policy.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/io/text_file.hpp>

namespace lvst {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& file) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

// A library's message on one line, or a stand-in when it gave none.
std::string trimmed(std::string why) {
    for (char& c : why)
        if (c == '\n') c = ' ';
    while (!why.empty() && why.back() == ' ') why.pop_back();
    return why.empty() ? "no reason given" : why;
}

// Decodes the encoded bytes back: an encoder that produced a damaged or short stream without
// reporting it shows here, before anything on disk is touched.
std::string decode_problem(std::vector<unsigned char>& encoded, const fs::path& file,
                           const RgbImage& expected) {
    OIIO::Filesystem::IOMemReader source(encoded.data(), encoded.size());
    auto in = OIIO::ImageInput::open(file.string(), nullptr, &source);
    if (!in) return "it does not decode: " + trimmed(OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != expected.width || spec.height != expected.height || spec.nchannels < 3)
        return "it decodes with another size";
    std::vector<float> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
        return "it does not decode: " + trimmed(in->geterror());
    return {};
}

}  // namespace

RgbImage read_image(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw InputError(file, "no such file");
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) throw InputError(file, "not an image OpenImageIO reads: " + trimmed(OIIO::geterror()));
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1)
        throw InputError(file, "holds no pixels");
    if (std::size_t(spec.width) * std::size_t(spec.height) > (std::size_t(1) << 28))
        throw InputError(file, "is larger than 2^28 pixels");
    std::vector<float> px(std::size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()))
        throw InputError(file, "cannot be read: " + trimmed(in->geterror()));
    in->close();
    const bool linear = spec.format.is_floating_point();
    RgbImage out(spec.width, spec.height);
    std::size_t bad = 0;
    for (std::size_t i = 0; i < out.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) {
            const float v = px[i * std::size_t(spec.nchannels) +
                               std::size_t(std::min(c, spec.nchannels >= 3 ? c : 0))];
            bad += !std::isfinite(v);
            out.rgb[i * 3 + std::size_t(c)] = linear ? v : srgb_to_linear(v);
        }
    if (bad > 0) throw InputError(file, std::to_string(bad) + " of its values are not finite");
    return out;
}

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
    // No folder is made for it (output_policy.hpp): a mistyped path is an error, not a tree.
    if (const fs::path parent = file.parent_path(); !parent.empty() && !fs::is_directory(parent, ec))
        throw InputError(file, "its folder " + parent.string() + " does not exist");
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
    // Encoded in memory, checked, then written whole by write_whole_file(): the encoders lose a
    // failed write's errno (and libpng prints its own lines), our own write names the reason.
    std::vector<unsigned char> encoded;
    OIIO::Filesystem::IOVecOutput sink(encoded);
    auto out = OIIO::ImageOutput::create(file.string());  // the format by the extension
    if (!out || !out->supports("ioproxy"))
        throw InputError(file, "cannot write image: no encoder for " + lower_extension(file));
    out->set_ioproxy(&sink);
    const bool ok = out->open(file.string(), spec) &&
                    (exr ? out->write_image(OIIO::TypeDesc::FLOAT, linear.rgb.data())
                         : out->write_image(OIIO::TypeDesc::UINT8, srgb.data())) &&
                    out->close();
    if (!ok) throw InputError(file, "cannot encode image: " + trimmed(out->geterror()));
    if (std::string problem = decode_problem(encoded, file, linear); !problem.empty())
        throw InputError(file, "cannot encode image: " + problem);
    io::write_whole_file(file, std::string_view(reinterpret_cast<const char*>(encoded.data()),
                                                encoded.size()));
}

}  // namespace lvst
