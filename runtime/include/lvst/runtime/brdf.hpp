#pragma once
// The per-texel reflectance of docs/model.md, BRDF: the diffuse and the one-lobe diagonal Lafortune
// BRDFs, evaluated in the frame of the texel's normal. These inline functions are the single
// definition used by the CPU model, the fitter's forward model and (transcribed) the GLSL
// library; tests hold them together.
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <lvst/runtime/material.hpp>

namespace lvst {

// All parameters of one texel of one layer (bilinearly sampled or read directly).
struct TexelParams {
    glm::vec3 kd{0.5f};
    float a = 1.f;
    float ld = 0.f;
    float nx = 0.f, ny = 0.f;
    glm::vec3 ks{0.f};
    float cx = -1.f, cy = -1.f, cz = 1.f;
    float k = 1.f;

    // Unit normal from the stored (Nx, Ny); N.z >= 0 always.
    glm::vec3 normal() const {
        const float z2 = 1.f - nx * nx - ny * ny;
        const float z = z2 > 0.f ? std::sqrt(z2) : 0.f;
        glm::vec3 n{nx, ny, z};
        const float len = std::sqrt(nx * nx + ny * ny + z * z);
        return len > 0.f ? n / len : glm::vec3{0.f, 0.f, 1.f};
    }
};

// The frame of a normal N: the minimal rotation that takes +Z to N, applied to +X and +Y.
// Being a closed form of N alone (no "pick any perpendicular" branch), it is smooth in N and
// identical in C++ and GLSL. Returns w expressed in that frame.
inline glm::vec3 to_normal_frame(const glm::vec3& n, const glm::vec3& w) {
    const float s = 1.f / (1.f + n.z);  // n.z > 0 for every stored normal
    const glm::vec3 t{1.f - n.x * n.x * s, -n.x * n.y * s, -n.x};
    const glm::vec3 b{-n.x * n.y * s, 1.f - n.y * n.y * s, -n.y};
    return {glm::dot(t, w), glm::dot(b, w), glm::dot(n, w)};
}

// max(0, base)^k without the traps of pow near 0 (docs/model.md, BRDF): 0 for base <= tiny, and
// exp/log otherwise so large exponents underflow to 0 instead of producing denormal storms or NaN.
inline float lafortune_lobe_power(float base, float k) {
    constexpr float kTiny = 1e-12f;
    return base > kTiny ? std::exp(k * std::log(base)) : 0.f;
}

// The lobe value max(0, Cx ox ix + Cy oy iy + Cz oz iz)^k for directions already in the
// normal's frame.
inline float lafortune_lobe(const TexelParams& p, const glm::vec3& i_local,
                            const glm::vec3& o_local) {
    const float base = p.cx * o_local.x * i_local.x + p.cy * o_local.y * i_local.y +
                       p.cz * o_local.z * i_local.z;
    return lafortune_lobe_power(base, p.k);
}

// f(wi, wo) for world-frame (tangent-frame) directions.
inline glm::vec3 evaluate_brdf(BrdfModel model, const TexelParams& p, const glm::vec3& n,
                               const glm::vec3& wi, const glm::vec3& wo) {
    if (model == BrdfModel::Diffuse) return p.kd;
    const glm::vec3 i = to_normal_frame(n, wi);
    const glm::vec3 o = to_normal_frame(n, wo);
    return p.kd + p.ks * lafortune_lobe(p, i, o);
}

// The layer radiance Ll = f * (Li_n + Ld) * max(0, N.wi) of docs/model.md, Rendering.
inline glm::vec3 layer_radiance(BrdfModel model, const TexelParams& p, const glm::vec3& wi,
                                const glm::vec3& wo, float light_reaching) {
    const glm::vec3 n = p.normal();
    const float cos_i = glm::dot(n, wi);
    if (cos_i <= 0.f) return glm::vec3{0.f};
    return evaluate_brdf(model, p, n, wi, wo) * ((light_reaching + p.ld) * cos_i);
}

}  // namespace lvst
