// Decoding of single BTF sample files. 8-bit formats go through OpenCV's codecs (cv::imdecode
// measured ~3x faster than OpenImageIO for small PNGs, bench/bench_load.cpp), OpenEXR through
// OpenImageIO. Library errors never escape as anything but InputError naming the file, and a
// truncated file is never accepted as a partly grey/black image: libjpeg only *warns* about a
// premature end of data and fills the rest, so the container structure is checked first.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include "btf_dataset_detail.hpp"

namespace lvst::btf {
namespace detail {

namespace fs = std::filesystem;

std::string lower_extension(const fs::path& file) {
    std::string ext = file.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

std::string image_file_problem(const fs::path& file) {
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (!fs::exists(st)) return "missing image file";
    if (fs::is_directory(st)) return "is a folder, not an image file";
    if (!fs::is_regular_file(st))
        return "is not a regular file (a FIFO, socket or device), not an image file";
    std::ifstream in(file, std::ios::binary);
    if (!in) return std::string("cannot be read: ") + std::strerror(errno);
    return {};
}

bool is_image_extension(const fs::path& file) {
    const std::string ext = lower_extension(file);
    return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".exr";
}

Storage storage_of(const fs::path& file) {
    return lower_extension(file) == ".exr" ? Storage::Half : Storage::Bytes8;
}

Storage storage_of(const BtfDataset& set) {
    return set.samples.empty() ? Storage::Bytes8 : storage_of(set.samples.front().file);
}

void read_image_size(const fs::path& file, int& width, int& height) {
    if (const std::string problem = image_file_problem(file); !problem.empty())
        throw InputError(file, problem);
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) {
        std::string why = OIIO::geterror();
        if (why.empty()) why = "unknown format";
        std::replace(why.begin(), why.end(), '\n', ' ');
        throw InputError(file, "cannot read image header (" + why + ")");
    }
    width = in->spec().width;
    height = in->spec().height;
    in->close();
    if (width <= 0 || height <= 0) throw InputError(file, "image has no pixels");
}

namespace {

std::vector<unsigned char> read_whole_file(const fs::path& file) {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    if (!in) {
        const std::string problem = image_file_problem(file);
        throw InputError(file, problem.empty() ? "cannot open image file" : problem);
    }
    const std::streamsize size = in.tellg();
    if (size <= 0) throw InputError(file, "empty image file");
    std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
    in.seekg(0);
    if (!in.read(reinterpret_cast<char*>(bytes.data()), size))
        throw InputError(file, "cannot read image file");
    return bytes;
}

// A complete JPEG ends its last scan with an EOI marker. Inside entropy-coded data 0xFF is
// always followed by 0x00 or a restart marker, so 0xFFDA (start of scan) and 0xFFD9 (end of
// image) only occur as markers; an embedded EXIF thumbnail has its own pair, but before the
// main image's scans. So: the file is complete iff an EOI follows the last SOS; as for a PNG
// (below), at most a few bytes of padding may follow it, not data that is no part of the image.
bool jpeg_is_complete(const std::vector<unsigned char>& b) {
    std::size_t last_sos = std::string::npos;
    for (std::size_t i = 0; i + 1 < b.size(); ++i)
        if (b[i] == 0xFF && b[i + 1] == 0xDA) last_sos = i;
    if (last_sos == std::string::npos) return false;
    const std::size_t tail = b.size() > 64 ? b.size() - 64 : 1;
    for (std::size_t i = b.size() - 1; i > last_sos + 1 && i >= tail; --i)
        if (b[i - 1] == 0xFF && b[i] == 0xD9) return true;
    return false;
}

// A PNG's last chunk is IEND (PNG spec 5.6); a few bytes of trailing padding are tolerated.
bool png_is_complete(const std::vector<unsigned char>& b) {
    static const unsigned char iend[] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    const std::size_t window = std::min<std::size_t>(b.size(), 64);
    return std::search(b.end() - static_cast<std::ptrdiff_t>(window), b.end(), std::begin(iend),
                       std::end(iend)) != b.end();
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

void decode_bytes8(const fs::path& file, int width, int height, std::uint8_t* dst) {
    const std::vector<unsigned char> bytes = read_whole_file(file);
    const bool is_jpeg = bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8;
    const bool is_png = bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P' &&
                        bytes[2] == 'N' && bytes[3] == 'G';
    if (is_jpeg && !jpeg_is_complete(bytes))
        throw InputError(file, "truncated or corrupt JPEG (no end-of-image marker at its end)");
    if (is_png && !png_is_complete(bytes))
        throw InputError(file, "truncated or corrupt PNG (no IEND chunk)");
    if (!is_jpeg && !is_png) throw InputError(file, "not a JPEG or PNG file");

    cv::Mat image;
    try {
        // Ignore EXIF orientation: rectified BTF images are used as stored (row 0 first).
        image = cv::imdecode(bytes, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
    } catch (const cv::Exception& e) {
        throw InputError(file, std::string("corrupt image (") + e.err + ")");
    }
    if (image.empty()) throw InputError(file, "corrupt image (decoder failed)");
    if (image.cols != width || image.rows != height)
        throw InputError(file, "image is " + size_text(image.cols, image.rows) +
                                   " but the data set is " + size_text(width, height));
    if (image.type() != CV_8UC3) throw InputError(file, "unexpected pixel format after decoding");
    for (int y = 0; y < height; ++y) {
        const std::uint8_t* row = image.ptr<std::uint8_t>(y);
        std::uint8_t* out = dst + static_cast<std::size_t>(y) * width * 3;
        for (int x = 0; x < width; ++x) {  // OpenCV decodes to BGR
            out[3 * x + 0] = row[3 * x + 2];
            out[3 * x + 1] = row[3 * x + 1];
            out[3 * x + 2] = row[3 * x + 0];
        }
    }
}

void decode_half(const fs::path& file, int width, int height, std::uint16_t* dst) {
    if (const std::string problem = image_file_problem(file); !problem.empty())
        throw InputError(file, problem);
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) {
        std::string why = OIIO::geterror();
        std::replace(why.begin(), why.end(), '\n', ' ');
        throw InputError(file, "cannot open image (" + why + ")");
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != width || spec.height != height)
        throw InputError(file, "image is " + size_text(spec.width, spec.height) +
                                   " but the data set is " + size_text(width, height));
    const int channels = std::min(spec.nchannels, 3);
    if (channels < 1) throw InputError(file, "image has no channels");
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    std::vector<std::uint16_t> tmp;
    std::uint16_t* target = dst;
    if (channels != 3) {
        tmp.resize(pixels * static_cast<std::size_t>(channels));
        target = tmp.data();
    }
    if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::HALF, target)) {
        std::string why = in->geterror();
        std::replace(why.begin(), why.end(), '\n', ' ');
        throw InputError(file, "truncated or corrupt image (" + why + ")");
    }
    in->close();
    if (channels != 3) {  // grey (or two-channel) EXR: replicate the first channel
        for (std::size_t i = 0; i < pixels; ++i)
            dst[3 * i] = dst[3 * i + 1] = dst[3 * i + 2] =
                tmp[i * static_cast<std::size_t>(channels)];
    }
    for (std::size_t i = 0; i < pixels * 3; ++i) {
        Imath::half h;
        h.setBits(dst[i]);
        if (!h.isFinite())
            throw InputError(file, "contains NaN or infinite values (or values beyond half range)");
    }
}

void expand_bytes8(const std::uint8_t* src, std::size_t count, bool srgb, float scale, float* dst) {
    if (srgb) {
        const float* table = srgb8_to_linear_table();
        for (std::size_t i = 0; i < count; ++i) dst[i] = table[src[i]] * scale;
    } else {
        for (std::size_t i = 0; i < count; ++i)
            dst[i] = (static_cast<float>(src[i]) / 255.f) * scale;
    }
}

void expand_half(const std::uint16_t* src, std::size_t count, float scale, float* dst) {
    for (std::size_t i = 0; i < count; ++i) {
        Imath::half h;
        h.setBits(src[i]);
        dst[i] = static_cast<float>(h) * scale;
    }
}

}  // namespace detail

RgbImage load_sample_linear(const BtfDataset& set, std::size_t index) {
    if (index >= set.samples.size())
        throw std::out_of_range("load_sample_linear: sample index out of range");
    const BtfSample& s = set.samples[index];
    const std::filesystem::path file = set.root / s.file;
    RgbImage image(set.width, set.height);
    const std::size_t count = image.rgb.size();
    const float scale = detail::inverse_radiance(s.incident_radiance);
    if (detail::storage_of(set) == detail::Storage::Half) {
        std::vector<std::uint16_t> halfs(count);
        detail::decode_half(file, set.width, set.height, halfs.data());
        detail::expand_half(halfs.data(), count, scale, image.rgb.data());
    } else {
        std::vector<std::uint8_t> bytes(count);
        detail::decode_bytes8(file, set.width, set.height, bytes.data());
        detail::expand_bytes8(bytes.data(), count, set.color_space == ColorSpace::Srgb, scale,
                              image.rgb.data());
    }
    return image;
}

}  // namespace lvst::btf
