#include <lvst/io/material_folder.hpp>

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>


#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <lvst/runtime/error.hpp>

#include <lvst/io/temporary_names.hpp>

namespace lvst {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string layer_file_name(std::size_t index) {
    char name[32];
    std::snprintf(name, sizeof name, "layer_%02zu.exr", index);
    return name;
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
    if (!out || !out->open(file.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) || !out->close())
        throw InputError(file,
                         "cannot write layer image: " + (out ? out->geterror() : OIIO::geterror()));
}

void read_layer_exr(const Material& m, Layer& layer, const fs::path& file) {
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

std::size_t material_parameter_bytes(const Material& m) { return m.stored_floats() * 2; }

void write_material(const Material& m, const fs::path& folder) {
    validate(m, folder.string());
    if (fs::exists(folder) && !fs::exists(folder / "material.json"))
        throw InputError(folder, "exists and is not an .lvst material folder; not overwriting it");

    json doc;
    doc["format"] = "lvst";
    doc["version"] = kLvstFormatVersion;
    doc["width"] = m.width;
    doc["height"] = m.height;
    doc["tileable"] = m.tileable;
    doc["brdf"] = std::string(brdf_model_name(m.brdf));
    doc["transmittance"] = std::string(transmittance_name(m.transmittance));
    doc["shadow_correlation"] = m.shadow_correlation;
    doc["phase_weight"] = m.phase_weight;
    doc["color_space"] = "linear";
    doc["channels"] = json::array();
    for (int c = 0; c < m.channels(); ++c)
        doc["channels"].push_back(std::string(channel_name(static_cast<Channel>(c))));
    doc["layers"] = json::array();
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const TexelRect& e = m.layers[l].extent;
        // The extent repeats the EXR's data window for readers that look at the JSON first.
        doc["layers"].push_back({{"file", layer_file_name(l)},
                                 {"height", m.layers[l].height},
                                 {"extent", {e.x, e.y, e.width, e.height}}});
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
        fs::create_directories(temp);
        for (std::size_t l = 0; l < m.layers.size(); ++l)
            write_layer_exr(m, m.layers[l], temp / layer_file_name(l));
        std::ofstream json_out(temp / "material.json");
        json_out << doc.dump(2) << "\n";
        json_out.close();
        if (!json_out) throw InputError(temp / "material.json", "cannot write");
    } catch (...) {
        fs::remove_all(temp, ec);
        throw;
    }
    // Swap the finished folder in. A directory cannot replace a non-empty one by rename, so
    // the old one is moved aside first and restored if the second rename fails.
    fs::path backup;
    if (fs::exists(folder)) {
        backup = sibling_temp(folder, "old");
        fs::rename(folder, backup, ec);
        if (ec) {
            const std::string why = ec.message();  // before the clean-up reuses ec
            fs::remove_all(temp, ec);
            throw InputError(folder, "cannot replace existing material: " + why);
        }
    }
    fs::rename(temp, folder, ec);
    if (ec) {
        const std::string why = ec.message();
        if (!backup.empty()) fs::rename(backup, folder, ec);
        fs::remove_all(temp, ec);
        throw InputError(folder, "cannot write material: " + why);
    }
    if (!backup.empty()) fs::remove_all(backup, ec);
}

Material read_material(const fs::path& folder) {
    const fs::path json_file = folder / "material.json";
    if (!fs::is_directory(folder))
        throw InputError(folder, "not an .lvst material folder (no such directory)");
    std::ifstream in(json_file);
    if (!in) throw InputError(json_file, "cannot open (is this an .lvst folder?)");
    json doc;
    try {
        doc = json::parse(in);
    } catch (const json::exception& e) {
        throw InputError(json_file, std::string("invalid JSON: ") + e.what());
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
    const json layers = field<json>(doc, "layers", json_file);
    if (!layers.is_array() || layers.empty())
        throw InputError(json_file, "field 'layers' must be a non-empty array");
    for (const auto& entry : layers) {
        Layer layer;
        layer.height = field<float>(entry, "height", json_file);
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
