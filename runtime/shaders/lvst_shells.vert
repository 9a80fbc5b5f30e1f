// lvst_shells.vert -- entry point 2, shells: the layers drawn as N offset copies of the mesh
// along the normal. Either in ONE instanced draw of LVST_LAYER_COUNT instances (LVST_SHELL_LAYER
// -1, the default): instance i draws layer N-1-i, i.e. the bottom layer first, so that GL's
// in-order instance rasterisation composites the shells from back to front without sorting;
// or one draw per layer, bottom first, each with a program built for its layer
// (LVST_SHELL_LAYER n: the layer's index is a constant, which unrolls its shadow lookups;
// llvmpipe, 4 layers: 0.7x the frame time of the instanced draw). Same attributes as
// lvst_surface.vert.
#include "lvst_common.glsl"

layout(location = 0) in vec3 lvst_in_position;
layout(location = 1) in vec3 lvst_in_normal;
layout(location = 2) in vec4 lvst_in_tangent;
layout(location = 3) in vec2 lvst_in_uv;

LVST_VARYING_LAYOUT(0) out vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) out vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) out vec4 lvst_v_tangent;
LVST_VARYING_LAYOUT(3) out vec2 lvst_v_uv;
LVST_VARYING_LAYOUT(4) flat out int lvst_v_layer;
// The world position of the mesh surface under the shell's point: point lights are aimed at
// from there, as lvst_parallax.frag does for every layer (docs/model.md, Lights).
LVST_VARYING_LAYOUT(5) out vec3 lvst_v_surface;

void main() {
#if LVST_SHELL_LAYER >= 0
    int layer = LVST_SHELL_LAYER;
#else
    int layer = LVST_LAYER_COUNT - 1 - LVST_INSTANCE_ID;
#endif
    // Heights are in texel units; lvst_object_params.x converts them to object units.
    vec3 offset = normalize(lvst_in_normal) * (lvst_layer_height[layer].x * lvst_object_params.x);
    vec4 world = lvst_model * vec4(lvst_in_position + offset, 1.0);
    lvst_v_world = world.xyz;
    lvst_v_surface = (lvst_model * vec4(lvst_in_position, 1.0)).xyz;
    lvst_v_normal = mat3(lvst_normal_matrix) * lvst_in_normal;
    lvst_v_tangent = vec4(mat3(lvst_model) * lvst_in_tangent.xyz, lvst_in_tangent.w);
    lvst_v_uv = lvst_in_uv;
    lvst_v_layer = layer;
    gl_Position = lvst_view_proj * world;
}
