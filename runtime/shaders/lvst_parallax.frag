// lvst_parallax.frag -- entry point 1, parallax layers: one pass over the base mesh. Each
// fragment offsets every layer's lookup by its height along the tangent-space view direction,
// evaluates the BRDF, shadows it by the layers above along the light direction and composites
// the layers front to back (docs/model.md, Rendering). Pair with lvst_surface.vert.
#include "lvst_layers.glsl"

LVST_VARYING_LAYOUT(0) in vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) in vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) in vec4 lvst_v_tangent;
LVST_VARYING_LAYOUT(3) in vec2 lvst_v_uv;

layout(location = 0) out vec4 lvst_out_color;

void main() {
    vec3 t, b, n;
    lvst_tangent_frame(lvst_v_normal, lvst_v_tangent, t, b, n);
    vec3 wo = lvst_to_tangent(lvst_view_direction(lvst_v_world), t, b, n);
    float coverage;
    vec3 lo = lvst_shade_layers_lit(lvst_texel_position(lvst_v_uv), lvst_v_world, t, b, n, wo,
                                    coverage);
    // Alpha is the transmittance of what was drawn: the bottom layer is opaque, so 0.
    lvst_out_color = vec4(lo, 0.0);
}
