#include <lvst/runtime/gl/plane_arrays.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace lvst::gl {

std::string plane_arrays_problem(std::span<const PlaneArray> planes, const Material& m,
                                 const TexelRect& extent) {
    static constexpr std::array<const char*, kPlaneKinds> names = {
        "colour", "attenuation", "normal", "radiance", "specular", "lobe"};
    const int kinds = m.brdf == BrdfModel::Lafortune ? 6 : 4;
    std::array<int, kPlaneKinds> count{};
    for (const PlaneArray& p : planes) {
        const int k = static_cast<int>(p.kind);
        if (k < 0 || k >= kinds) return "a plane of a kind the material does not have";
        const std::string name = names[static_cast<std::size_t>(k)];
        if (++count[static_cast<std::size_t>(k)] > 1) return "two " + name + " planes";
        if (p.width != extent.width || p.height != extent.height || p.layers != m.layer_count())
            return "the " + name + " plane holds " + std::to_string(p.layers) + " layers of " +
                   std::to_string(p.width) + "x" + std::to_string(p.height) + ", the material " +
                   std::to_string(m.layer_count()) + " of " + std::to_string(extent.width) + "x" +
                   std::to_string(extent.height);
        const int chain = 1 + static_cast<int>(std::log2(std::max(1, std::max(p.width, p.height))));
        if (p.levels.empty() || static_cast<int>(p.levels.size()) > chain)
            return "the " + name + " plane has " + std::to_string(p.levels.size()) +
                   " mip levels (1.." + std::to_string(chain) + ")";
        if (p.internal_format == 0 || (!p.compressed && (p.format == 0 || p.type == 0)))
            return "the " + name + " plane names no GL format";
    }
    for (int k = 0; k < kinds; ++k)
        if (count[static_cast<std::size_t>(k)] == 0)
            return std::string("no ") + names[static_cast<std::size_t>(k)] + " plane";
    return {};
}

std::size_t plane_array_bytes(std::span<const PlaneArray> planes) {
    std::size_t bytes = 0;
    for (const PlaneArray& p : planes)
        for (const auto& level : p.levels) bytes += level.size();
    return bytes;
}

}  // namespace lvst::gl
