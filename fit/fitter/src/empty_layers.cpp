#include <lvst/fit/empty_layers.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <lvst/io/text_format.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::fit {
namespace {

using lvst::io::format_text;

void check_options(const EmptyLayerOptions& o) {
    if (!(o.epsilon > 0.f && o.epsilon <= 0.5f))
        throw InputError("empty layers: epsilon " + std::to_string(o.epsilon) +
                         " outside (0, 0.5]");
    if (!(o.theta_cap_deg >= 0.f && o.theta_cap_deg < 90.f))
        throw InputError("empty layers: theta cap " + std::to_string(o.theta_cap_deg) +
                         " degrees outside [0, 90)");
}

float max_abs(std::span<const float> plane) {
    float m = 0.f;
    for (float v : plane) m = std::fmax(m, std::fabs(v));
    return m;
}

// s_o + s_i at most: the exponents of a removed layer's factor along the view and light rays.
double exponent_sum(const Material& m, const EmptyLayerOptions& o) {
    if (m.transmittance == Transmittance::Discrete) return 2.0;
    const double cap = double(o.theta_cap_deg) * std::numbers::pi / 180.0;
    return 2.0 / std::cos(cap);
}

// "1/1024" for the reciprocal of an integer, else the value.
std::string epsilon_text(float eps) {
    const double inv = 1.0 / double(eps);
    if (std::fabs(inv - std::round(inv)) < 1e-6 * inv) return format_text("1/%.0f", inv);
    return format_text("%g", eps);
}

// v >= 0 to two significant digits, rounded up: a stated bound must not shrink in print.
std::string rounded_up(double v) {
    if (!(v > 0.0)) return "0";
    if (!std::isfinite(v)) return "inf";
    const double scale = std::pow(10.0, std::floor(std::log10(v)) - 1.0);
    return format_text("%.3g", std::ceil(v / scale * (1.0 - 1e-12)) * scale);
}

}  // namespace

LayerEmptiness measure_layer_emptiness(const Material& m, int index,
                                       const EmptyLayerOptions& options) {
    check_options(options);
    if (index < 0 || index >= m.layer_count())
        throw std::out_of_range("measure_layer_emptiness: layer " + std::to_string(index) + " of " +
                                std::to_string(m.layer_count()));
    const Layer& layer = m.layers[static_cast<std::size_t>(index)];
    LayerEmptiness e;
    e.bottom = index + 1 == m.layer_count();
    const auto a = layer.plane(Channel::A);
    if (!a.empty()) {
        const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
        e.min_attenuation = *lo;
        e.max_attenuation = *hi;
    }
    float kd = 0.f;
    for (Channel c : {Channel::KdR, Channel::KdG, Channel::KdB})
        kd = std::fmax(kd, max_abs(layer.plane(c)));
    e.max_ld = max_abs(layer.plane(Channel::Ld));
    float lobe = 0.f;
    if (m.brdf == BrdfModel::Lafortune) {
        float ks = 0.f;
        for (Channel c : {Channel::KsR, Channel::KsG, Channel::KsB})
            ks = std::fmax(ks, max_abs(layer.plane(c)));
        if (ks > 0.f) {
            float c_max = 0.f;
            for (Channel c : {Channel::Cx, Channel::Cy, Channel::Cz})
                c_max = std::fmax(c_max, max_abs(layer.plane(c)));
            const auto k = layer.plane(Channel::K);
            float k_min = 0.f, k_max = 0.f;
            if (!k.empty()) {
                const auto [lo, hi] = std::minmax_element(k.begin(), k.end());
                k_min = *lo;
                k_max = *hi;
            }
            // The lobe base is at most c_max; base^k <= max(1, c_max)^k_max for k >= 0.
            const double peak = k_min >= 0.f ? std::pow(std::max(1.0, double(c_max)), double(k_max))
                                             : std::numeric_limits<double>::infinity();
            lobe = static_cast<float>(double(ks) * peak);
        }
    }
    e.reflectance = kd + lobe;
    const float eps = options.epsilon;
    // Also false for NaN: a layer holding non-finite values is never called empty.
    e.empty = !e.bottom && e.min_attenuation >= 1.f - eps && e.max_attenuation <= 1.f &&
              e.reflectance <= eps && std::isfinite(e.max_ld);
    return e;
}

std::vector<int> find_empty_layers(const Material& m, const EmptyLayerOptions& options) {
    check_options(options);
    std::vector<int> empty;
    for (int n = 0; n + 1 < m.layer_count(); ++n)
        if (measure_layer_emptiness(m, n, options).empty) empty.push_back(n);
    return empty;
}

EmptyLayerRemoval remove_empty_layers(Material& m, const EmptyLayerOptions& options) {
    check_options(options);
    EmptyLayerRemoval r;
    r.layers_before = m.layer_count();
    r.epsilon = options.epsilon;
    double transmitted = 1.0;  // prod_e amin_e^(s_o + s_i)
    const double exponents = exponent_sum(m, options);
    for (int n = 0; n + 1 < m.layer_count(); ++n) {
        const LayerEmptiness e = measure_layer_emptiness(m, n, options);
        if (!e.empty) continue;
        r.removed.push_back(n);
        r.heights.push_back(m.layers[static_cast<std::size_t>(n)].height);
        r.bound.light_share += e.reflectance;
        r.bound.ld_share += double(e.reflectance) * e.max_ld;
        transmitted *= std::pow(double(e.min_attenuation), exponents);
    }
    r.bound.absolute = r.bound.light_share + r.bound.ld_share;
    r.bound.relative = 1.0 - transmitted;
    if (r.removed.empty()) return r;

    // Erase from the back so that the earlier indices stay put. Nothing else in a Material
    // refers to a layer by index: extents and planes belong to their layer, heights are
    // absolute, the bottom layer (and so mesh_surface_height()) is never removed.
    for (auto it = r.removed.rbegin(); it != r.removed.rend(); ++it)
        m.layers.erase(m.layers.begin() + *it);

    const std::size_t k = r.removed.size();
    std::string line = "removed ";
    line += std::to_string(k);
    line += k == 1 ? " empty layer (n = " : " empty layers (n = ";
    for (std::size_t i = 0; i < k; ++i) {
        if (i > 0) line += ", ";
        line += std::to_string(r.removed[i] + 1);
    }
    line += " of ";
    line += std::to_string(r.layers_before);
    line += " from the top, at height";
    line += k == 1 ? " " : "s ";
    for (std::size_t i = 0; i < k; ++i) {
        if (i > 0) line += ", ";
        line += format_text("%.2f", r.heights[i]);
    }
    line += "): ";
    line += k == 1 ? "within " : "each within ";
    line += epsilon_text(options.epsilon);
    line += " of transparent and black (a >= ";
    line += format_text("%.5f", 1.0 - double(options.epsilon));
    line += ", reflectance <= ";
    line += format_text("%.5f", double(options.epsilon));
    line += "), so a render at unit light changes by at most ";
    line += rounded_up(r.bound.absolute);
    line += " + ";
    line += rounded_up(100.0 * r.bound.relative);
    line += "% of its value; ";
    line += std::to_string(m.layer_count());
    line += " layer";
    line += m.layer_count() == 1 ? " kept" : "s kept";
    r.explanation = std::move(line);
    return r;
}

}  // namespace lvst::fit
