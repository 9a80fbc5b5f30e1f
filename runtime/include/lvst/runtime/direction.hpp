#pragma once
// Directions in the tangent frame of docs/model.md, Conventions: X = +column, Y = +row, Z = out of
// the surface.
#include <cmath>
#include <numbers>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace lvst {

inline constexpr float kDegToRad = std::numbers::pi_v<float> / 180.f;

// (theta, phi) in degrees -> unit vector (sin t cos p, sin t sin p, cos t).
inline glm::vec3 direction_from_degrees(float theta_deg, float phi_deg) {
    const float t = theta_deg * kDegToRad, p = phi_deg * kDegToRad;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// The parallax per unit height, t(w) = (w.x/w.z, w.y/w.z) (docs/model.md, Parallax), with |t|
// capped at tan(theta_cap) so that grazing directions stay finite.
inline glm::vec2 parallax_per_height(const glm::vec3& w, float theta_cap_deg) {
    const float max_len = std::tan(theta_cap_deg * kDegToRad);
    const float z = std::fmax(w.z, 1e-6f);
    glm::vec2 t{w.x / z, w.y / z};
    const float len = std::sqrt(t.x * t.x + t.y * t.y);
    if (len > max_len) t *= max_len / len;
    return t;
}

// One BTF sample's directions: wi toward the light, wo toward the camera.
struct DirectionPair {
    glm::vec3 wi{0.f, 0.f, 1.f};
    glm::vec3 wo{0.f, 0.f, 1.f};

    static DirectionPair from_degrees(float light_theta, float light_phi, float view_theta,
                                      float view_phi) {
        return {direction_from_degrees(light_theta, light_phi),
                direction_from_degrees(view_theta, view_phi)};
    }
};

}  // namespace lvst
