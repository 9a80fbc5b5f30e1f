#include <lvst/runtime/environment.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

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

ShEnvironment sh_sky(glm::vec3 zenith, glm::vec3 horizon, glm::vec3 ground) {
    return sh_project([&](glm::vec3 w) {
        return w.z >= 0.f ? horizon + (zenith - horizon) * w.z : ground;
    });
}

}  // namespace lvst
