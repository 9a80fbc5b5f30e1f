#include <lvst/runtime/gl/camera.hpp>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace lvst::gl {

Camera perspective_camera(glm::vec3 eye, glm::vec3 target, glm::vec3 up, float fov_y_deg,
                          float aspect, float near_plane, float far_plane) {
    Camera c;
    c.view_proj = glm::perspective(glm::radians(fov_y_deg), aspect, near_plane, far_plane) *
                  glm::lookAt(eye, target, up);
    c.eye = {eye, 1.f};
    return c;
}

Camera orthographic_camera(glm::vec3 toward_camera, glm::vec3 target, glm::vec3 up,
                           float half_height, float aspect, float depth_range) {
    const glm::vec3 d = glm::normalize(toward_camera);
    const glm::vec3 eye = target + d * depth_range;
    Camera c;
    c.view_proj = glm::ortho(-half_height * aspect, half_height * aspect, -half_height, half_height,
                             0.f, 2.f * depth_range) *
                  glm::lookAt(eye, target, up);
    c.eye = {d, 0.f};
    return c;
}

Camera rectified_camera(glm::vec3 wo, float depth_range) {
    const glm::vec3 d = glm::normalize(wo);
    const float tx = d.x / d.z, ty = d.y / d.z;
    Camera c;
    // A point at height z is seen where its ray along -wo meets z = 0: (x - z tx, y - z ty).
    // Depth grows away from the camera (higher z = nearer).
    c.view_proj =
        glm::mat4(glm::vec4(1.f, 0.f, 0.f, 0.f), glm::vec4(0.f, 1.f, 0.f, 0.f),
                  glm::vec4(-tx, -ty, -1.f / depth_range, 0.f), glm::vec4(0.f, 0.f, 0.f, 1.f));
    c.eye = {d, 0.f};
    return c;
}

Camera orbit_camera(glm::vec4 bounds, float theta_deg, float phi_deg, float distance,
                    float aspect) {
    const float t = glm::radians(theta_deg), p = glm::radians(phi_deg);
    const glm::vec3 dir{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
    const glm::vec3 centre{bounds};
    const float r = bounds.w > 0.f ? bounds.w : 1.f;
    // Fit the sphere in the shorter side of the image.
    const float fit = aspect >= 1.f ? 1.f : 1.f / aspect;
    if (distance <= 0.f) {
        return orthographic_camera(dir, centre, default_up(dir), 1.05f * r * fit, aspect, 3.f * r);
    }
    const float d = std::max(distance, 1.05f) * r;
    const float half_fov = std::asin(std::min(1.f, 1.05f * r / d));
    const float fov = 2.f * glm::degrees(std::atan(std::tan(half_fov) * fit));
    return perspective_camera(centre + dir * d, centre, default_up(dir), fov, aspect,
                              std::max(1e-3f * r, d - 1.5f * r), d + 1.5f * r);
}

glm::vec3 default_up(glm::vec3 dir) {
    const glm::vec3 d = glm::normalize(dir);
    return std::fabs(d.z) > 0.999f ? glm::vec3{0.f, -1.f, 0.f} : glm::vec3{0.f, 0.f, 1.f};
}

}  // namespace lvst::gl
