#pragma once
// The fitter's parameter vector and the analytic Jacobian of the layer radiance
// Ll = f(wi, wo) (Li_n + Ld) max(0, N.wi) with respect to it (the paper's Appendix A, with the
// dependence of the Lafortune lobe on the normal's frame included, which Eq. 17 leaves out).
//
// The value itself always comes from the runtime's layer_radiance(), so the fitter's forward
// model is the toolkit's one model evaluation; only the derivatives live here. A test checks
// them against central finite differences of layer_radiance().
#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::fit {

// Parameter layout (the first five are shared by both models, so diffuse is a prefix):
//   0..2 Kd.RGB, 3 N.x, 4 N.y, 5..7 Ks.RGB, 8 C.x, 9 C.y, 10 C.z, 11 k.
// Attenuation and Ld are not in the vector: they are solved by their own linear least squares
// (Eq. 13 and 14).
inline constexpr int kDiffuseParamCount = 5;
inline constexpr int kLafortuneParamCount = 12;
inline constexpr int kMaxParamCount = kLafortuneParamCount;

// The material channel of each entry of the vector, in its order.
inline constexpr Channel kParamChannels[kMaxParamCount] = {
    Channel::KdR, Channel::KdG, Channel::KdB, Channel::Nx, Channel::Ny, Channel::KsR,
    Channel::KsG, Channel::KsB, Channel::Cx,  Channel::Cy, Channel::Cz, Channel::K};

// A slab's d(a^s)/da = s a^(s-1) vanishes at a = 0 for s > 1, where a solve would stay for
// good: derivatives (the EKF's Jacobian, the refinement's gradient) take it at a >= this floor;
// the residual uses the true a^s.
inline constexpr float kSlabDerivativeFloor = 0.02f;

constexpr int param_count(BrdfModel model) {
    return model == BrdfModel::Lafortune ? kLafortuneParamCount : kDiffuseParamCount;
}

inline void pack_params(BrdfModel model, const TexelParams& p, float* theta) {
    theta[0] = p.kd.r;
    theta[1] = p.kd.g;
    theta[2] = p.kd.b;
    theta[3] = p.nx;
    theta[4] = p.ny;
    if (model == BrdfModel::Lafortune) {
        theta[5] = p.ks.r;
        theta[6] = p.ks.g;
        theta[7] = p.ks.b;
        theta[8] = p.cx;
        theta[9] = p.cy;
        theta[10] = p.cz;
        theta[11] = p.k;
    }
}

// Writes the vector's parameters into `p`; a, Ld (and, for diffuse, the lobe) are left as they are.
inline void unpack_params(BrdfModel model, const float* theta, TexelParams& p) {
    p.kd = {theta[0], theta[1], theta[2]};
    p.nx = theta[3];
    p.ny = theta[4];
    if (model == BrdfModel::Lafortune) {
        p.ks = {theta[5], theta[6], theta[7]};
        p.cx = theta[8];
        p.cy = theta[9];
        p.cz = theta[10];
        p.k = theta[11];
    }
}

// Bounds that keep the model evaluable and the solver out of its traps: a normal within ~64
// degrees of +Z (N.z stays away from 0, where dN.z/dN.xy blows up), non-negative albedos, a
// positive Cz and an exponent in [1, 100] (k < 1 makes the lobe's derivative unbounded at
// base -> 0; a large k only under- or overflows).
struct ParamBounds {
    float max_normal_xy = 0.9f;
    float max_albedo = 4.f;
    float max_lobe_coefficient = 1.f;  // |C| <= 1 keeps the lobe base <= 1 (Cauchy-Schwarz)
    float min_exponent = 1.f;
    float max_exponent = 100.f;
};

inline void clamp_params(BrdfModel model, float* theta, const ParamBounds& b = {}) {
    for (int c = 0; c < 3; ++c) theta[c] = std::clamp(theta[c], 0.f, b.max_albedo);
    const float r = std::sqrt(theta[3] * theta[3] + theta[4] * theta[4]);
    if (r > b.max_normal_xy) {
        theta[3] *= b.max_normal_xy / r;
        theta[4] *= b.max_normal_xy / r;
    }
    if (model == BrdfModel::Lafortune) {
        for (int c = 5; c < 8; ++c) theta[c] = std::clamp(theta[c], 0.f, b.max_albedo);
        theta[8] = std::clamp(theta[8], -b.max_lobe_coefficient, b.max_lobe_coefficient);
        theta[9] = std::clamp(theta[9], -b.max_lobe_coefficient, b.max_lobe_coefficient);
        theta[10] = std::clamp(theta[10], 0.01f, b.max_lobe_coefficient);
        theta[11] = std::clamp(theta[11], b.min_exponent, b.max_exponent);
    }
}

namespace detail {

// A direction in the normal's frame (brdf.hpp's to_normal_frame) and its derivatives with
// respect to N.x and N.y, where N = (nx, ny, sqrt(1 - nx^2 - ny^2)).
struct LocalDirection {
    glm::vec3 v, d_nx, d_ny;
};

inline LocalDirection local_direction(float nx, float ny, float nz, const glm::vec3& w) {
    const float s = 1.f / (1.f + nz);
    const float dnz_dx = -nx / nz, dnz_dy = -ny / nz;
    const float ds_dx = -s * s * dnz_dx, ds_dy = -s * s * dnz_dy;
    LocalDirection l;
    l.v = {w.x * (1.f - nx * nx * s) - w.y * nx * ny * s - w.z * nx,
           -w.x * nx * ny * s + w.y * (1.f - ny * ny * s) - w.z * ny,
           nx * w.x + ny * w.y + nz * w.z};
    l.d_nx = {w.x * (-2.f * nx * s - nx * nx * ds_dx) - w.y * (ny * s + nx * ny * ds_dx) - w.z,
              -w.x * (ny * s + nx * ny * ds_dx) - w.y * ny * ny * ds_dx, w.x + w.z * dnz_dx};
    l.d_ny = {-w.x * nx * nx * ds_dy - w.y * (nx * s + nx * ny * ds_dy),
              -w.x * (nx * s + nx * ny * ds_dy) + w.y * (-2.f * ny * s - ny * ny * ds_dy) - w.z,
              w.y + w.z * dnz_dy};
    return l;
}

// d N'.xy / d N.xy for the visible normal N' = u / |u|, u = N + N.z lean (visible_normal()),
// N.z = sqrt(1 - N.x^2 - N.y^2).
struct LeanJacobian {
    float dx_dx, dx_dy, dy_dx, dy_dy;  // d N'.x / d N.x, d N'.x / d N.y, ...
};
inline LeanJacobian lean_jacobian(const TexelParams& p, glm::vec2 lean) {
    const float nz = std::sqrt(std::fmax(0.f, 1.f - p.nx * p.nx - p.ny * p.ny));
    const glm::vec3 u{p.nx + nz * lean.x, p.ny + nz * lean.y, nz};
    const float len = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
    const glm::vec3 s = u / len;
    if (!(nz > 0.f)) return {1.f / len, 0.f, 0.f, 1.f / len};
    const float dz_dx = -p.nx / nz, dz_dy = -p.ny / nz;
    const glm::vec3 du_dx{1.f + lean.x * dz_dx, lean.y * dz_dx, dz_dx};
    const glm::vec3 du_dy{lean.x * dz_dy, 1.f + lean.y * dz_dy, dz_dy};
    // d (u / |u|) = (du - s (s . du)) / |u|
    const glm::vec3 ds_dx = (du_dx - s * glm::dot(s, du_dx)) / len;
    const glm::vec3 ds_dy = (du_dy - s * glm::dot(s, du_dy)) / len;
    return {ds_dx.x, ds_dy.x, ds_dx.y, ds_dy.y};
}

}  // namespace detail

// Ll (RGB) from the runtime's layer_radiance(), and jac[c][j] = d Ll_c / d theta_j for the
// model's param_count() parameters. Where N.wi <= 0 the radiance is 0 and so is the Jacobian.
// `p` must satisfy clamp_params() (|N.xy| < 1).
inline glm::vec3 layer_radiance_jacobian(BrdfModel model, const TexelParams& p, const glm::vec3& wi,
                                         const glm::vec3& wo, float light_reaching,
                                         std::array<std::array<float, kMaxParamCount>, 3>& jac) {
    const int np = param_count(model);
    for (auto& row : jac) std::fill(row.begin(), row.begin() + np, 0.f);
    const glm::vec3 value = layer_radiance(model, p, wi, wo, light_reaching);

    const float nz2 = 1.f - p.nx * p.nx - p.ny * p.ny;
    const float nz = nz2 > 0.f ? std::sqrt(nz2) : 0.f;
    const float cos_i = p.nx * wi.x + p.ny * wi.y + nz * wi.z;
    if (cos_i <= 0.f || nz <= 0.f) return value;
    const float e = light_reaching + p.ld;  // irradiance factor (Li_n + Ld)
    const float dcos_dx = wi.x - wi.z * p.nx / nz;
    const float dcos_dy = wi.y - wi.z * p.ny / nz;

    glm::vec3 f = p.kd;
    float lobe = 0.f, dlobe_dx = 0.f, dlobe_dy = 0.f;
    if (model == BrdfModel::Lafortune) {
        const detail::LocalDirection i = detail::local_direction(p.nx, p.ny, nz, wi);
        const detail::LocalDirection o = detail::local_direction(p.nx, p.ny, nz, wo);
        const glm::vec3 c{p.cx, p.cy, p.cz};
        const float base = glm::dot(c, o.v * i.v);
        lobe = lafortune_lobe_power(base, p.k);
        f += p.ks * lobe;
        if (lobe > 0.f) {
            // d base^k = k base^(k-1) d base = k (lobe / base) d base; base > tiny here.
            const float k_over = p.k * lobe / base;
            dlobe_dx = k_over * glm::dot(c, o.d_nx * i.v + o.v * i.d_nx);
            dlobe_dy = k_over * glm::dot(c, o.d_ny * i.v + o.v * i.d_ny);
            const float ec = e * cos_i;
            const float log_base = std::log(base);
            for (int ch = 0; ch < 3; ++ch) {
                const float ks = p.ks[ch];
                jac[ch][5 + ch] = lobe * ec;
                jac[ch][8] = ks * k_over * o.v.x * i.v.x * ec;
                jac[ch][9] = ks * k_over * o.v.y * i.v.y * ec;
                jac[ch][10] = ks * k_over * o.v.z * i.v.z * ec;
                jac[ch][11] = ks * lobe * log_base * ec;
            }
        }
    }
    for (int ch = 0; ch < 3; ++ch) {
        jac[ch][ch] = e * cos_i;
        const float ks = model == BrdfModel::Lafortune ? p.ks[ch] : 0.f;
        jac[ch][3] = e * (f[ch] * dcos_dx + ks * dlobe_dx * cos_i);
        jac[ch][4] = e * (f[ch] * dcos_dy + ks * dlobe_dy * cos_i);
    }
    return value;
}

// The derivatives of the layer radiance with respect to the material-wide constants of the
// reading (Material::phase_weight, slope_variance), for the joint refinement.
struct ReadingDerivatives {
    glm::vec3 phase_weight{0.f};
    glm::vec3 slope_variance{0.f};
};

// The same for the material's reading of the layer radiance, evaluate.hpp's layer_reflected():
// with a particle phase w, (1 - w) Ll_surface + w P(g) (Li_n + Ld) Kd, whose Kd entries gain
// w P (Li_n + Ld). The value is layer_reflected()'s, bit for bit, unless `reading` is given
// while the slope variance is 0: the normal is then renormalised once more (a rounding apart).
inline glm::vec3 layer_reflected_jacobian(const Material& m, const TexelParams& p,
                                          const RayGeometry& g, float light_reaching,
                                          std::array<std::array<float, kMaxParamCount>, 3>& jac,
                                          ReadingDerivatives* reading = nullptr) {
    glm::vec3 surface;
    if (m.slope_variance > 0.f || reading) {
        // Shaded with the visible normal N' (visible_normal()): the Jacobian with respect to
        // N'.xy, times d N'.xy / d N.xy.
        const float sv = m.slope_variance;
        const glm::vec2 lean = visible_slope_lean(sv, g.view_shift);
        const TexelParams seen = visible_normal(p, lean);
        surface = layer_radiance_jacobian(m.brdf, seen, g.dirs.wi, g.dirs.wo, light_reaching, jac);
        if (reading) {
            // d N' / d s = d N' / d lean . d lean / d s, lean = s t / sqrt(q), q = 1 + 0.64 s |t|^2,
            // N' = u / |u|, u = N + N.z lean.
            const glm::vec2 t = g.view_shift;
            const float tt = t.x * t.x + t.y * t.y;
            const float q = 1.f + 0.64f * sv * tt;
            const glm::vec2 dlean = t * ((1.f - 0.32f * sv * tt / q) / std::sqrt(q));
            const float nz = std::sqrt(std::fmax(0.f, 1.f - p.nx * p.nx - p.ny * p.ny));
            const glm::vec3 u{p.nx + nz * lean.x, p.ny + nz * lean.y, nz};
            const float len = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
            const float sx = u.x / len, sy = u.y / len;
            const float k = nz / len;
            const float dx = k * ((1.f - sx * sx) * dlean.x - sx * sy * dlean.y);
            const float dy = k * (-sx * sy * dlean.x + (1.f - sy * sy) * dlean.y);
            for (int ch = 0; ch < 3; ++ch)
                reading->slope_variance[ch] = jac[ch][3] * dx + jac[ch][4] * dy;
        }
        const detail::LeanJacobian d = detail::lean_jacobian(p, lean);
        for (auto& row : jac) {
            const float j3 = row[3], j4 = row[4];
            row[3] = j3 * d.dx_dx + j4 * d.dy_dx;
            row[4] = j3 * d.dx_dy + j4 * d.dy_dy;
        }
    } else {
        surface = layer_radiance_jacobian(m.brdf, p, g.dirs.wi, g.dirs.wo, light_reaching, jac);
    }
    const float w = m.phase_weight;
    const glm::vec3 particles = (g.phase * (light_reaching + p.ld)) * p.kd;
    if (reading) {
        reading->phase_weight = particles - surface;
        reading->slope_variance *= 1.f - w;
    }
    if (!(w > 0.f)) return surface;
    const float share = w * g.phase * (light_reaching + p.ld);
    const int np = param_count(m.brdf);
    for (int ch = 0; ch < 3; ++ch) {
        for (int j = 0; j < np; ++j) jac[ch][j] *= 1.f - w;
        jac[ch][ch] += share;
    }
    return reading ? (1.f - w) * surface + w * particles : layer_reflected(m, p, g, light_reaching);
}

}  // namespace lvst::fit
