// lvst_fins.vert -- entry point 3, fins: quads standing on the mesh edges, extruded along the
// normal from the bottom layer's height to the top layer's. Attribute locations:
//   0 position (object, on the base surface)  1 normal
//   2 fin: x = coordinate along the slice (tiles, repeats), y = 0 at the bottom / 1 at the top,
//          z = slice index in lvst_fin_slices
#include "lvst_common.glsl"

layout(location = 0) in vec3 lvst_in_position;
layout(location = 1) in vec3 lvst_in_normal;
layout(location = 2) in vec4 lvst_in_fin;

LVST_VARYING_LAYOUT(0) out vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) out vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) out vec3 lvst_v_fin;

void main() {
    float bottom = lvst_layer_height[LVST_LAYER_COUNT - 1].x;
    float top = lvst_layer_height[0].x;
    vec3 n = normalize(lvst_in_normal);
    vec3 base = (lvst_model * vec4(lvst_in_position, 1.0)).xyz;
    vec3 world_n = normalize(mat3(lvst_normal_matrix) * n);
    // Where the fin is faded out entirely (the surface faces the viewer) its top collapses
    // onto its bottom: a quad faded at both ends has no area and costs no fragments. Where
    // only one end is faded the quad loses a corner whose fragments would be invisible.
    bool hidden = abs(dot(world_n, lvst_view_direction(base))) >= lvst_object_params.w;
    float h = mix(bottom, top, hidden ? 0.0 : lvst_in_fin.y);
    vec3 offset = n * (h * lvst_object_params.x);
    vec4 world = lvst_model * vec4(lvst_in_position + offset, 1.0);
    lvst_v_world = world.xyz;
    lvst_v_normal = mat3(lvst_normal_matrix) * lvst_in_normal;
    lvst_v_fin = lvst_in_fin.xyz;
    gl_Position = lvst_view_proj * world;
}
