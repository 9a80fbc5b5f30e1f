#include <lvst/runtime/material.hpp>

#include <array>
#include <cmath>
#include <string>


#include <lvst/runtime/error.hpp>
#include <lvst/runtime/half_float.hpp>

namespace lvst {

namespace {
constexpr std::array<std::string_view, kChannelCount> kChannelNames = {
    "Kd.R", "Kd.G", "Kd.B", "a",   "Ld",  "N.x", "N.y",
    "Ks.R", "Ks.G", "Ks.B", "C.x", "C.y", "C.z", "k"};
}

std::string_view channel_name(Channel c) { return kChannelNames[static_cast<int>(c)]; }

std::optional<Channel> channel_from_name(std::string_view name) {
    for (int i = 0; i < kChannelCount; ++i)
        if (kChannelNames[i] == name) return static_cast<Channel>(i);
    return std::nullopt;
}

std::string_view brdf_model_name(BrdfModel model) {
    return model == BrdfModel::Lafortune ? "lafortune" : "diffuse";
}

std::optional<BrdfModel> brdf_model_from_name(std::string_view name) {
    if (name == "diffuse") return BrdfModel::Diffuse;
    if (name == "lafortune") return BrdfModel::Lafortune;
    return std::nullopt;
}

float channel_default(Channel c) {
    switch (c) {
        case Channel::KdR:
        case Channel::KdG:
        case Channel::KdB:
            return 0.5f;
        case Channel::A:
            return 1.f;
        case Channel::Ld:
        case Channel::Nx:
        case Channel::Ny:
            return 0.f;
        case Channel::KsR:
        case Channel::KsG:
        case Channel::KsB:
            return 0.f;
        case Channel::Cx:
        case Channel::Cy:
            return -1.f;
        case Channel::Cz:
        case Channel::K:
            return 1.f;
    }
    return 0.f;
}

std::size_t Material::stored_texels() const {
    std::size_t n = 0;
    for (const Layer& layer : layers) n += layer.texel_count();
    return n;
}

bool Material::extends_beyond_window() const {
    for (const Layer& layer : layers)
        if (layer.extent != window()) return true;
    return false;
}

std::string_view transmittance_name(Transmittance t) {
    return t == Transmittance::Slab ? "slab" : "discrete";
}

std::optional<Transmittance> transmittance_from_name(std::string_view name) {
    if (name == "discrete") return Transmittance::Discrete;
    if (name == "slab") return Transmittance::Slab;
    return std::nullopt;
}

Material Material::create(int width, int height, BrdfModel brdf, std::span<const float> heights,
                          bool tileable, std::span<const TexelRect> extents) {
    Material m;
    m.width = width;
    m.height = height;
    m.brdf = brdf;
    m.tileable = tileable;
    m.layers.resize(heights.size());
    if (!extents.empty() && extents.size() != heights.size())
        throw InputError("material", "one extent per layer expected");
    for (std::size_t l = 0; l < heights.size(); ++l) {
        Layer& layer = m.layers[l];
        layer.height = heights[l];
        layer.extent = extents.empty() ? m.window() : extents[l];
        if (!layer.extent.contains(m.window()) || (tileable && layer.extent != m.window()))
            throw InputError("material",
                             "layer extent must contain the window (and equal it "
                             "for a tileable material)");
        for (int c = 0; c < channel_count(brdf); ++c)
            layer.planes[c].assign(layer.texel_count(), channel_default(static_cast<Channel>(c)));
    }
    if (!m.layers.empty()) {
        auto a = m.layers.back().plane(Channel::A);
        std::fill(a.begin(), a.end(), 0.f);
    }
    return m;
}

std::string material_problem(const Material& m) {
    if (m.width <= 0 || m.height <= 0 || m.width > 65536 || m.height > 65536)
        return "invalid size " + std::to_string(m.width) + "x" + std::to_string(m.height);
    if (m.layers.empty()) return "material has no layers";
    if (m.surface_height && !std::isfinite(*m.surface_height))
        return "surface height is not finite";
    if (!std::isfinite(m.shadow_correlation) || m.shadow_correlation < 0.f ||
        m.shadow_correlation > 1e4f)
        return "shadow correlation length must be finite and >= 0";
    if (!(m.phase_weight >= 0.f && m.phase_weight <= 1.f))
        return "phase weight must lie in [0, 1]";
    if (!(m.slope_variance >= 0.f && m.slope_variance <= 4.f))
        return "slope variance must lie in [0, 4]";
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const Layer& layer = m.layers[l];
        const std::string where = "layer " + std::to_string(l);
        const TexelRect& e = layer.extent;
        if (!e.contains(m.window()))
            return where + ": extent " + std::to_string(e.width) + "x" + std::to_string(e.height) +
                   " at (" + std::to_string(e.x) + ", " + std::to_string(e.y) +
                   ") does not contain the window";
        if (m.tileable && e != m.window())
            return where + ": a tileable material's layers hold exactly the window";
        // Beyond the window a layer holds what oblique rays meet: never more than a few
        // windows' worth (the bound keeps a corrupt file from asking for huge planes).
        if (e.width > 16 * m.width + 4096 || e.height > 16 * m.height + 4096)
            return where + ": extent is implausibly large";
        const std::size_t n = layer.texel_count();
        if (!std::isfinite(layer.height)) return where + ": height is not finite";
        if (l > 0 && !(layer.height < m.layers[l - 1].height))
            return where + ": heights must strictly decrease from the top layer down";
        for (int c = 0; c < kChannelCount; ++c) {
            const auto& plane = layer.planes[c];
            const auto name = std::string(channel_name(static_cast<Channel>(c)));
            if (c < m.channels()) {
                if (plane.size() != n)
                    return where + ": channel " + name + " has " + std::to_string(plane.size()) +
                           " values, expected " + std::to_string(n);
            } else if (!plane.empty()) {
                return where + ": channel " + name + " is not used by the " +
                       std::string(brdf_model_name(m.brdf)) + " model";
            }
            for (float v : plane)
                if (!std::isfinite(v))
                    return where + ": channel " + name + " holds a non-finite value";
        }
        const auto a = layer.plane(Channel::A);
        const auto nx = layer.plane(Channel::Nx), ny = layer.plane(Channel::Ny);
        // Tolerance: half-float rounding of values that were exactly in range.
        constexpr float kSlack = 1e-3f;
        for (std::size_t i = 0; i < n; ++i) {
            if (a[i] < -kSlack || a[i] > 1.f + kSlack)
                return where + ": attenuation outside [0, 1] at texel " + std::to_string(i);
            if (nx[i] * nx[i] + ny[i] * ny[i] > 1.f + kSlack)
                return where + ": normal with |N.xy| > 1 at texel " + std::to_string(i);
        }
        if (l + 1 == m.layers.size())
            for (std::size_t i = 0; i < n; ++i)
                if (a[i] > kSlack) return where + ": the bottom layer must be opaque (a = 0)";
    }
    return {};
}

void validate(const Material& m, const std::string& what) {
    const std::string problem = material_problem(m);
    if (!problem.empty()) throw InputError(what + ": " + problem);
}

float mesh_surface_height(const Material& m) {
    if (m.surface_height) return *m.surface_height;
    return m.layers.empty() ? 0.f : m.layers.back().height;
}

Material crop_to_window(const Material& m) {
    Material out;
    out.width = m.width;
    out.height = m.height;
    out.tileable = m.tileable;
    out.brdf = m.brdf;
    out.transmittance = m.transmittance;
    out.shadow_correlation = m.shadow_correlation;
    out.phase_weight = m.phase_weight;
    out.slope_variance = m.slope_variance;
    out.fit = m.fit;
    out.surface_height = m.surface_height;
    out.layers.resize(m.layers.size());
    const TexelRect w = m.window();
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        const Layer& in = m.layers[l];
        Layer& layer = out.layers[l];
        layer.height = in.height;
        layer.extent = w;
        for (int c = 0; c < kChannelCount; ++c) {
            if (in.planes[c].empty()) continue;
            layer.planes[c].resize(w.count());
            for (int y = 0; y < w.height; ++y)
                for (int x = 0; x < w.width; ++x)
                    layer.planes[c][w.index(x, y)] = in.planes[c][in.extent.index(x, y)];
        }
    }
    return out;
}

void quantize_to_half(Material& m) {
    for (auto& layer : m.layers)
        for (auto& plane : layer.planes)
            for (float& v : plane) v = round_to_half(v);
}

}  // namespace lvst
