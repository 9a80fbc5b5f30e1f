// lvst_surface.vert -- vertex entry point of the parallax-layers draw (and of the plain
// diffuse baseline): transforms the base mesh and hands the fragment shader its world
// position, tangent frame and texture coordinate. Attribute locations:
//   0 position (object)  1 normal  2 tangent (xyz = dP/du direction, w = +-1: B = w cross(N, T))
//   3 uv (1 = one tile of the material)
#include "lvst_common.glsl"

layout(location = 0) in vec3 lvst_in_position;
layout(location = 1) in vec3 lvst_in_normal;
layout(location = 2) in vec4 lvst_in_tangent;
layout(location = 3) in vec2 lvst_in_uv;

LVST_VARYING_LAYOUT(0) out vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) out vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) out vec4 lvst_v_tangent;
LVST_VARYING_LAYOUT(3) out vec2 lvst_v_uv;

void main() {
    vec4 world = lvst_model * vec4(lvst_in_position, 1.0);
    lvst_v_world = world.xyz;
    lvst_v_normal = mat3(lvst_normal_matrix) * lvst_in_normal;
    lvst_v_tangent = vec4(mat3(lvst_model) * lvst_in_tangent.xyz, lvst_in_tangent.w);
    lvst_v_uv = lvst_in_uv;
    gl_Position = lvst_view_proj * world;
}
