#include <lvst/synth/coord_map.hpp>

#include <atomic>
#include <cmath>
#include <string>
#include <system_error>


#include <OpenImageIO/imageio.h>

#include <lvst/io/parallel.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::synth {

namespace fs = std::filesystem;

bool is_valid(const CoordMap& map) {
    if (map.width <= 0 || map.height <= 0 || map.exemplar_width <= 0 || map.exemplar_height <= 0)
        return false;
    if (map.x.size() != map.texel_count() || map.y.size() != map.texel_count()) return false;
    for (std::size_t i = 0; i < map.texel_count(); ++i)
        if (map.x[i] < 0 || map.x[i] >= map.exemplar_width || map.y[i] < 0 ||
            map.y[i] >= map.exemplar_height)
            return false;
    return true;
}

Material apply_coord_map(const Material& exemplar_in, const CoordMap& map, bool tileable,
                         int threads, const std::string& what, Progress* progress) {
    if (map.exemplar_width != exemplar_in.width || map.exemplar_height != exemplar_in.height)
        throw InputError(what + ": made for a " + std::to_string(map.exemplar_width) + "x" +
                         std::to_string(map.exemplar_height) + " exemplar, the material is " +
                         std::to_string(exemplar_in.width) + "x" + std::to_string(exemplar_in.height));
    if (!is_valid(map)) throw InputError(what + ": sizes or coordinates out of range");
    // Map coordinates address the exemplar's window, the region every layer holds.
    if (exemplar_in.extends_beyond_window()) {
        const Material cropped = crop_to_window(exemplar_in);
        return apply_coord_map(cropped, map, tileable, threads, what, progress);
    }
    const Material& exemplar = exemplar_in;
    Material out;
    out.width = map.width;
    out.height = map.height;
    out.tileable = tileable;
    out.brdf = exemplar.brdf;
    out.transmittance = exemplar.transmittance;
    out.shadow_correlation = exemplar.shadow_correlation;
    out.phase_weight = exemplar.phase_weight;
    out.slope_variance = exemplar.slope_variance;
    out.surface_height = exemplar.surface_height;  // where a mesh carries it, as the exemplar
    out.fit = exemplar.fit;
    out.layers.resize(exemplar.layers.size());
    const std::size_t n = map.texel_count();
    for (std::size_t l = 0; l < exemplar.layers.size(); ++l) {
        const Layer& src = exemplar.layers[l];
        Layer& dst = out.layers[l];
        dst.height = src.height;
        dst.extent = out.window();
        for (int c = 0; c < kChannelCount; ++c)
            if (!src.planes[static_cast<std::size_t>(c)].empty())
                dst.planes[static_cast<std::size_t>(c)].resize(n);
    }
    // One pass over texels gathering every plane: the map is read once per texel.
    if (progress)
        progress->begin("synth: gathering " + std::to_string(exemplar.layers.size()) + " layer(s)",
                        double(n));
    std::atomic<std::size_t> gathered{0};
    parallel_for(n, threads, 1 << 13, [&](std::size_t begin, std::size_t end) {
        // The chunk's source indices once, then a gather per plane.
        std::vector<std::uint32_t> idx(end - begin);
        for (std::size_t i = begin; i < end; ++i) idx[i - begin] = static_cast<std::uint32_t>(map.source(i));
        for (std::size_t l = 0; l < exemplar.layers.size(); ++l) {
            const Layer& src = exemplar.layers[l];
            Layer& dst = out.layers[l];
            for (int c = 0; c < kChannelCount; ++c) {
                const auto& sp = src.planes[static_cast<std::size_t>(c)];
                if (sp.empty()) continue;
                const float* s = sp.data();
                float* dp = dst.planes[static_cast<std::size_t>(c)].data() + begin;
                for (std::size_t i = 0; i < idx.size(); ++i) dp[i] = s[idx[i]];
            }
        }
        const std::size_t now = gathered += end - begin;
        if (progress) progress->update(double(now));
    });
    if (progress) progress->end();
    return out;
}

void write_coord_map(const CoordMap& map, const fs::path& file) {
    if (!is_valid(map)) throw InputError(file, "refusing to write an invalid coordinate map");
    OIIO::ImageSpec spec(map.width, map.height, 2, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"x", "y"};
    spec.alpha_channel = -1;
    spec.attribute("compression", "zip");
    spec.attribute("lvst:exemplar_width", map.exemplar_width);
    spec.attribute("lvst:exemplar_height", map.exemplar_height);
    // An empty DateTime keeps OIIO from stamping the current time: the same synthesis always
    // gives the same bytes.
    spec.attribute("DateTime", "");
    std::vector<float> pixels(map.texel_count() * 2);
    for (std::size_t i = 0; i < map.texel_count(); ++i) {
        pixels[2 * i] = static_cast<float>(map.x[i]);
        pixels[2 * i + 1] = static_cast<float>(map.y[i]);
    }
    const fs::path temp = io::sibling_temp(file, "tmp", /*keep_extension=*/true);
    auto out = OIIO::ImageOutput::create(file.string());  // format from the real extension
    if (!out || !out->open(temp.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) || !out->close()) {
        const std::string why = out ? out->geterror() : OIIO::geterror();
        std::error_code ec;
        fs::remove(temp, ec);
        throw InputError(file, "cannot write coordinate map: " + why);
    }
    io::replace_with(temp, file);
}

CoordMap read_coord_map(const fs::path& file) {
    auto in = OIIO::ImageInput::open(file.string());
    if (!in) throw InputError(file, "cannot open coordinate map: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    const int cx = spec.channelindex("x"), cy = spec.channelindex("y");
    if (cx < 0 || cy < 0) throw InputError(file, "coordinate map lacks channels 'x' and 'y'");
    CoordMap map;
    map.width = spec.width;
    map.height = spec.height;
    map.exemplar_width = spec.get_int_attribute("lvst:exemplar_width", 0);
    map.exemplar_height = spec.get_int_attribute("lvst:exemplar_height", 0);
    if (map.exemplar_width <= 0 || map.exemplar_height <= 0)
        throw InputError(file, "coordinate map lacks the lvst:exemplar_width/height attributes");
    std::vector<float> pixels(map.texel_count() * static_cast<std::size_t>(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()))
        throw InputError(file, "cannot read coordinate map: " + in->geterror());
    map.x.resize(map.texel_count());
    map.y.resize(map.texel_count());
    for (std::size_t i = 0; i < map.texel_count(); ++i) {
        const float fx = pixels[i * static_cast<std::size_t>(spec.nchannels) + cx];
        const float fy = pixels[i * static_cast<std::size_t>(spec.nchannels) + cy];
        if (!(fx >= 0.f && fy >= 0.f && fx < float(map.exemplar_width) &&
              fy < float(map.exemplar_height)) ||
            fx != std::floor(fx) || fy != std::floor(fy))
            throw InputError(file, "coordinate map entry " + std::to_string(i) +
                                       " is not an exemplar texel");
        map.x[i] = static_cast<std::int32_t>(fx);
        map.y[i] = static_cast<std::int32_t>(fy);
    }
    return map;
}

}  // namespace lvst::synth
