#include <lvst/asset/material_ktx2.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <lvst/asset/block_codec.hpp>
#include <lvst/asset/ktx2_file.hpp>
#include <lvst/runtime/gl/layer_mips.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>

#ifndef LVST_ASSET_VERSION
#error "LVST_ASSET_VERSION is set by runtime/asset/CMakeLists.txt"
#endif

namespace lvst::asset {

namespace {

std::string number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

// Built by appending: GCC 12 reports a false -Wrestrict on "\"" + std::string.
std::string quote(std::string_view s) {
    std::string q(1, '"');
    q.append(s).push_back('"');
    return q;
}

// The "LVSTmaterial" key/value entry: what the arrays hold and how to read them back.
std::string material_json(const Material& m, const KindExport& k, const gl::LayerSliceLevel& base,
                          const TexelRect& extent) {
    const PlaneKindInfo& info = plane_kind_info(k.kind);
    const bool stored_as_value = format_info(k.format).is_float;
    std::string j = "{\"kind\":" + quote(info.name) + ",\"channels\":[";
    for (int c = 0; c < info.components; ++c)
        j.append(c ? "," : "").append(quote(channel_name(info.channels[std::size_t(c)])));
    j += "],\"format\":" + quote(format_info(k.format).name);
    j += ",\"offset\":" + number(stored_as_value ? 0.0 : k.offset);
    j += ",\"scale\":" + number(stored_as_value ? 1.0 : k.scale);
    j += ",\"brdf\":" + quote(brdf_model_name(m.brdf));
    j += ",\"transmittance\":" + quote(transmittance_name(m.transmittance));
    j += ",\"window\":[" + std::to_string(m.width) + "," + std::to_string(m.height) + "]";
    j += ",\"extent\":[" + std::to_string(extent.x) + "," + std::to_string(extent.y) + "," +
         std::to_string(base.width) + "," + std::to_string(base.height) + "]";
    j += std::string(",\"tileable\":") + (m.tileable ? "true" : "false");
    j += ",\"heights\":[";
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        j.append(l ? "," : "").append(number(m.layers[l].height));
    j += "],\"layer_extents\":[";
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const TexelRect& e = m.layers[l].extent;
        j.append(l ? ",[" : "[").append(std::to_string(e.x)).append(",");
        j.append(std::to_string(e.y)).append(",").append(std::to_string(e.width)).append(",");
        j.append(std::to_string(e.height)).append("]");
    }
    j += "],\"surface_height\":" + number(mesh_surface_height(m));
    j += ",\"shadow_correlation\":" + number(m.shadow_correlation);
    j += ",\"phase_weight\":" + number(m.phase_weight);
    j += ",\"slope_variance\":" + number(m.slope_variance);
    j += "}";
    return j;
}

// The stored components of `values` (parameter units) for a format: as they are for half
// floats, else (v - offset) / scale.
std::vector<float> to_stored(std::vector<float> values, GpuFormat f, float offset, float scale) {
    if (!format_info(f).is_float)
        for (float& v : values) v = (v - offset) / scale;
    return values;
}

std::vector<float> to_values(std::vector<float> stored, GpuFormat f, float offset, float scale) {
    if (!format_info(f).is_float)
        for (float& v : stored) v = offset + scale * v;
    return stored;
}

// Encodes the base level of every layer in `f` (into `encoded`, layer 0 first) and measures it.
FormatMeasurement measure(const gl::LayerSliceLevel& base, PlaneKind k, GpuFormat f, int spl,
                          int layers, float offset, float scale, double tolerance,
                          std::vector<std::uint8_t>& encoded) {
    encoded.clear();
    const int comps = plane_kind_info(k).components;
    FormatMeasurement r{f, 0, 0, 0, false};
    double sum = 0;
    std::size_t count = 0;
    for (int l = 0; l < layers; ++l) {
        const std::vector<float> values =
            kind_texels(k, base.rgba.data(), base.texel_count(), spl, l);
        const std::vector<std::uint8_t> bytes =
            encode_image(f, base.width, base.height, comps, to_stored(values, f, offset, scale));
        r.bytes += bytes.size();
        encoded.insert(encoded.end(), bytes.begin(), bytes.end());
        const std::vector<float> back =
            to_values(decode_image(f, base.width, base.height, comps, bytes), f, offset, scale);
        for (std::size_t i = 0; i < values.size(); ++i) {
            const double e = double(back[i]) - double(values[i]);
            sum += e * e;
            r.max_error = std::max(r.max_error, std::abs(e));
        }
        count += values.size();
    }
    r.rmse = count ? std::sqrt(sum / double(count)) : 0.0;
    r.within = r.rmse <= tolerance;
    return r;
}

}  // namespace

std::vector<float> kind_texels(PlaneKind k, const float* slices, std::size_t texels, int spl,
                               int layer) {
    const PlaneKindInfo& info = plane_kind_info(k);
    const float* s =
        slices + (std::size_t(layer) * std::size_t(spl) + std::size_t(info.slice)) * texels * 4;
    std::vector<float> out(texels * std::size_t(info.components));
    for (std::size_t t = 0; t < texels; ++t)
        for (int c = 0; c < info.components; ++c)
            out[t * std::size_t(info.components) + std::size_t(c)] =
                s[t * 4 + std::size_t(info.first + c)];
    return out;
}

MaterialKtx2 export_material_ktx2(const Material& m, Compression c) {
    const int spl = gl::slices_per_layer(m.brdf);
    const TexelRect extent = gl::texture_extent(m);
    const int layers = m.layer_count();
    const int stack[] = {layers};
    // The runtime's own mip chain: each layer's channels averaged weighted by what is seen of it
    // from above, so that the levels composite to the mean of what the texels below do.
    const std::vector<gl::LayerSliceLevel> levels =
        gl::build_layer_mips({extent.width, extent.height, gl::pack_layer_slices(m)}, spl, stack);
    const gl::LayerSliceLevel& base = levels.front();

    MaterialKtx2 out;
    out.width = base.width;
    out.height = base.height;
    out.layers = layers;
    out.levels = int(levels.size());
    for (const gl::LayerSliceLevel& level : levels) out.runtime_half_bytes += level.rgba.size() * 2;
    for (const PlaneKind kind : plane_kinds(m.brdf)) {
        const PlaneKindInfo& info = plane_kind_info(kind);
        KindExport k{kind, GpuFormat::RGBA16F, 0.f, 1.f, 0.0, {}, {}, 0, 0, 0};
        // The encoded range: the kind's own, widened to the data's.
        float lo = info.lo, hi = info.hi;
        for (int l = 0; l < layers; ++l)
            for (const float v : kind_texels(kind, base.rgba.data(), base.texel_count(), spl, l)) {
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
        k.offset = lo;
        k.scale = hi - lo > std::numeric_limits<float>::min() ? hi - lo : 1.f;
        k.tolerance = info.tolerance * double(k.scale);
        const std::span<const GpuFormat> candidates = candidate_formats(kind, c);
        double accepted_bits = -1;
        std::vector<std::uint8_t> encoded, chosen_base;  // the chosen format's base level
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const double bits = bits_per_texel(candidates[i]);
            if (accepted_bits >= 0 && bits > accepted_bits) break;
            k.measured.push_back(measure(base, kind, candidates[i], spl, layers, k.offset,
                                         k.scale, k.tolerance, encoded));
            const FormatMeasurement& f = k.measured.back();
            const bool last = i + 1 == candidates.size();
            if (f.within || last || candidates.size() == 1) {
                if (accepted_bits < 0 || f.rmse < k.chosen.rmse) {
                    k.chosen = f;
                    chosen_base.swap(encoded);
                }
                if (accepted_bits < 0) accepted_bits = bits;
            }
        }
        k.format = k.chosen.format;

        Ktx2Texture t;
        t.format = k.format;
        t.width = base.width;
        t.height = base.height;
        t.layers = layers;
        t.colour = kind == PlaneKind::Colour || kind == PlaneKind::Specular;
        for (const gl::LayerSliceLevel& level : levels) {
            std::vector<std::uint8_t> bytes;
            if (&level == &base) bytes.swap(chosen_base);  // encoded while measuring
            for (int l = 0; l < layers && &level != &base; ++l) {
                const std::vector<std::uint8_t> image = encode_image(
                    k.format, level.width, level.height, info.components,
                    to_stored(kind_texels(kind, level.rgba.data(), level.texel_count(), spl, l),
                              k.format, k.offset, k.scale));
                bytes.insert(bytes.end(), image.begin(), image.end());
            }
            k.level_bytes += bytes.size();
            k.half_level_bytes +=
                level.texel_count() * std::size_t(layers) * std::size_t(info.components) * 2;
            t.levels.push_back(std::move(bytes));
        }
        t.key_values = {{"KTXorientation", "rd"},
                        {"KTXwriter", "lvst " LVST_ASSET_VERSION},
                        {"LVSTmaterial", material_json(m, k, base, extent)}};
        out.files.push_back(encode_ktx2(t));
        k.file_bytes = out.files.back().size();
        out.names.emplace_back(info.file);
        out.kinds.push_back(std::move(k));
    }
    return out;
}

void decode_kind_planes(Material& m, const StoredKind& k, const TexelRect& array,
                        std::span<const std::uint8_t> base) {
    const PlaneKindInfo& info = plane_kind_info(k.kind);
    const std::size_t bytes = image_bytes(k.format, array.width, array.height);
    if (base.size() != bytes * std::size_t(m.layer_count()))
        throw std::invalid_argument("decode_kind_planes: the base level has the wrong length");
    for (int l = 0; l < m.layer_count(); ++l) {
        Layer& layer = m.layers[std::size_t(l)];
        const TexelRect& e = layer.extent;
        if (!array.contains(e))
            throw std::invalid_argument("decode_kind_planes: a layer lies outside the arrays");
        const std::vector<float> v =
            to_values(decode_image(k.format, array.width, array.height, info.components,
                                   base.subspan(std::size_t(l) * bytes, bytes)),
                      k.format, k.offset, k.scale);
        for (int y = 0; y < e.height; ++y)
            for (int x = 0; x < e.width; ++x) {
                const std::size_t src = std::size_t(y + e.y - array.y) * std::size_t(array.width) +
                                        std::size_t(x + e.x - array.x);
                const std::size_t dst = std::size_t(y) * std::size_t(e.width) + std::size_t(x);
                for (int c = 0; c < info.components; ++c)
                    layer.plane(info.channels[std::size_t(c)])[dst] =
                        v[src * std::size_t(info.components) + std::size_t(c)];
            }
        if (k.kind == PlaneKind::Attenuation)
            for (float& a : layer.plane(Channel::A)) a = std::clamp(a, 0.f, 1.f);
        if (k.kind == PlaneKind::Normal) {
            auto nx = layer.plane(Channel::Nx);
            auto ny = layer.plane(Channel::Ny);
            for (std::size_t t = 0; t < nx.size(); ++t) {
                const float r = std::sqrt(nx[t] * nx[t] + ny[t] * ny[t]);
                if (r > 1.f) nx[t] /= r, ny[t] /= r;
            }
        }
    }
}

Material decoded_material(const Material& m, const MaterialKtx2& ktx) {
    Material out = m;
    const TexelRect array = gl::texture_extent(m);
    for (std::size_t i = 0; i < ktx.kinds.size(); ++i) {
        const KindExport& k = ktx.kinds[i];
        const Ktx2Texture t = decode_ktx2(ktx.files[i]);
        decode_kind_planes(out, {k.kind, k.format, k.offset, k.scale}, array, t.levels.front());
    }
    return out;
}

}  // namespace lvst::asset
