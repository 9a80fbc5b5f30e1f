#pragma once
// IEEE 754 binary16 conversion with round-to-nearest-even, the rounding OpenEXR (Imath::half)
// applies when a `.lvst` layer is written, so that quantize_to_half() and the packed form
// hold exactly what the files hold. (GLM's packHalf rounds differently in the last bit.)
// Bit manipulation after F. Giesen's public-domain float_to_half_fast3_rtne / half_to_float.
#include <cstdint>
#include <cstring>

namespace lvst {

inline std::uint16_t float_to_half(float value) {
    std::uint32_t f;
    std::memcpy(&f, &value, 4);
    const std::uint32_t sign = f & 0x80000000u;
    f ^= sign;
    std::uint32_t h;
    if (f >= (127u + 16u) << 23) {  // >= 65536 (rounds to infinity), infinity or NaN
        h = f > 255u << 23 ? 0x7e00u : 0x7c00u;
    } else if (f < 113u << 23) {  // subnormal or zero as a half
        // Adding a magic number aligns the 10 mantissa bits at the bottom; the FPU's
        // round-to-nearest-even does the rounding.
        const std::uint32_t magic_bits = ((127u - 15u) + (23u - 10u) + 1u) << 23;
        float magic, v;
        std::memcpy(&magic, &magic_bits, 4);
        std::memcpy(&v, &f, 4);
        v += magic;
        std::memcpy(&f, &v, 4);
        h = f - magic_bits;
    } else {
        const std::uint32_t mantissa_odd = (f >> 13) & 1u;
        f += ((15u - 127u) << 23) + 0xfffu;  // rebias the exponent, rounding part 1
        f += mantissa_odd;                   // rounding part 2: ties to even
        h = f >> 13;
    }
    return static_cast<std::uint16_t>(h | (sign >> 16));
}

inline float half_to_float(std::uint16_t half) {
    const std::uint32_t shifted_exponent = 0x7c00u << 13;
    std::uint32_t f = (std::uint32_t{half} & 0x7fffu) << 13;
    const std::uint32_t exponent = shifted_exponent & f;
    f += (127u - 15u) << 23;
    float out;
    if (exponent == shifted_exponent) {  // infinity or NaN
        f += (128u - 16u) << 23;
        std::memcpy(&out, &f, 4);
    } else if (exponent == 0) {  // zero or subnormal: renormalise
        f += 1u << 23;
        const std::uint32_t magic_bits = 113u << 23;
        float magic;
        std::memcpy(&magic, &magic_bits, 4);
        std::memcpy(&out, &f, 4);
        out -= magic;
    } else {
        std::memcpy(&out, &f, 4);
    }
    std::uint32_t bits;
    std::memcpy(&bits, &out, 4);
    bits |= (std::uint32_t{half} & 0x8000u) << 16;
    std::memcpy(&out, &bits, 4);
    return out;
}

// The nearest half float, as a float.
inline float round_to_half(float value) { return half_to_float(float_to_half(value)); }

}  // namespace lvst
