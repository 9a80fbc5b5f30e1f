// lvst_diffuse.frag -- the baseline: a plain diffuse textured surface (one colour lookup,
// Lambert). Not an LVST draw; benchmarks measure the three entry points against it. Pair with
// lvst_surface.vert.
#include "lvst_common.glsl"

LVST_VARYING_LAYOUT(0) in vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) in vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) in vec4 lvst_v_tangent;
LVST_VARYING_LAYOUT(3) in vec2 lvst_v_uv;

layout(location = 0) out vec4 lvst_out_color;

void main() {
    vec3 n = normalize(lvst_v_normal);
    vec3 albedo = texture(lvst_base_color, lvst_v_uv).rgb;
    lvst_out_color = vec4(albedo * lvst_lambert_lights(n, lvst_v_world), 0.0);  // alpha: transmittance
}
