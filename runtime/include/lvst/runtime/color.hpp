#pragma once
// sRGB transfer functions (IEC 61966-2-1), used wherever 8-bit data meets linear radiance.
#include <cmath>
#include <cstdint>

namespace lvst {

inline float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}
inline float linear_to_srgb(float c) {
    if (!(c > 0.f)) return 0.f;  // also maps NaN to 0
    if (c >= 1.f) return 1.f;
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}
// Linear value -> 8-bit sRGB code, rounded to nearest.
inline std::uint8_t linear_to_srgb8(float c) {
    return static_cast<std::uint8_t>(std::lround(linear_to_srgb(c) * 255.f));
}
// 256-entry decode table, built once.
const float* srgb8_to_linear_table();

}  // namespace lvst
