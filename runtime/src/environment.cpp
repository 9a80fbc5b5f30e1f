#include <lvst/runtime/environment.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace lvst {

namespace {

// The real SH basis of order 2 at unit n (normalisations sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!)).
std::array<float, 9> sh_basis(glm::vec3 n) {
    constexpr float k0 = 0.282094792f;  // 1 / (2 sqrt(pi))
    constexpr float k1 = 0.488602512f;  // sqrt(3 / (4 pi))
    constexpr float k2 = 1.092548431f;  // sqrt(15 / (4 pi))
    constexpr float k20 = 0.315391565f; // sqrt(5 / (16 pi))
    constexpr float k22 = 0.546274215f; // sqrt(15 / (16 pi))
    return {k0,
            k1 * n.y,
            k1 * n.z,
            k1 * n.x,
            k2 * n.x * n.y,
            k2 * n.y * n.z,
            k20 * (3.f * n.z * n.z - 1.f),
            k2 * n.x * n.z,
            k22 * (n.x * n.x - n.y * n.y)};
}

}  // namespace

glm::vec3 sh_irradiance(const ShEnvironment& env, glm::vec3 n) {
    // A_l / pi per band: 1, 2/3, 1/4 (lvst_sh_irradiance() in lvst_layers.glsl is the same).
    const std::array<float, 9> y = sh_basis(n);
    const auto& c = env.coefficients;
    const glm::vec3 band1 = c[1] * y[1] + c[2] * y[2] + c[3] * y[3];
    const glm::vec3 band2 = c[4] * y[4] + c[5] * y[5] + c[6] * y[6] + c[7] * y[7] + c[8] * y[8];
    return c[0] * y[0] + (2.f / 3.f) * band1 + 0.25f * band2;
}

ShEnvironment sh_constant(glm::vec3 radiance) {
    ShEnvironment env;
    env.coefficients[0] = radiance * (2.f * std::sqrt(std::numbers::pi_v<float>));
    return env;
}

ShEnvironment sh_project(const std::function<glm::vec3(glm::vec3)>& radiance, int rings) {
    rings = std::max(rings, 1);
    const int sectors = 2 * rings;
    // Every cell subtends 4 pi / (rings * sectors): uniform in z = cos theta and in phi.
    const double cell = 4.0 * std::numbers::pi / (double(rings) * sectors);
    std::array<glm::dvec3, 9> sum{};
    for (int i = 0; i < rings; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / rings;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        for (int j = 0; j < sectors; ++j) {
            const double phi = 2.0 * std::numbers::pi * (j + 0.5) / sectors;
            const glm::vec3 w(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
            const glm::dvec3 l(radiance(w));
            const std::array<float, 9> y = sh_basis(w);
            for (int k = 0; k < 9; ++k) sum[k] += l * double(y[k]);
        }
    }
    ShEnvironment env;
    for (int k = 0; k < 9; ++k) env.coefficients[k] = glm::vec3(sum[k] * cell);
    return env;
}

ShEnvironment sh_project_latlong(const RgbImage& latlong) {
    // Each pixel's radiance is constant over its cell (a band of cos theta = z times a range of
    // azimuth), and the basis is integrated over the cell exactly (dOmega = dz dphi), so a
    // constant map gives exactly L00 and any map its coefficients up to float rounding.
    constexpr double k0 = 0.282094792, k1 = 0.488602512, k2 = 1.092548431, k20 = 0.315391565,
                     k22 = 0.546274215;
    const double pi = std::numbers::pi;
    const int w = std::max(1, latlong.width);
    struct Azimuth {
        double p1, cos, sin, cos_sin, cos2;  // integrals of 1, cos, sin, cos sin, cos 2phi
    };
    std::vector<Azimuth> columns(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) {
        const double a = 2.0 * pi * x / w, b = 2.0 * pi * (x + 1) / w;
        columns[static_cast<std::size_t>(x)] = {
            b - a, std::sin(b) - std::sin(a), std::cos(a) - std::cos(b),
            0.5 * (std::sin(b) * std::sin(b) - std::sin(a) * std::sin(a)),
            0.5 * (std::sin(2.0 * b) - std::sin(2.0 * a))};
    }
    // Antiderivatives in z of sqrt(1 - z^2) and z sqrt(1 - z^2).
    const auto root = [](double z) {
        return 0.5 * (z * std::sqrt(std::max(0.0, 1.0 - z * z)) + std::asin(z));
    };
    const auto z_root = [](double z) { return -std::pow(std::max(0.0, 1.0 - z * z), 1.5) / 3.0; };
    std::array<glm::dvec3, 9> sum{};
    for (int y = 0; y < latlong.height; ++y) {
        // Row y spans polar angles pi y / h .. pi (y + 1) / h: z from lo to hi.
        const double hi = std::cos(pi * y / latlong.height);
        const double lo = std::cos(pi * (y + 1) / latlong.height);
        const double i1 = hi - lo, iz = 0.5 * (hi * hi - lo * lo),
                     iz2 = (hi * hi * hi - lo * lo * lo) / 3.0, ir = root(hi) - root(lo),
                     irz = z_root(hi) - z_root(lo), ir2 = i1 - iz2;
        for (int x = 0; x < latlong.width; ++x) {
            const Azimuth& c = columns[static_cast<std::size_t>(x)];
            const double basis[9] = {k0 * i1 * c.p1,
                                     k1 * ir * c.sin,
                                     k1 * iz * c.p1,
                                     k1 * ir * c.cos,
                                     k2 * ir2 * c.cos_sin,
                                     k2 * irz * c.sin,
                                     k20 * (3.0 * iz2 - i1) * c.p1,
                                     k2 * irz * c.cos,
                                     k22 * ir2 * c.cos2};
            const float* p = latlong.pixel(x, y);
            const glm::dvec3 l(p[0], p[1], p[2]);
            for (int k = 0; k < 9; ++k) sum[static_cast<std::size_t>(k)] += l * basis[k];
        }
    }
    ShEnvironment env;
    for (int k = 0; k < 9; ++k)
        env.coefficients[static_cast<std::size_t>(k)] = glm::vec3(sum[static_cast<std::size_t>(k)]);
    return env;
}

ShEnvironment sh_sky(glm::vec3 zenith, glm::vec3 horizon, glm::vec3 ground) {
    return sh_project([&](glm::vec3 w) {
        return w.z >= 0.f ? horizon + (zenith - horizon) * w.z : ground;
    });
}

}  // namespace lvst
