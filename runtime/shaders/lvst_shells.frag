// lvst_shells.frag -- entry point 2, shells: one layer of the material on its offset copy of
// the mesh. The geometry supplies the parallax; the fragment evaluates the layer's BRDF with
// the shadow of the layers above along the light direction (the same lookups as the parallax
// draw) and hands the compositing to the blender. Two alpha modes (a #define):
//   LVST_SHELL_COVERAGE 0 (default): ordered blending, glBlendFunc(GL_ONE, GL_SRC_ALPHA) with
//     the colour Ll_n and alpha = a_n (transmittance): dst = Ll_n + a_n dst, exactly the
//     recursion Lo_n = Ll_n + a_n Lo_{n+1} of docs/model.md, in instance order (bottom first), so no
//     sorting is needed. Fragments with a_n >= LVST_SHELL_ALPHA_CUTOFF are discarded (alpha
//     test), so empty parts of a shell never write depth and never hide what is behind them.
//   LVST_SHELL_COVERAGE 1: alpha-to-coverage on a multisampled target
//     (GL_SAMPLE_ALPHA_TO_COVERAGE, no blending, depth writes on): alpha = 1 - a_n is the
//     fraction of samples covered and the colour is Ll_n / (1 - a_n), so the resolved pixel
//     would be Ll_n + a_n * below if the shells' sample masks were independent; drivers give
//     similar alphas the same samples, so it is an order-independent approximation only.
// With LVST_LOD the lookups read the footprint's mip level, and where the collapsed layer takes
// over (lvst_begin_lod()) the bottom shell draws it and the shells above fade out.
#include "lvst_layers.glsl"

#ifndef LVST_SHELL_COVERAGE
#define LVST_SHELL_COVERAGE 0
#endif
#ifndef LVST_SHELL_ALPHA_CUTOFF
#define LVST_SHELL_ALPHA_CUTOFF 0.998
#endif

LVST_VARYING_LAYOUT(0) in vec3 lvst_v_world;
LVST_VARYING_LAYOUT(1) in vec3 lvst_v_normal;
LVST_VARYING_LAYOUT(2) in vec4 lvst_v_tangent;
LVST_VARYING_LAYOUT(3) in vec2 lvst_v_uv;
LVST_VARYING_LAYOUT(4) flat in int lvst_v_layer;
LVST_VARYING_LAYOUT(5) in vec3 lvst_v_surface;

// The shell's layer: a constant where the program draws one layer (LVST_SHELL_LAYER, see
// lvst_shells.vert), so that its shadow loop unrolls to its lookups.
#if LVST_SHELL_LAYER >= 0
#define LVST_SHELL_INDEX LVST_SHELL_LAYER
#else
#define LVST_SHELL_INDEX lvst_v_layer
#endif

layout(location = 0) out vec4 lvst_out_color;

void main() {
    vec3 t, b, n;
    lvst_tangent_frame(lvst_v_normal, lvst_v_tangent, t, b, n);
    vec3 wo = lvst_to_tangent(lvst_view_direction(lvst_v_world), t, b, n);
    vec3 li;
    vec3 wi = lvst_begin_lights(lvst_v_surface, t, b, n, wo, li);
    vec2 p = lvst_texel_position(lvst_v_uv);
    vec2 view_shift = lvst_parallax_per_height(wo);
    vec2 light_shift = lvst_parallax_per_height(wi);
    // Level of detail: where the collapsed layer takes over entirely, the bottom shell draws
    // it and the others draw nothing (in between, they fade to transparent).
    float collapsed = lvst_begin_lod(p, view_shift, light_shift);
    bool bottom = LVST_SHELL_INDEX == LVST_LAYER_COUNT - 1;
    if (collapsed >= 1.0 && !bottom) discard;
    LvstTexel texel =
        lvst_seen_from(lvst_sample_layer(LVST_SHELL_INDEX, p), lvst_visible_slope_lean(view_shift));
    float shadow = lvst_shadow(LVST_SHELL_INDEX, p, light_shift, lvst_slab_exponent(light_shift),
                               length(view_shift - light_shift));
    // Light past the theta cap fades to 0 at the base surface (wi.z <= 0), as in
    // lvst_shade_layers().
    float horizon = lvst_horizon(wi);
    vec3 ll = horizon > 0.0
                  ? horizon * lvst_layer_reflected(texel, wi, wo, li * shadow,
                                                   lvst_sphere_phase(wi, wo))
                  : vec3(0.0);
#if LVST_MAX_LIGHTS > 1
    ll += lvst_extra_lights_reflected(LVST_SHELL_INDEX, p, texel, wo);
#endif
    // The slab reading: the layer's transmittance along the view ray.
    texel.a = lvst_ray_attenuation(texel.a, lvst_slab_exponent(view_shift));
#if LVST_AMBIENT == 1
    if (any(greaterThan(lvst_ambient.rgb, vec3(0.0))))
        ll += texel.kd * lvst_ambient.rgb * lvst_light_transmittance(LVST_SHELL_INDEX, p, vec2(0.0));
#elif LVST_AMBIENT == 2
    ll += texel.kd * lvst_environment(lvst_normal(texel.nxy)) *
          lvst_light_transmittance(LVST_SHELL_INDEX, p, vec2(0.0));
#endif
#if LVST_COLLAPSE
    if (collapsed > 0.0) {
        // The bottom shell becomes the collapsed layer (opaque, as the bottom layer is), the
        // shells above it transparent.
        vec3 c = bottom ? lvst_shade_collapsed(p, wi, wo, li, light_shift,
                                               lvst_sphere_phase(wi, wo))
                        : vec3(0.0);
        ll = mix(ll, c, collapsed);
        texel.a = mix(texel.a, bottom ? 0.0 : 1.0, collapsed);
    }
#endif
#if LVST_SHELL_COVERAGE
    float opacity = 1.0 - texel.a;
    if (opacity <= 1.0 - LVST_SHELL_ALPHA_CUTOFF) discard;
    lvst_out_color = vec4(ll / opacity, opacity);
#else
    if (texel.a >= LVST_SHELL_ALPHA_CUTOFF) discard;
    lvst_out_color = vec4(ll, texel.a);
#endif
}
