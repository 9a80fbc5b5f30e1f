#pragma once
// An environment light as order-2 spherical harmonics (docs/model.md, Environment): nine RGB
// coefficients of the incident radiance, and its irradiance at a normal by the closed form of
// Ramamoorthi & Hanrahan, An Efficient Representation for Irradiance Environment Maps,
// SIGGRAPH 2001: the clamped cosine convolves band l by A_0 = pi, A_1 = 2 pi / 3,
// A_2 = pi / 4, and an order-2 radiance function is reproduced exactly.
#include <array>
#include <functional>

#include <glm/vec3.hpp>

#include <lvst/runtime/image.hpp>

namespace lvst {

// Coefficients L_lm of the real SH basis, in the order every engine stores them:
//   0: Y00  1: Y1-1 (y)  2: Y10 (z)  3: Y11 (x)  4: Y2-2 (xy)  5: Y2-1 (yz)  6: Y20 (3z^2 - 1)
//   7: Y21 (xz)  8: Y22 (x^2 - y^2)
// Directions in the frame the caller shades in (the tangent frame for the CPU model, the
// world for the GLSL library: docs/integration.md). All zero: no environment light.
struct ShEnvironment {
    std::array<glm::vec3, 9> coefficients{};
};

// E(n) / pi for unit n: what a diffuse texel of albedo 1 reflects under the environment (the
// model's units carry no 1/pi, docs/model.md), so a constant radiance L gives L at every n.
glm::vec3 sh_irradiance(const ShEnvironment& env, glm::vec3 n);

// The environment of constant radiance L in every direction: L00 = L sqrt(4 pi), the rest 0.
ShEnvironment sh_constant(glm::vec3 radiance);

// Projects a radiance function of the unit direction onto the basis by the midpoint rule on
// `rings` x 2 `rings` cells equal in solid angle (uniform in cos theta and phi); deterministic.
ShEnvironment sh_project(const std::function<glm::vec3(glm::vec3)>& radiance, int rings = 64);

// Projects a latitude-longitude (equirectangular) map of radiance onto the basis, each pixel's
// radiance taken as constant over its cell and the basis integrated over the cell exactly (a
// constant map gives L00 alone). Row 0 looks up (+Z) and the last row down, row y spanning polar
// angles pi y / height to pi (y + 1) / height; column x is centred on the azimuth
// phi = 2 pi (x + 0.5) / width, measured from +X toward +Y as direction_from_degrees() does.
// `latlong` is linear RGB of any size (2:1 is usual); directions in the frame the map is given
// in (the world for the GLSL library). Deterministic.
ShEnvironment sh_project_latlong(const RgbImage& latlong);

// A sky: radiance `zenith` straight up, blending linearly in z to `horizon` at z = 0, and
// `ground` below (z < 0), projected with sh_project. Up is +Z.
ShEnvironment sh_sky(glm::vec3 zenith, glm::vec3 horizon, glm::vec3 ground);

}  // namespace lvst
