// lvst_fins.vert -- entry point 3, fins: quads standing on the mesh edges, extruded along the
// normal from the bottom layer's height to the top layer's. Attribute locations:
//   0 position (object, on the base surface)  1 normal
//   2 fin: x = coordinate along the slice (tiles, repeats), y = 0 at the bottom / 1 at the top,
//          z = slice index in lvst_fin_slices
#include "lvst_common.glsl"

layout(location = 0) in vec3 lvst_in_position;
layout(location = 1) in vec3 lvst_in_normal;
layout(location = 2) in vec4 lvst_in_fin;

out vec3 lvst_v_world;
out vec3 lvst_v_normal;
out vec3 lvst_v_fin;

void main() {
    float bottom = lvst_layer_height[LVST_LAYER_COUNT - 1].x;
    float top = lvst_layer_height[0].x;
    float h = mix(bottom, top, lvst_in_fin.y);
    vec3 offset = normalize(lvst_in_normal) * (h * lvst_params.y);
    vec4 world = lvst_model * vec4(lvst_in_position + offset, 1.0);
    lvst_v_world = world.xyz;
    lvst_v_normal = mat3(lvst_normal_matrix) * lvst_in_normal;
    lvst_v_fin = lvst_in_fin.xyz;
    gl_Position = lvst_view_proj * world;
}
