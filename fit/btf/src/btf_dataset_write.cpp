// Writing BTF data sets: UBO2003 names, sample images and the btf.json manifest. Every write
// goes to a temporary sibling first and is renamed into place, so a killed run never leaves a
// half-written file under a real name.
#include <atomic>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <lvst/io/temporary_names.hpp>
#include <lvst/io/text_file.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include "btf_dataset_detail.hpp"

namespace lvst::btf {

namespace fs = std::filesystem;

namespace detail {

fs::path temporary_sibling(const fs::path& file) {
    // pid + a process-wide counter + a random start: unique among concurrent writers of the
    // same folder (threads of this process or other processes).
    static std::atomic<unsigned> counter{std::random_device{}()};
    const unsigned tag = counter.fetch_add(1) * 2654435761u ^ static_cast<unsigned>(::getpid());
    char hex[16];
    std::snprintf(hex, sizeof hex, "%08x", tag);
    fs::path tmp = file;
    tmp.replace_filename(file.stem().string() + ".tmp-" + hex + file.extension().string());
    return tmp;
}

bool is_temporary_name(const fs::path& file) {
    return file.stem().string().find(".tmp-") != std::string::npos;
}

}  // namespace detail

namespace {

// Renames `tmp` onto `file`, removing `tmp` if that fails.
void commit(const fs::path& tmp, const fs::path& file) {
    std::error_code ec;
    fs::rename(tmp, file, ec);
    if (ec) {
        const std::string why = ec.message();  // before the clean-up reuses ec
        fs::remove(tmp, ec);
        throw InputError(file, "cannot write (rename failed: " + why + ")");
    }
}

// Makes the one folder a file of the set's layout lies in (a view's folder, "tv000_pv000"),
// inside a set root that must exist: no chain of folders is made for a mistyped path
// (lvst/io/output_policy.hpp).
void ensure_parent(const fs::path& file) {
    const fs::path parent = file.parent_path();
    if (parent.empty()) return;
    std::error_code ec;
    if (fs::is_directory(parent, ec)) return;
    fs::create_directory(parent, ec);
    if (ec) throw InputError(parent, "cannot create folder (" + ec.message() + ")");
}

}  // namespace

std::vector<std::pair<float, float>> ubo2003_directions() {
    // Sattler, Sarlette, Klein: "Efficient and Realistic Visualization of Cloth", EGSR 2003:
    // six rings of constant theta, phi evenly spaced in each ring.
    static const int thetas[] = {0, 15, 30, 45, 60, 75};
    static const int phis[] = {1, 6, 12, 18, 20, 24};
    std::vector<std::pair<float, float>> dirs;
    dirs.reserve(81);
    for (int ring = 0; ring < 6; ++ring) {
        const int n = phis[ring];
        for (int j = 0; j < n; ++j)
            dirs.emplace_back(static_cast<float>(thetas[ring]), static_cast<float>(360 * j / n));
    }
    return dirs;
}

fs::path ubo2003_file_name(std::size_t index, const BtfSample& s, const std::string& extension) {
    auto deg = [](float a) { return static_cast<int>(std::lround(a)); };
    std::string ext = extension;
    if (!ext.empty() && ext.front() != '.') ext.insert(ext.begin(), '.');
    char folder[64], name[96];
    std::snprintf(folder, sizeof folder, "tv%03d_pv%03d", deg(s.view_theta), deg(s.view_phi));
    std::snprintf(name, sizeof name, "%05zu tl%03d pl%03d tv%03d pv%03d", index, deg(s.light_theta),
                  deg(s.light_phi), deg(s.view_theta), deg(s.view_phi));
    return fs::path(folder) / (std::string(name) + ext);
}

void write_sample_image(const fs::path& file, const RgbImage& linear, ColorSpace space) {
    if (linear.width <= 0 || linear.height <= 0 || linear.rgb.size() != linear.pixel_count() * 3)
        throw std::invalid_argument("write_sample_image: image buffer does not match its size");
    const std::string ext = detail::lower_extension(file);
    if (!detail::is_image_extension(file))
        throw InputError(file, "unsupported image extension (use .png, .jpg or .exr)");
    ensure_parent(file);
    const fs::path tmp = detail::temporary_sibling(file);
    const int w = linear.width, h = linear.height;

    if (ext == ".exr") {
        // Always linear half floats (docs/datasets.md, "Pixel values": EXR is linear whatever
        // `space` says).
        std::vector<Imath::half> halfs(linear.rgb.size());
        for (std::size_t i = 0; i < halfs.size(); ++i) halfs[i] = Imath::half(linear.rgb[i]);
        auto out = OIIO::ImageOutput::create(tmp.string());
        OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::HALF);
        spec.attribute("compression", "zip");
        errno = 0;
        bool ok = out && out->open(tmp.string(), spec) &&
                  out->write_image(OIIO::TypeDesc::HALF, halfs.data());
        if (out) ok = out->close() && ok;
        const int saved_errno = errno;
        if (!ok) {
            const std::string why = io::shown_as(
                io::write_failure_reason(out ? out->geterror() : OIIO::geterror(), saved_errno),
                tmp, file);
            std::error_code ec;
            fs::remove(tmp, ec);
            throw InputError(file, "cannot write image (" + why + ")");
        }
        commit(tmp, file);
        return;
    }

    cv::Mat bgr(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y) {
        std::uint8_t* row = bgr.ptr<std::uint8_t>(y);
        for (int x = 0; x < w; ++x) {
            const float* p = linear.pixel(x, y);
            for (int c = 0; c < 3; ++c) {
                std::uint8_t v;
                if (space == ColorSpace::Srgb) {
                    v = linear_to_srgb8(p[c]);
                } else {
                    const float t = p[c] > 0.f ? (p[c] < 1.f ? p[c] : 1.f) : 0.f;  // NaN -> 0
                    v = static_cast<std::uint8_t>(std::lround(t * 255.f));
                }
                row[3 * x + (2 - c)] = v;  // OpenCV encodes BGR
            }
        }
    }
    std::vector<int> params;
    if (ext == ".jpg" || ext == ".jpeg") params = {cv::IMWRITE_JPEG_QUALITY, 95};
    // Encoded in memory and written whole: the encoders print a failed write to stderr and
    // lose its errno, a write of our own names the reason (a full disk) in the one error line.
    std::vector<std::uint8_t> encoded;
    bool ok = false;
    std::string why = "encoder failed";
    try {
        ok = cv::imencode(ext, bgr, encoded, params);
    } catch (const cv::Exception& e) {
        why = e.err;
    }
    if (!ok) throw InputError(file, "cannot encode image (" + why + ")");
    io::write_whole_file(
        file, std::string_view(reinterpret_cast<const char*>(encoded.data()), encoded.size()));
}

namespace {

// The shortest decimal that reads back as the same float (37.5f -> 37.5, 0.1f -> 0.1, not
// 0.10000000149011612), held as a double so that the JSON writer prints it that way.
double shortest(float v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::strtod(std::string(buf, r.ptr).c_str(), nullptr);
}

}  // namespace

void write_manifest(const BtfDataset& set) {
    // One sample per line: a 6561-sample manifest stays readable and diffable.
    nlohmann::ordered_json head;
    head["width"] = set.width;
    head["height"] = set.height;
    head["color_space"] = set.color_space == ColorSpace::Srgb ? "srgb" : "linear";
    head["tileable"] = set.tileable;
    std::string text = "{\n";
    for (const auto& [key, value] : head.items())
        text += "  " + nlohmann::json(key).dump() + ": " + value.dump() + ",\n";
    text += "  \"samples\": [";
    for (std::size_t i = 0; i < set.samples.size(); ++i) {
        const BtfSample& s = set.samples[i];
        fs::path rel = s.file;
        if (rel.is_absolute()) rel = rel.lexically_relative(set.root);
        nlohmann::ordered_json e;
        e["file"] = rel.generic_string();
        e["light"] = {shortest(s.light_theta), shortest(s.light_phi)};
        e["view"] = {shortest(s.view_theta), shortest(s.view_phi)};
        e["Li"] = shortest(s.incident_radiance);
        text += i == 0 ? "\n    " : ",\n    ";
        text += e.dump();
    }
    text += "\n  ]\n}\n";

    const fs::path file = set.root / "btf.json";
    ensure_parent(file);
    io::write_whole_file(file, text);
}

}  // namespace lvst::btf
