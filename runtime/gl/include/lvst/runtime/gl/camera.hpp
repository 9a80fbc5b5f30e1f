#pragma once
// Cameras as the shaders need them: a world -> clip matrix and the "eye" (w = 1: a position,
// perspective; w = 0: the unit direction toward the camera, orthographic). No GL needed.
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace lvst::gl {

struct Camera {
    glm::mat4 view_proj{1.f};
    glm::vec4 eye{0.f, 0.f, 1.f, 0.f};
};

// Looking from `eye` at `target`, vertical field of view in degrees, aspect = width / height.
Camera perspective_camera(glm::vec3 eye, glm::vec3 target, glm::vec3 up, float fov_y_deg,
                          float aspect, float near_plane, float far_plane);

// Parallel projection along -toward_camera, showing a window of height 2 * half_height around
// `target`; depth covers +-depth_range around it.
Camera orthographic_camera(glm::vec3 toward_camera, glm::vec3 target, glm::vec3 up,
                           float half_height, float aspect, float depth_range);

// The shear-warp camera of docs/model.md, Parallax, for the plane mesh (make_plane): a parallel
// projection along -wo onto the plane z = 0 itself, so that framebuffer pixel (x, y) of a W x H
// target (y = 0 the bottom row) is the ray meeting the reference plane at texel position (x, y) of
// a W x H material: exactly the pixels of lvst::render_rectified. `wo.z` must be > 0.
Camera rectified_camera(glm::vec3 wo, float depth_range = 4.f);

// A camera on the bounding sphere `bounds` (xyz centre, w radius) of a mesh, looking at its
// centre from direction (theta, phi) in degrees (docs/model.md convention in world coordinates, so
// for the plane mesh it is the material's tangent frame). distance <= 0: orthographic, framing
// the sphere; otherwise perspective from `distance` bounding radii.
Camera orbit_camera(glm::vec4 bounds, float theta_deg, float phi_deg, float distance, float aspect);

// A sensible up vector for a camera looking along -dir: +Z, or -Y when dir is nearly +-Z (so a
// top view of the plane shows the material with row 0 at the top, as stored).
glm::vec3 default_up(glm::vec3 dir);

}  // namespace lvst::gl
