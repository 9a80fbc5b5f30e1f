// lvst_fins.frag -- entry point 3, fins: the edge-on slice of the layered volume, lit with the
// base normal and faded in as the view grazes the surface (|N.V| from lvst_object_params.w down to
// lvst_object_params.z), so fins appear only near silhouettes where the layers cannot show relief.
// Output is premultiplied: blend with glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA), depth test
// on, depth writes off, no face culling, after the surface draw.
#include "lvst_common.glsl"

LVST_VARYING_LAYOUT(0) in vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) in vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) in vec3 lvst_v_fin;

layout(location = 0) out vec4 lvst_out_color;

void main() {
    vec3 n = normalize(lvst_v_normal);
    vec3 v = lvst_view_direction(lvst_v_world);
    float fade = 1.0 - smoothstep(lvst_object_params.z, lvst_object_params.w, abs(dot(n, v)));
    // Implicit derivatives: with LVST_LOD the slices have mip levels (plain averages are right
    // for premultiplied colour and opacity), without they have one level.
    vec4 slice = texture(lvst_fin_slices, vec3(lvst_v_fin.x, lvst_v_fin.y, lvst_v_fin.z));
    vec4 c = vec4(slice.rgb * lvst_lambert_lights(n, lvst_v_world), slice.a) * fade;
    if (c.a < 1.0 / 512.0) discard;
    lvst_out_color = c;
}
