#include <lvst/asset/material_ktx2.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <lvst/asset/block_codec.hpp>
#include <lvst/asset/ktx2_file.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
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

// A kind's offsets or scales in JSON: one number when its components share it (every kind but
// the Lafortune ones), else one per component; `fixed` (>= 0) instead, for half floats.
std::string component_json(const ComponentValues& v, int components, float fixed) {
    if (fixed >= 0.f) return number(fixed);
    if (std::all_of(v.begin(), v.begin() + components, [&](float x) { return x == v[0]; }))
        return number(v[0]);
    std::string j = "[";
    for (int c = 0; c < components; ++c) j.append(c ? "," : "").append(number(v[std::size_t(c)]));
    return j + "]";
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
    j += ",\"offset\":" + component_json(k.offset, info.components, stored_as_value ? 0.f : -1.f);
    j += ",\"scale\":" + component_json(k.scale, info.components, stored_as_value ? 1.f : -1.f);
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

// The stored components of `values` (parameter units, `components` per texel) for a format: as
// they are for half floats, else (v - offset[c]) / scale[c].
std::vector<float> to_stored(std::vector<float> values, int components, GpuFormat f,
                             const ComponentValues& offset, const ComponentValues& scale) {
    if (!format_info(f).is_float)
        for (std::size_t i = 0; i < values.size(); ++i) {
            const std::size_t c = i % std::size_t(components);
            values[i] = (values[i] - offset[c]) / scale[c];
        }
    return values;
}

std::vector<float> to_values(std::vector<float> stored, int components, GpuFormat f,
                             const ComponentValues& offset, const ComponentValues& scale) {
    if (!format_info(f).is_float)
        for (std::size_t i = 0; i < stored.size(); ++i) {
            const std::size_t c = i % std::size_t(components);
            stored[i] = offset[c] + scale[c] * stored[i];
        }
    return stored;
}

// The scales a format stores a kind's values with, given the kind's ranges: ASTC HDR keeps the
// values' own size (offset subtracted, so that they are >= 0), where its floating point holds
// small values as closely as large ones; the others map each range onto [0, 1].
ComponentValues stored_scale(GpuFormat f, const ComponentValues& range) {
    return format_info(f).is_hdr ? ComponentValues{1.f, 1.f, 1.f, 1.f} : range;
}

// Encodes the base level of every layer in `f` (into `encoded`, layer 0 first) and measures its
// error in parameter units (the renders are measured by the caller).
FormatMeasurement measure(const gl::LayerSliceLevel& base, PlaneKind k, GpuFormat f, int spl,
                          int layers, const ComponentValues& offset, const ComponentValues& scale,
                          std::vector<std::uint8_t>& encoded) {
    encoded.clear();
    const int comps = plane_kind_info(k).components;
    FormatMeasurement r;
    r.format = f;
    double sum = 0;
    std::size_t count = 0;
    for (int l = 0; l < layers; ++l) {
        const std::vector<float> values =
            kind_texels(k, base.rgba.data(), base.texel_count(), spl, l);
        const std::vector<std::uint8_t> bytes = encode_image(
            f, base.width, base.height, comps, to_stored(values, comps, f, offset, scale));
        r.bytes += bytes.size();
        encoded.insert(encoded.end(), bytes.begin(), bytes.end());
        const std::vector<float> back = to_values(
            decode_image(f, base.width, base.height, comps, bytes), comps, f, offset, scale);
        for (std::size_t i = 0; i < values.size(); ++i) {
            const double e = double(back[i]) - double(values[i]);
            sum += e * e;
            r.max_error = std::max(r.max_error, std::abs(e));
        }
        count += values.size();
    }
    r.rmse = count ? std::sqrt(sum / double(count)) : 0.0;
    return r;
}

// The renders the choice of formats compares (kRenderProbePairs pairs at evenly spaced pixels
// of the window): views from overhead to 75 degrees around the azimuths, each lit from its
// mirror direction (highlights) and from the side (shadows across the layers).
struct RenderProbe {
    std::vector<RayGeometry> geometry;
    std::vector<glm::vec2> pixels;
    EvalOptions options;
};

RenderProbe make_probe(const Material& m) {
    RenderProbe p;
    p.options.shadows = true;
    const float views[kRenderProbePairs / 2][2] = {{0.f, 0.f},    {30.f, 20.f},  {30.f, 200.f},
                                                   {55.f, 110.f}, {55.f, 290.f}, {75.f, 45.f}};
    for (const auto& v : views) {
        const float lights[2][2] = {{std::max(v[0], 20.f), v[1] + 180.f}, {50.f, v[1] + 90.f}};
        for (const auto& l : lights)
            p.geometry.push_back(
                make_ray_geometry(DirectionPair::from_degrees(l[0], l[1], v[0], v[1]), p.options));
    }
    const int sx = std::min(m.width, kRenderProbeSide), sy = std::min(m.height, kRenderProbeSide);
    for (int j = 0; j < sy; ++j)
        for (int i = 0; i < sx; ++i)
            p.pixels.push_back({std::floor((float(i) + 0.5f) * float(m.width) / float(sx)),
                                std::floor((float(j) + 0.5f) * float(m.height) / float(sy))});
    return p;
}

// The probe's renders of `m`, as 8-bit sRGB codes (pair by pair, pixel by pixel, RGB).
std::vector<std::uint8_t> probe_codes(const Material& m, const RenderProbe& p) {
    std::vector<std::uint8_t> codes;
    codes.reserve(p.geometry.size() * p.pixels.size() * 3);
    for (const RayGeometry& g : p.geometry)
        for (const glm::vec2 q : p.pixels) {
            const glm::vec3 lo = evaluate_ray(m, g, p.options, q).radiance;
            for (int c = 0; c < 3; ++c) codes.push_back(std::uint8_t(linear_to_srgb8(lo[c])));
        }
    return codes;
}

double psnr_of(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double e = double(a[i]) - double(b[i]);
        sum += e * e;
    }
    return sum > 0 ? 10.0 * std::log10(255.0 * 255.0 * double(a.size()) / sum)
                   : std::numeric_limits<double>::infinity();
}

// Puts kind `k`'s planes of `from` back into `to` (the same stack).
void restore_kind(Material& to, const Material& from, PlaneKind k) {
    const PlaneKindInfo& info = plane_kind_info(k);
    for (std::size_t l = 0; l < to.layers.size(); ++l)
        for (int c = 0; c < info.components; ++c) {
            const Channel ch = info.channels[std::size_t(c)];
            const auto src = from.layers[l].plane(ch);
            std::copy(src.begin(), src.end(), to.layers[l].plane(ch).begin());
        }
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

MaterialKtx2 export_material_ktx2(const Material& m, Compression c, double kind_psnr) {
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
    const RenderProbe probe = make_probe(m);
    const std::vector<std::uint8_t> reference = probe_codes(m, probe);
    Material probed = m;  // one kind at a time decoded from a candidate
    for (const PlaneKind kind : plane_kinds(m.brdf)) {
        const PlaneKindInfo& info = plane_kind_info(kind);
        KindExport k;
        k.kind = kind;
        // The encoded range: the kind's own, widened to the data's; and each component's.
        float lo = info.lo, hi = info.hi;
        float component_lo[4], component_hi[4];
        std::fill(std::begin(component_lo), std::end(component_lo), info.lo);
        std::fill(std::begin(component_hi), std::end(component_hi), info.hi);
        for (int l = 0; l < layers; ++l) {
            const std::vector<float> values =
                kind_texels(kind, base.rgba.data(), base.texel_count(), spl, l);
            for (std::size_t i = 0; i < values.size(); ++i) {
                const std::size_t comp = i % std::size_t(info.components);
                component_lo[comp] = std::min(component_lo[comp], values[i]);
                component_hi[comp] = std::max(component_hi[comp], values[i]);
                lo = std::min(lo, values[i]);
                hi = std::max(hi, values[i]);
            }
        }
        const auto span_of = [](float a, float b) {
            return b - a > std::numeric_limits<float>::min() ? b - a : 1.f;
        };
        const float range = span_of(lo, hi);
        // One range for a kind in one unit; for the Lafortune kinds (the specular albedos and
        // their exponent in one file, the lobe's axes) each component's own, so that an
        // exponent's range does not set the albedos' steps.
        ComponentValues ranges{range, range, range, range};
        k.offset = {lo, lo, lo, lo};
        if (info.lafortune)
            for (std::size_t comp = 0; comp < std::size_t(info.components); ++comp) {
                k.offset[comp] = component_lo[comp];
                ranges[comp] = span_of(component_lo[comp], component_hi[comp]);
            }
        const std::span<const GpuFormat> candidates = candidate_formats(kind, c);
        double accepted_bits = -1;
        std::vector<std::uint8_t> encoded, chosen_base;  // the chosen format's base level
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const double bits = bits_per_texel(candidates[i]);
            if (accepted_bits >= 0 && bits > accepted_bits) break;
            const ComponentValues scale = stored_scale(candidates[i], ranges);
            FormatMeasurement f =
                measure(base, kind, candidates[i], spl, layers, k.offset, scale, encoded);
            // The renders with this kind alone decoded from the candidate (as a loader does),
            // then the kind's planes put back.
            decode_kind_planes(probed, {kind, candidates[i], k.offset, scale}, extent, encoded);
            f.render_psnr = psnr_of(probe_codes(probed, probe), reference);
            f.within = f.render_psnr >= kind_psnr;
            restore_kind(probed, m, kind);
            k.measured.push_back(f);
            const bool last = i + 1 == candidates.size();
            if (f.within || last || candidates.size() == 1) {
                if (accepted_bits < 0 || f.render_psnr > k.chosen.render_psnr) {
                    k.chosen = f;
                    chosen_base.swap(encoded);
                }
                if (accepted_bits < 0) accepted_bits = bits;
            }
        }
        k.format = k.chosen.format;
        k.scale = stored_scale(k.format, ranges);
        if (format_info(k.format).is_float) k.offset = {0.f, 0.f, 0.f, 0.f};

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
                              info.components, k.format, k.offset, k.scale));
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
                      info.components, k.format, k.offset, k.scale);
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
