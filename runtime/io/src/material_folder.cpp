#include <lvst/io/material_folder.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <lvst/runtime/error.hpp>

#include <lvst/io/temporary_names.hpp>
#include <lvst/io/text_file.hpp>
#include <lvst/io/text_format.hpp>

namespace lvst {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string layer_file_name(std::size_t index) {
    char name[32];
    std::snprintf(name, sizeof name, "layer_%02zu.exr", index);
    return name;
}

std::string layer_group_file_name(std::size_t index, int group) {
    char name[40];
    std::snprintf(name, sizeof name, "layer_%02zu_%d.png", index, group);
    return name;
}

// ----- Quantised planes (PNG) -----

int group_count(const Material& m) { return (m.channels() + 2) / 3; }

// One channel's even grid over [lo, hi] (in log space for the Lafortune exponent, whose
// useful precision is relative). Codes 0 and max_code decode to lo and hi exactly.
struct ChannelGrid {
    float lo = 0.f, hi = 0.f;
    bool log_scale = false;
    int max_code = 255;

    static ChannelGrid over(std::span<const float> plane, Channel c, int max_code) {
        ChannelGrid g;
        g.max_code = max_code;
        g.log_scale = c == Channel::K;
        const auto [lo, hi] = std::minmax_element(plane.begin(), plane.end());
        g.lo = *lo;
        g.hi = *hi;
        if (g.log_scale && !(g.lo > 0.f)) g.log_scale = false;  // never for a valid material
        return g;
    }
    double to_grid(float v) const { return log_scale ? std::log(double(v)) : double(v); }
    double from_grid(double v) const { return log_scale ? std::exp(v) : v; }
    std::uint16_t encode(float v) const {
        if (!(hi > lo)) return 0;
        const double x = (to_grid(v) - to_grid(lo)) / (to_grid(hi) - to_grid(lo));
        return static_cast<std::uint16_t>(std::lround(std::clamp(x, 0.0, 1.0) * max_code));
    }
    float decode(std::uint16_t code) const {
        if (code == 0 || !(hi > lo)) return lo;
        if (code >= max_code) return hi;
        const double t = double(code) / double(max_code);
        return static_cast<float>(from_grid(to_grid(lo) + t * (to_grid(hi) - to_grid(lo))));
    }
};

void write_layer_png(const Material& m, const Layer& layer, std::size_t index,
                     const fs::path& folder, int bits, json& entry) {
    const int max_code = bits == 8 ? 255 : 65535;
    const TexelRect& e = layer.extent;
    const std::size_t texels = layer.texel_count();
    json ranges = json::array(), files = json::array();
    std::vector<ChannelGrid> grids;
    for (int c = 0; c < m.channels(); ++c) {
        grids.push_back(ChannelGrid::over(layer.plane(static_cast<Channel>(c)),
                                          static_cast<Channel>(c), max_code));
        ranges.push_back({grids.back().lo, grids.back().hi});
    }
    for (int g = 0; g < group_count(m); ++g) {
        std::vector<std::uint16_t> pixels(texels * 3, 0);
        for (int k = 0; k < 3; ++k) {
            const int c = 3 * g + k;
            if (c >= m.channels()) break;  // the last image's unused channels stay 0
            const auto plane = layer.plane(static_cast<Channel>(c));
            for (std::size_t t = 0; t < texels; ++t)
                pixels[t * 3 + static_cast<std::size_t>(k)] =
                    grids[static_cast<std::size_t>(c)].encode(plane[t]);
        }
        const std::string name = layer_group_file_name(index, g);
        const fs::path file = folder / name;
        // Handed over in the file's own type: OIIO rescales between integer types (a 16-bit
        // 255 would be written as the 8-bit 1).
        const OIIO::TypeDesc type = bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
        const std::vector<std::uint8_t> bytes(pixels.begin(), pixels.end());
        const void* data = bits == 8 ? static_cast<const void*>(bytes.data())
                                     : static_cast<const void*>(pixels.data());
        OIIO::ImageSpec spec(e.width, e.height, 3, type);
        auto out = OIIO::ImageOutput::create(file.string());
        errno = 0;
        if (!out || !out->open(file.string(), spec) || !out->write_image(type, data) ||
            !out->close()) {
            const int saved_errno = errno;
            throw InputError(file, "cannot write layer image: " +
                                       io::write_failure_reason(out ? out->geterror() : OIIO::geterror(),
                                                            saved_errno));
        }
        files.push_back(name);
    }
    entry["files"] = files;
    entry["ranges"] = ranges;
}

// A folder, FIFO, socket or device where a file of the material belongs, or a file that
// cannot be read, named for what it is (opening a FIFO would wait for a writer forever). A
// missing file is left to the caller's message.
void refuse_unusual_file(const fs::path& file) {
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (!fs::exists(st)) return;
    if (fs::is_directory(st)) throw InputError(file, "is a folder, not a file");
    if (!fs::is_regular_file(st))
        throw InputError(file, "is not a regular file (a FIFO, socket or device)");
    if (std::ifstream probe(file, std::ios::binary); !probe)
        throw InputError(file, std::string("cannot be read: ") + std::strerror(errno));
}

std::string shortest_text(float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", double(v));
    return text;
}

// Whether the file's last 12 bytes are the IEND chunk every PNG ends with (PNG spec 5.6).
bool png_ends_with_iend(const fs::path& file) {
    static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    if (!in || in.tellg() < 12) return false;
    in.seekg(-12, std::ios::end);
    unsigned char tail[12] = {};
    in.read(reinterpret_cast<char*>(tail), 12);
    return in && std::memcmp(tail, iend, 12) == 0;
}

void read_layer_png(const Material& m, Layer& layer, const json& entry, const fs::path& folder,
                    int bits, const fs::path& json_file) {
    const auto files = entry.find("files");
    const auto ranges = entry.find("ranges");
    if (files == entry.end() || !files->is_array() ||
        files->size() != static_cast<std::size_t>(group_count(m)))
        throw InputError(json_file, "a layer's 'files' must list " +
                                        std::to_string(group_count(m)) + " images");
    if (ranges == entry.end() || !ranges->is_array() ||
        ranges->size() != static_cast<std::size_t>(m.channels()))
        throw InputError(json_file, "a layer's 'ranges' must hold " +
                                        std::to_string(m.channels()) + " [min, max] pairs");
    const int max_code = bits == 8 ? 255 : 65535;
    std::vector<ChannelGrid> grids;
    for (int c = 0; c < m.channels(); ++c) {
        const json& r = (*ranges)[static_cast<std::size_t>(c)];
        if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
            throw InputError(json_file, "a layer's range " + std::to_string(c) +
                                            " must be [min, max]");
        ChannelGrid g;
        g.lo = r[0].get<float>();
        g.hi = r[1].get<float>();
        g.max_code = max_code;
        g.log_scale = static_cast<Channel>(c) == Channel::K && g.lo > 0.f;
        if (!std::isfinite(g.lo) || !std::isfinite(g.hi) || g.hi < g.lo)
            throw InputError(json_file, "a layer's range " + std::to_string(c) +
                                            " is not a finite [min, max]");
        // Normals lie in the unit disc: a wider range is no rounding, and was clamped unseen.
        const Channel ch = static_cast<Channel>(c);
        if ((ch == Channel::Nx || ch == Channel::Ny) && (g.lo < -1.f || g.hi > 1.f))
            throw InputError(json_file, "a layer's range for " +
                                            std::string(channel_name(ch)) + " is [" +
                                            shortest_text(g.lo) + ", " + shortest_text(g.hi) +
                                            "]; normal components lie in [-1, 1]");
        grids.push_back(g);
    }
    const TexelRect& e = layer.extent;
    const std::size_t texels = layer.texel_count();
    for (int c = 0; c < m.channels(); ++c) layer.planes[static_cast<std::size_t>(c)].resize(texels);
    for (int g = 0; g < group_count(m); ++g) {
        const json& name = (*files)[static_cast<std::size_t>(g)];
        if (!name.is_string()) throw InputError(json_file, "a layer's file name is not a string");
        const std::string file_name = name.get<std::string>();
        if (file_name.find("..") != std::string::npos || fs::path(file_name).is_absolute())
            throw InputError(json_file, "layer file '" + file_name + "' must lie inside the folder");
        const fs::path file = folder / file_name;
        refuse_unusual_file(file);
        auto in = OIIO::ImageInput::open(file.string());
        if (!in) throw InputError(file, "cannot open layer image: " + OIIO::geterror());
        // libpng decodes a PNG that lost the end of its last chunk without a word.
        if (!png_ends_with_iend(file))
            throw InputError(file, "truncated or corrupt PNG (it does not end with its IEND "
                                   "chunk)");
        const OIIO::ImageSpec& spec = in->spec();
        if (spec.width != e.width || spec.height != e.height || spec.nchannels != 3)
            throw InputError(file, "is " + std::to_string(spec.width) + "x" +
                                       std::to_string(spec.height) + " with " +
                                       std::to_string(spec.nchannels) + " channels; the layer's "
                                       "extent needs " + std::to_string(e.width) + "x" +
                                       std::to_string(e.height) + " RGB");
        if (spec.format.size() * 8 != static_cast<std::size_t>(bits))
            throw InputError(file, "holds " + std::to_string(spec.format.size() * 8) +
                                       "-bit values, material.json says " +
                                       std::to_string(bits));
        std::vector<std::uint16_t> pixels(texels * 3);
        std::vector<std::uint8_t> bytes(bits == 8 ? texels * 3 : 0);
        const bool read = bits == 8
                              ? in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, bytes.data())
                              : in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT16, pixels.data());
        if (!read) throw InputError(file, "cannot read layer image: " + in->geterror());
        if (bits == 8) std::copy(bytes.begin(), bytes.end(), pixels.begin());
        for (int k = 0; k < 3; ++k) {
            const int c = 3 * g + k;
            if (c >= m.channels()) break;
            auto& plane = layer.planes[static_cast<std::size_t>(c)];
            const ChannelGrid& grid = grids[static_cast<std::size_t>(c)];
            for (std::size_t t = 0; t < texels; ++t)
                plane[t] = grid.decode(pixels[t * 3 + static_cast<std::size_t>(k)]);
        }
    }
    // Rounded normals may step just past the unit disc: back onto it.
    auto nx = layer.plane(Channel::Nx), ny = layer.plane(Channel::Ny);
    for (std::size_t t = 0; t < texels; ++t) {
        const float r2 = nx[t] * nx[t] + ny[t] * ny[t];
        if (r2 > 1.f) {
            const float s = 1.f / std::sqrt(r2);
            nx[t] *= s;
            ny[t] *= s;
        }
    }
}

using io::sibling_temp;

void write_layer_exr(const Material& m, const Layer& layer, const fs::path& file) {
    const int channels = m.channels();
    const TexelRect& e = layer.extent;
    // The display window is the material's window; the data window is what the layer holds,
    // which for a capture window reaches beyond it (and may start at negative coordinates).
    OIIO::ImageSpec spec(e.width, e.height, channels, OIIO::TypeDesc::HALF);
    spec.x = e.x;
    spec.y = e.y;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = m.width;
    spec.full_height = m.height;
    spec.channelnames.clear();
    for (int c = 0; c < channels; ++c)
        spec.channelnames.emplace_back(channel_name(static_cast<Channel>(c)));
    spec.alpha_channel = -1;  // "a" is attenuation, not an alpha to premultiply by
    spec.attribute("compression", "zip");
    spec.attribute("lvst:height", layer.height);
    // OIIO stamps EXRs with the current time unless DateTime is set; an empty one is not
    // written, so the same material always gives the same bytes.
    spec.attribute("DateTime", "");
    // Interleave the SoA planes for the writer (it converts float -> half).
    const std::size_t texels = layer.texel_count();
    std::vector<float> pixels(texels * channels);
    for (std::size_t t = 0; t < texels; ++t)
        for (int c = 0; c < channels; ++c) pixels[t * channels + c] = layer.planes[c][t];
    auto out = OIIO::ImageOutput::create(file.string());
    errno = 0;
    if (!out || !out->open(file.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) || !out->close()) {
        const int saved_errno = errno;
        throw InputError(file, "cannot write layer image: " +
                                   io::write_failure_reason(out ? out->geterror() : OIIO::geterror(),
                                                        saved_errno));
    }
}

void read_layer_exr(const Material& m, Layer& layer, const fs::path& file) {
    refuse_unusual_file(file);
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) throw InputError(file, "cannot open layer image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.full_width != m.width || spec.full_height != m.height || spec.full_x != 0 ||
        spec.full_y != 0)
        throw InputError(file, "layer image's display window is " +
                                   std::to_string(spec.full_width) + "x" +
                                   std::to_string(spec.full_height) + ", material.json says " +
                                   std::to_string(m.width) + "x" + std::to_string(m.height));
    layer.extent = {spec.x, spec.y, spec.width, spec.height};
    if (!layer.extent.contains(m.window()))
        throw InputError(file, "layer image's data window does not contain the display window");
    if (spec.width > 16 * m.width + 4096 || spec.height > 16 * m.height + 4096)
        throw InputError(file, "layer image's data window is implausibly large");
    // Every channel must be one of the model's (docs/format.md, Channel order): a renamed
    // channel would otherwise be dropped without a word. Channels of a richer BRDF are read
    // around (a Lafortune layer read as diffuse), as the format allows.
    for (int i = 0; i < spec.nchannels; ++i) {
        const std::string& name = spec.channelnames[static_cast<std::size_t>(i)];
        bool known = false;
        for (int c = 0; c < kChannelCount; ++c) known = known || name == channel_name(static_cast<Channel>(c));
        if (!known) throw InputError(file, "unexpected channel '" + name + "' (not an LVST parameter)");
    }
    std::vector<float> pixels(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
        throw InputError(file, "cannot read layer image: " + in->geterror());
    for (int c = 0; c < m.channels(); ++c) {
        const std::string name(channel_name(static_cast<Channel>(c)));
        const int index = spec.channelindex(name);
        if (index < 0) throw InputError(file, "missing channel '" + name + "'");
        auto& plane = layer.planes[c];
        plane.resize(layer.texel_count());
        for (std::size_t t = 0; t < plane.size(); ++t)
            plane[t] = pixels[t * spec.nchannels + index];
    }
}

template <class T>
T field(const json& j, const char* key, const fs::path& file) {
    const auto it = j.find(key);
    if (it == j.end()) throw InputError(file, std::string("missing field '") + key + "'");
    try {
        return it->get<T>();
    } catch (const json::exception&) {
        throw InputError(file, std::string("field '") + key + "' has the wrong type");
    }
}

// An integer field within [lo, hi] (hi >= 0), named `shown` in messages. Not field<int>:
// nlohmann's get<int>() converts any number with a plain cast, so 4294967300 would read as 4,
// 2.5 as 2, and 1e20 is undefined behaviour. The parser stores every integer >= 0 as unsigned.
long long integer_field(const json& j, const char* key, const fs::path& file, long long lo,
                        long long hi, const std::string& shown) {
    const auto it = j.find(key);
    if (it == j.end()) throw InputError(file, "missing field '" + shown + "'");
    bool in_range = false;
    if (it->is_number_unsigned()) {
        const auto u = it->get<unsigned long long>();
        in_range = u <= static_cast<unsigned long long>(hi) && static_cast<long long>(u) >= lo;
    } else if (it->is_number_integer()) {
        const auto v = it->get<long long>();
        in_range = v >= lo && v <= hi;
    }
    if (!in_range)
        throw InputError(file, "field '" + shown + "' must be an integer from " +
                                   std::to_string(lo) + " to " + std::to_string(hi));
    return it->get<long long>();
}

// The informational fit record: every entry optional, but of the type the writer gives it.
FitInfo read_fit_info(const json& fit, const fs::path& file) {
    FitInfo info;
    const auto number = [&](const char* key, double fallback) {
        const auto it = fit.find(key);
        if (it == fit.end()) return fallback;
        if (!it->is_number())
            throw InputError(file, std::string("field 'fit.") + key + "' must be a number");
        return it->get<double>();
    };
    if (const auto it = fit.find("source"); it != fit.end()) {
        if (!it->is_string()) throw InputError(file, "field 'fit.source' must be a string");
        info.source = it->get<std::string>();
    }
    info.rmse = number("rmse", -1.0);
    info.psnr_srgb = number("psnr_srgb", -1.0);
    info.seconds = number("seconds", -1.0);
    if (fit.contains("samples"))
        info.samples = static_cast<std::size_t>(integer_field(
            fit, "samples", file, 0, std::numeric_limits<long long>::max(), "fit.samples"));
    return info;
}

}  // namespace

std::string_view plane_encoding_name(PlaneEncoding e) {
    switch (e) {
        case PlaneEncoding::Png8: return "png8";
        case PlaneEncoding::Png16: return "png16";
        case PlaneEncoding::ExrHalf: break;
    }
    return "exr-half";
}

std::optional<PlaneEncoding> plane_encoding_from_name(std::string_view name) {
    for (PlaneEncoding e : {PlaneEncoding::ExrHalf, PlaneEncoding::Png8, PlaneEncoding::Png16})
        if (plane_encoding_name(e) == name) return e;
    return std::nullopt;
}

std::size_t material_parameter_bytes(const Material& m, PlaneEncoding encoding) {
    if (encoding == PlaneEncoding::ExrHalf) return m.stored_floats() * 2;
    const std::size_t bytes = encoding == PlaneEncoding::Png8 ? 1 : 2;
    return m.stored_texels() * static_cast<std::size_t>(group_count(m)) * 3 * bytes;
}

std::string half_precision_problem(const Material& m) {
    constexpr float kHalfMax = 65504.f;
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        for (int c = 0; c < m.channels(); ++c)
            for (const float v : m.layers[l].planes[c])
                if (!(std::fabs(v) <= kHalfMax)) {
                    char value[32];
                    std::snprintf(value, sizeof value, "%.6g", double(v));
                    return "layer " + std::to_string(l) + " channel " +
                           std::string(channel_name(static_cast<Channel>(c))) + " holds " + value;
                }
    return {};
}

void write_material(const Material& m, const fs::path& folder) {
    write_material(m, folder, PlaneEncoding::ExrHalf);
}

void write_material(const Material& m, const fs::path& folder, PlaneEncoding encoding) {
    validate(m, folder.string());
    if (fs::exists(folder) && !fs::exists(folder / "material.json"))
        throw InputError(folder, "exists and is not an .lvst material folder; not overwriting it");
    // What the readers would refuse is not written: a value a half float cannot hold, a fit
    // record that JSON would store as null.
    if (encoding == PlaneEncoding::ExrHalf)
        if (const std::string problem = half_precision_problem(m); !problem.empty())
            throw InputError(folder, problem + ", beyond half precision (65504); not writing "
                                               "it as half floats (png16 keeps its range)");
    for (const auto& [name, value] : {std::pair{"rmse", m.fit.rmse},
                                      std::pair{"psnr_srgb", m.fit.psnr_srgb},
                                      std::pair{"seconds", m.fit.seconds}})
        if (!std::isfinite(value))
            throw InputError(folder, std::string("the fit's ") + name +
                                         " is not finite (the data's values overflow?); not "
                                         "writing a material no reader would take");

    const bool png = encoding != PlaneEncoding::ExrHalf;
    json doc;
    doc["format"] = "lvst";
    doc["version"] = png ? 3 : 2;  // the oldest version that reads it
    if (png) doc["encoding"] = std::string(plane_encoding_name(encoding));
    doc["width"] = m.width;
    doc["height"] = m.height;
    doc["tileable"] = m.tileable;
    doc["brdf"] = std::string(brdf_model_name(m.brdf));
    doc["transmittance"] = std::string(transmittance_name(m.transmittance));
    doc["shadow_correlation"] = m.shadow_correlation;
    doc["phase_weight"] = m.phase_weight;
    doc["slope_variance"] = m.slope_variance;
    doc["color_space"] = "linear";
    doc["channels"] = json::array();
    for (int c = 0; c < m.channels(); ++c)
        doc["channels"].push_back(std::string(channel_name(static_cast<Channel>(c))));
    doc["layers"] = json::array();
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const TexelRect& e = m.layers[l].extent;
        // The extent repeats the EXR's data window for readers that look at the JSON first
        // (PNGs have none: there it is the only record of where the layer lies).
        json entry = {{"height", m.layers[l].height}, {"extent", {e.x, e.y, e.width, e.height}}};
        if (!png) entry["file"] = layer_file_name(l);
        doc["layers"].push_back(entry);
    }
    if (m.surface_height) doc["surface_height"] = *m.surface_height;
    doc["fit"] = {{"source", m.fit.source},
                  {"rmse", m.fit.rmse},
                  {"psnr_srgb", m.fit.psnr_srgb},
                  {"seconds", m.fit.seconds},
                  {"samples", m.fit.samples}};

    io::remove_stale_temporaries(folder);
    const fs::path temp = sibling_temp(folder, "tmp");
    std::error_code ec;
    try {
        // One folder, beside the output: a missing parent is an error (output_policy.hpp).
        fs::create_directory(temp, ec);
        if (ec) throw InputError(folder, "cannot write: " + ec.message());
        for (std::size_t l = 0; l < m.layers.size(); ++l) {
            if (png)
                write_layer_png(m, m.layers[l], l, temp, encoding == PlaneEncoding::Png8 ? 8 : 16,
                                doc["layers"][l]);
            else
                write_layer_exr(m, m.layers[l], temp / layer_file_name(l));
        }
        std::ofstream json_out(temp / "material.json");
        json_out << doc.dump(2) << "\n";
        json_out.close();
        if (!json_out)
            throw InputError(folder / "material.json",
                             std::string("cannot write: ") + std::strerror(errno));
    } catch (const InputError& e) {
        // The messages name the files as the user will find them, not the hidden temporary.
        const std::string why = io::shown_as(e.what(), temp, folder);
        fs::remove_all(temp, ec);
        throw InputError(why);
    } catch (...) {
        fs::remove_all(temp, ec);
        throw;
    }
    io::replace_folder_with(temp, folder);
}

Material read_material(const fs::path& folder, PlaneEncoding* encoding_out) {
    const fs::path json_file = folder / "material.json";
    if (!fs::is_directory(folder))
        throw InputError(folder, "not an .lvst material folder (no such directory)");
    refuse_unusual_file(json_file);
    std::ifstream in(json_file);
    if (!in) throw InputError(json_file, "cannot open (is this an .lvst folder?)");
    json doc;
    try {
        doc = json::parse(in);
    } catch (const json::exception& e) {
        throw InputError(json_file, "invalid JSON: " + io::without_library_tag(e.what()));
    }
    // Every lookup below assumes an object: value() and find() on a number or an array would
    // throw nlohmann's own exception instead of naming the file.
    if (!doc.is_object())
        throw InputError(json_file, "not an lvst material (not a JSON object)");
    if (const auto format = doc.find("format");
        format == doc.end() || !format->is_string() || *format != "lvst")
        throw InputError(json_file, "not an lvst material (field 'format' is not \"lvst\")");
    const long long version = integer_field(doc, "version", json_file, 1,
                                            std::numeric_limits<long long>::max(), "version");
    if (version > kLvstFormatVersion)
        throw InputError(json_file, "format version " + std::to_string(version) +
                                        " is newer than this build reads (" +
                                        std::to_string(kLvstFormatVersion) + ")");
    PlaneEncoding encoding = PlaneEncoding::ExrHalf;
    if (const auto it = doc.find("encoding"); it != doc.end()) {
        const auto e = it->is_string() ? plane_encoding_from_name(it->get<std::string>())
                                       : std::nullopt;
        if (!e)
            throw InputError(json_file,
                             "field 'encoding' must be \"exr-half\", \"png8\" or \"png16\"");
        encoding = *e;
    }
    if (encoding_out) *encoding_out = encoding;
    Material m;
    m.width = static_cast<int>(integer_field(doc, "width", json_file, 1, 65536, "width"));
    m.height = static_cast<int>(integer_field(doc, "height", json_file, 1, 65536, "height"));
    m.tileable = field<bool>(doc, "tileable", json_file);
    const auto brdf = brdf_model_from_name(field<std::string>(doc, "brdf", json_file));
    if (!brdf) throw InputError(json_file, "field 'brdf' must be \"diffuse\" or \"lafortune\"");
    m.brdf = *brdf;
    // Files written before these fields existed hold the discrete, independent model.
    if (doc.contains("transmittance")) {
        const auto t = transmittance_from_name(field<std::string>(doc, "transmittance", json_file));
        if (!t)
            throw InputError(json_file, "field 'transmittance' must be \"discrete\" or \"slab\"");
        m.transmittance = *t;
    }
    if (doc.contains("shadow_correlation"))
        m.shadow_correlation = field<float>(doc, "shadow_correlation", json_file);
    if (doc.contains("phase_weight")) m.phase_weight = field<float>(doc, "phase_weight", json_file);
    if (doc.contains("slope_variance"))
        m.slope_variance = field<float>(doc, "slope_variance", json_file);
    const json layers = field<json>(doc, "layers", json_file);
    if (!layers.is_array() || layers.empty())
        throw InputError(json_file, "field 'layers' must be a non-empty array");
    for (const auto& entry : layers) {
        Layer layer;
        layer.height = field<float>(entry, "height", json_file);
        if (encoding != PlaneEncoding::ExrHalf) {
            // PNGs carry no data window: the extent comes from material.json alone.
            const auto it = entry.find("extent");
            if (it == entry.end() || !it->is_array() || it->size() != 4 ||
                !std::all_of(it->begin(), it->end(), [](const json& v) {
                    return v.is_number_integer() && std::abs(v.get<long long>()) <= (1 << 20);
                }))
                throw InputError(json_file, "a layer's 'extent' must be [x, y, width, height]");
            layer.extent = {(*it)[0].get<int>(), (*it)[1].get<int>(), (*it)[2].get<int>(),
                            (*it)[3].get<int>()};
            if (!(layer.extent.width > 0 && layer.extent.height > 0) ||
                !layer.extent.contains(m.window()) || layer.extent.width > 16 * m.width + 4096 ||
                layer.extent.height > 16 * m.height + 4096)
                throw InputError(json_file, "a layer's extent must contain the window (and be "
                                            "of plausible size)");
            read_layer_png(m, layer, entry, folder, encoding == PlaneEncoding::Png8 ? 8 : 16,
                           json_file);
            m.layers.push_back(std::move(layer));
            continue;
        }
        const auto file = field<std::string>(entry, "file", json_file);
        if (file.find("..") != std::string::npos || fs::path(file).is_absolute())
            throw InputError(json_file, "layer file '" + file + "' must lie inside the folder");
        read_layer_exr(m, layer, folder / file);
        if (const auto it = entry.find("extent"); it != entry.end()) {
            const TexelRect& e = layer.extent;
            if (!it->is_array() || it->size() != 4 || *it != json{e.x, e.y, e.width, e.height})
                throw InputError(
                    json_file, "layer '" + file + "': extent disagrees with the EXR's data window");
        }
        m.layers.push_back(std::move(layer));
    }
    if (const auto it = doc.find("surface_height"); it != doc.end()) {
        if (!it->is_number())
            throw InputError(json_file, "field 'surface_height' must be a number (texels)");
        m.surface_height = it->get<float>();
    }
    if (const auto it = doc.find("fit"); it != doc.end() && it->is_object())
        m.fit = read_fit_info(*it, json_file);
    validate(m, folder.string());
    return m;
}

}  // namespace lvst
