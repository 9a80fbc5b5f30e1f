#pragma once
// Several lights and an environment (docs/model.md, Lights and environment), the same structs
// for the CPU model and the GL renderer. The model is linear in every light's radiance, so a
// render under several lights is the sum over the lights of evaluate_ray() with each light's
// direction, plus two terms that come once: the diffuse term Ld, which goes with the first
// light (the key light; it is an absolute radiance, docs/model.md, Rendering, and counting it
// per light would make it depend on how many lights there are), and the environment.
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include <lvst/runtime/environment.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/image.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/parallel_hook.hpp>

namespace lvst {

// The most lights one draw takes, the key light included: the GLSL library's LvstView block
// holds the key light and kMaxLights - 1 more (LVST_MAX_LIGHTS, docs/integration.md).
inline constexpr int kMaxLights = 4;

enum class LightKind { Directional, Point };

struct LightSource {
    LightKind kind = LightKind::Directional;
    // Directional: the direction toward the light (normalised where it is used). Point: its
    // position. In the frame of the caller: the tangent frame in texel units for the CPU model
    // (z = height above the reference plane), the world for the GL renderer.
    glm::vec3 vector{0.f, 0.f, 1.f};
    // Directional: the incident radiance Li. Point: the intensity I; a point at distance d (in
    // the units of `vector`) receives Li = I / d^2.
    glm::vec3 radiance{1.f};
};

struct Lighting {
    // 0..kMaxLights; lights[0] carries Ld. One default light (overhead, Li = 1) to start.
    std::vector<LightSource> lights = std::vector<LightSource>(1);
    glm::vec3 ambient{0.f};                  // constant ambient from above (EvalOptions::ambient)
    std::optional<ShEnvironment> environment;  // added to the ambient (EvalOptions::environment)
};

// Empty when `l` is usable, else what is wrong (more than kMaxLights lights, a value that is
// not finite, a negative radiance or ambient, a zero direction).
std::string lighting_problem(const Lighting& l);

// The direction toward `light` from `point` (unit) and the radiance arriving there.
struct LightIncidence {
    glm::vec3 wi{0.f, 0.f, 1.f};
    glm::vec3 radiance{0.f};
};
LightIncidence light_incidence(const LightSource& light, glm::vec3 point);

// The rectified image of the material seen from `wo` under `lighting` (pixel (x, y) is the ray
// through texel position (x, y); a point light is aimed at from (x, y, 0)). `options` gives the
// shadows and the theta cap; its incident radiance, ambient, environment and diffuse term are
// replaced by the lighting's. With one directional white light of radiance Li, ambient A and no
// environment it is render_rectified() with incident_radiance Li and ambient A, up to float
// rounding (the terms are summed in another order). `lighting` must pass lighting_problem().
RgbImage render_rectified_lit(const Material& m, glm::vec3 wo, const Lighting& lighting,
                              const EvalOptions& options = {}, const ParallelFor& parallel = {},
                              ValidityMask* valid = nullptr);

}  // namespace lvst
