// lvst_layers.glsl -- lookups into the layer texture array, parallax, shadows and the
// front-to-back compositing of docs/model.md (the runtime's evaluate.hpp). No #version, no main().
//
// Positions p are continuous texel positions in the window with texel centres at integers
// (sampling.hpp). The slices start at window position lvst_extent.xy, so the GL texture
// coordinate of p is (p - lvst_extent.xy + 0.5) / slice size; bilinear filtering, the wrap mode
// and the edge padding of the slices then reproduce the CPU's bilinear footprint exactly.
#ifndef LVST_LAYERS_GLSL
#define LVST_LAYERS_GLSL

#include "lvst_common.glsl"
#include "lvst_brdf.glsl"

// t(w) = w.xy / w.z with |t| capped at tan(theta cap) (lvst_material_params.x).
vec2 lvst_parallax_per_height(vec3 w) {
    float z = max(w.z, 1e-6);
    vec2 t = vec2(w.x / z, w.y / z);
    float len = sqrt(t.x * t.x + t.y * t.y);
    if (len > lvst_material_params.x) t *= lvst_material_params.x / len;
    return t;
}

// The key light's share on a mesh, where the light can sink below the local base surface
// (docs/model.md, Rendering): 1 up to the theta cap (every direction a BTF holds: the CPU model
// exactly), then wi.z / cos(cap), linear to 0 at the local horizon and 0 below it. Past the cap
// the parallax, slab exponents and shadows stay those of the cap, so without it the model's
// light stays that of the cap up to the horizon and a cut there is a hard terminator; the
// factor lights the material as at the cap by the flux that still crosses the macro-surface.
float lvst_horizon(vec3 wi) {
    float tan_cap = lvst_material_params.x;
    return clamp(wi.z * sqrt(1.0 + tan_cap * tan_cap), 0.0, 1.0);
}

// Window texel position of a mesh texture coordinate (uv = 1 is one tile / window).
vec2 lvst_texel_position(vec2 uv) { return uv * lvst_size.xy - 0.5; }

float lvst_layer_height_of(int n) { return lvst_layer_height[n].x; }

// The mip level of the lookups (LVST_LOD: set by lvst_begin_lod(); else 0).
float lvst_lod_level = 0.0;

// Slice j of layer n at texel position p, at an explicit level: plain mipmaps of the
// parameters would be a different material (the model is not linear in them), so without
// LVST_LOD level 0, and with it the coverage-preserving levels at the level lvst_begin_lod()
// chose from the fragment's footprint; either way lookups stay legal in loops and branches.
// (An explicit level, not textureGrad: the same isotropic level GL would choose, and on
// llvmpipe textureGrad measured 1.1-1.2x the frame time of textureLod.)
#if LVST_PLANES
// Layer n's texel of a plane at p: array layer n, the components as stored.
vec3 lvst_plane_coord(int n, vec2 p) {
    return vec3((p - lvst_extent.xy + 0.5) * lvst_extent.zw, float(n));
}
// The stored components of kind k mapped to values. A decoded normal outside the unit disc is
// scaled onto it and the attenuation clamped to [0, 1], as the asset's CPU decoding does
// (lvst::asset::decode_kind_planes: compression overshoots by a few codes).
vec4 lvst_plane_value(int k, vec4 stored) {
    return lvst_plane_offset[k] + lvst_plane_scale[k] * stored;
}

float lvst_attenuation(int n, vec2 p) {
    float a = textureLod(lvst_plane_attenuation, lvst_plane_coord(n, p), lvst_lod_level).r;
    return clamp(lvst_plane_offset[1].x + lvst_plane_scale[1].x * a, 0.0, 1.0);
}

// Layer n's stored parameters at p (the lobe only for Lafortune): lvst_sample_layer() below.
LvstTexel lvst_read_layer(int n, vec2 p) {
    LvstTexel t;
    vec3 c = lvst_plane_coord(n, p);
    t.kd = lvst_plane_value(0, textureLod(lvst_plane_colour, c, lvst_lod_level)).rgb;
    t.a = lvst_attenuation(n, p);
    vec2 nxy = lvst_plane_value(2, textureLod(lvst_plane_normal, c, lvst_lod_level)).xy;
    float len = length(nxy);
    t.nxy = len > 1.0 ? nxy / len : nxy;
    t.ld = lvst_plane_value(3, textureLod(lvst_plane_radiance, c, lvst_lod_level)).x;
    t.lit = 1.0;
#if LVST_BRDF_LAFORTUNE
    vec4 s = lvst_plane_value(4, textureLod(lvst_plane_specular, c, lvst_lod_level));
    t.ks = s.rgb;
    t.k = s.a;
    t.c = lvst_plane_value(5, textureLod(lvst_plane_lobe, c, lvst_lod_level)).xyz;
#endif
    return t;
}
#else
vec4 lvst_fetch(int n, int j, vec2 p) {
    vec2 st = (p - lvst_extent.xy + 0.5) * lvst_extent.zw;
    vec3 coord = vec3(st, float(n * LVST_SLICES_PER_LAYER + j));
    return textureLod(lvst_layers, coord, lvst_lod_level);
}

float lvst_attenuation(int n, vec2 p) { return lvst_fetch(n, 0, p).a; }

LvstTexel lvst_read_layer(int n, vec2 p) {
    LvstTexel t;
    vec4 s0 = lvst_fetch(n, 0, p);
    vec4 s1 = lvst_fetch(n, 1, p);
    t.kd = s0.rgb;
    t.a = s0.a;
    t.ld = s1.r;
    t.nxy = s1.gb;
    t.lit = s1.a;
#if LVST_BRDF_LAFORTUNE
    vec4 s2 = lvst_fetch(n, 2, p);
    vec4 s3 = lvst_fetch(n, 3, p);
    t.ks = s2.rgb;
    t.k = s2.a;
    t.c = s3.rgb;
#endif
    return t;
}
#endif  // LVST_PLANES

// Layer n at p from either source; the diffuse BRDF has no lobe.
LvstTexel lvst_sample_layer(int n, vec2 p) {
    LvstTexel t = lvst_read_layer(n, p);
#if !LVST_BRDF_LAFORTUNE
    t.ks = vec3(0.0);
    t.k = 1.0;
    t.c = vec3(-1.0, -1.0, 1.0);
#endif
    return t;
}

// The top layer of those that shadow layer n: 0, or with LVST_SHADOW_LAYERS K the K right
// above it.
int lvst_first_shadow_layer(int n) {
#if LVST_SHADOW_LAYERS > 0
    return max(0, n - LVST_SHADOW_LAYERS);
#else
    return 0;
#endif
}

// prod_{m<n} a_m(q + (h_m - h_n) t(wi)): the fraction of the light that reaches layer n at q
// through the layers above it (1 without LVST_SHADOWS).
float lvst_light_transmittance(int n, vec2 q, vec2 light_shift) {
    float s = 1.0;
#if LVST_SHADOWS
    float hn = lvst_layer_height_of(n);
    for (int m = lvst_first_shadow_layer(n); m < n; ++m)  // the bound: see lvst_shadow()
        s *= lvst_attenuation(m, q + (lvst_layer_height_of(m) - hn) * light_shift);
#endif
    return s;
}

// The material's reading of the stack (docs/format.md, the runtime's evaluate.hpp): LVST_SLAB
// 1 slab transmittance, a^(1/cos theta) along a ray; lvst_material_params.z > 0 the correlation
// length of correlated shadowing in texels; lvst_material_params.w the particle phase weight.

// 1 / cos of the capped polar angle whose parallax per height is t: the slab exponent.
float lvst_slab_exponent(vec2 t) { return sqrt(1.0 + dot(t, t)); }

// A layer's transmittance along a ray with slab exponent s. A compile-time switch, not a
// uniform: compilers flatten a uniform test around pow() into a select that pays for the pow
// on every lookup (parallax with shadows, 4 layers, llvmpipe: 1.1x the frame time).
float lvst_ray_attenuation(float a, float s) {
#if LVST_SLAB
    return a > 0.0 ? pow(a, s) : 0.0;
#else
    return a;
#endif
}

// The shadow of the layers above layer n at q for the key light: lvst_light_transmittance
// with each factor read as the material says (slab exponent `s_i` of the light ray; with
// correlated shadowing, factors whose light lookup lies within the correlation length of the
// view ray's lookup on the same layer, dh * shift_gap apart, pass more light).
float lvst_shadow(int n, vec2 q, vec2 light_shift, float s_i, float shift_gap) {
    float s = 1.0;
#if LVST_SHADOWS
    float hn = lvst_layer_height_of(n);
    // The correlation rho = 1 - dh * shift_gap / length, where positive, lets through the
    // part 1 - (1 - rho)(1 - a) = mix(a, 1, rho); no correlation length, no correlation.
#if LVST_CORRELATED_SHADOWS
    float gap_per_length =
        lvst_material_params.z > 0.0 ? shift_gap / lvst_material_params.z : 1e30;
#endif
    // Where n is a constant (the parallax layers: lvst_composite_layer()) the loop unrolls to
    // its n lookups. Where it is not (the shells' layer index) the loop ends where n does:
    // shells, 8 layers, llvmpipe, 0.8x the frame time of a constant bound with m < n tested
    // inside, which runs every lookup with the ones past n masked off.
    for (int m = lvst_first_shadow_layer(n); m < n; ++m) {
        float dh = lvst_layer_height_of(m) - hn;
        float a = lvst_ray_attenuation(lvst_attenuation(m, q + dh * light_shift), s_i);
#if LVST_CORRELATED_SHADOWS
        s *= mix(a, 1.0, clamp(1.0 - dh * gap_per_length, 0.0, 1.0));
#else
        s *= a;  // no correlation length: the factor as it is
#endif
    }
#endif
    return s;
}

// The Lambert-sphere phase function of the angle between wi and wo (1 when they coincide).
float lvst_sphere_phase(vec3 wi, vec3 wo) {
    float c = clamp(dot(wi, wo), -1.0, 1.0);
    return max(0.0, (sqrt(1.0 - c * c) + (3.14159265358979 - acos(c)) * c) / 3.14159265358979);
}

// Visible normals (lvst_normal_params.x = s, the slope variance; docs/model.md): the facets a
// view sees lean towards it, by s t / sqrt(1 + 0.64 s |t|^2) in slope for t = t(wo)
// (evaluate.hpp's visible_slope_lean() and visible_normal()).
vec2 lvst_visible_slope_lean(vec2 view_shift) {
    float s = lvst_normal_params.x;
    return (s / sqrt(1.0 + 0.64 * s * dot(view_shift, view_shift))) * view_shift;
}
// The texel as the view sees it: its normal N moved to N + N.z lean, renormalised.
LvstTexel lvst_seen_from(LvstTexel t, vec2 lean) {
#if LVST_VISIBLE_NORMALS
    if (lvst_normal_params.x <= 0.0) return t;
    vec3 n = lvst_normal(t.nxy);
    t.nxy = normalize(vec3(n.xy + n.z * lean, n.z)).xy;
#endif
    return t;
}

// Ll_n with the particle phase: (1 - w) f (light + Ld) max(0, N.wi) + w Kd (light + Ld) P.
vec3 lvst_layer_reflected(LvstTexel t, vec3 wi, vec3 wo, vec3 light, float phase) {
    vec3 surface = lvst_layer_radiance(t, wi, wo, light);
#if LVST_PARTICLE_PHASE
    float w = lvst_material_params.w;
    if (w > 0.0) return (1.0 - w) * surface + (w * phase) * (light + vec3(t.ld)) * t.kd;
#endif
    return surface;
}

// The fragment's tangent frame as columns (T, B, N), tangent -> world: the environment is
// given in the world and read at each layer's normal (set by lvst_begin_lights(); identity
// before, so a caller of lvst_shade_layers() alone shades in the tangent frame).
mat3 lvst_tangent_to_world = mat3(1.0);

// What the light of each layer adds from the ambient and the environment, per unit Kd, for a
// layer whose unit tangent-frame normal is n.
vec3 lvst_environment(vec3 n) {
#if LVST_AMBIENT == 2
    return lvst_ambient.rgb + lvst_sh_irradiance(lvst_tangent_to_world * n);
#else
    return lvst_ambient.rgb;
#endif
}

#if LVST_MAX_LIGHTS > 1
// The lights after the key light in the fragment's tangent frame, and their per-direction
// terms (the key light's are in LvstRays), set by lvst_begin_lights().
#define LVST_EXTRA_LIGHTS (LVST_MAX_LIGHTS - 1)
int lvst_extra_count = 0;
vec3 lvst_extra_wi[LVST_EXTRA_LIGHTS];
vec3 lvst_extra_li[LVST_EXTRA_LIGHTS];
vec2 lvst_extra_shift[LVST_EXTRA_LIGHTS];
float lvst_extra_s_i[LVST_EXTRA_LIGHTS];
float lvst_extra_gap[LVST_EXTRA_LIGHTS];
float lvst_extra_phase[LVST_EXTRA_LIGHTS];
float lvst_extra_horizon[LVST_EXTRA_LIGHTS];
#endif

// Prepares the lights of LvstView for a fragment at world_pos with tangent frame (t, b, n)
// seen from the tangent-frame direction wo: the frame for the environment and, with
// LVST_MAX_LIGHTS > 1, the lvst_lights in the tangent frame. Returns the key light's
// tangent-frame direction and its radiance in li.
vec3 lvst_begin_lights(vec3 world_pos, vec3 t, vec3 b, vec3 n, vec3 wo, out vec3 li) {
    lvst_tangent_to_world = mat3(t, b, n);
    vec3 wi = lvst_to_tangent(lvst_light_incidence(lvst_light_dir, lvst_light_radiance.rgb,
                                                   world_pos, li), t, b, n);
#if LVST_MAX_LIGHTS > 1
    lvst_extra_count = clamp(lvst_light_count.x, 0, LVST_EXTRA_LIGHTS);
    vec2 view_shift = lvst_parallax_per_height(wo);
    for (int k = 0; k < LVST_EXTRA_LIGHTS; ++k) {
        vec3 lk;
        vec3 w = lvst_to_tangent(lvst_light_incidence(lvst_lights[k].position,
                                                      lvst_lights[k].radiance.rgb, world_pos, lk),
                                 t, b, n);
        lvst_extra_wi[k] = w;
        lvst_extra_li[k] = k < lvst_extra_count ? lk : vec3(0.0);
        lvst_extra_shift[k] = lvst_parallax_per_height(w);
        lvst_extra_s_i[k] = lvst_slab_exponent(lvst_extra_shift[k]);
        lvst_extra_gap[k] = length(view_shift - lvst_extra_shift[k]);
        lvst_extra_phase[k] = lvst_sphere_phase(w, wo);
        lvst_extra_horizon[k] = k < lvst_extra_count ? lvst_horizon(w) : 0.0;
    }
#endif
    return wi;
}

#if LVST_MAX_LIGHTS > 1
// Light k's share of layer n's reflection (see below). Called with constant k only: the
// compiler then indexes the arrays with constants, where a loop with a break over them is not
// unrolled and pays every iteration with dynamic indexing (the cost measured for the layers'
// own loop, docs/integration.md, "Where the shadows' cost was").
vec3 lvst_extra_light_reflected(int k, int n, vec2 q, LvstTexel t, vec3 wo, vec3 nn,
                                bool phased) {
    if (k >= lvst_extra_count || lvst_extra_horizon[k] <= 0.0 ||
        (dot(nn, lvst_extra_wi[k]) <= 0.0 && !phased))
        return vec3(0.0);
    vec3 light = lvst_extra_li[k] * lvst_shadow(n, q, lvst_extra_shift[k], lvst_extra_s_i[k],
                                                lvst_extra_gap[k]);
    return lvst_extra_horizon[k] *
           lvst_layer_reflected(t, lvst_extra_wi[k], wo, light, lvst_extra_phase[k]);
}
#endif

// What the lights after the key light add to layer n's reflection at its view lookup q, t the
// texel as the view sees it: each as the key light (shadowed through the layers above, faded
// by lvst_horizon()), without Ld, which goes with the key light. 0 with LVST_MAX_LIGHTS 1.
vec3 lvst_extra_lights_reflected(int n, vec2 q, LvstTexel t, vec3 wo) {
    vec3 lo = vec3(0.0);
#if LVST_MAX_LIGHTS > 1
    t.ld = 0.0;
    vec3 nn = lvst_normal(t.nxy);
    bool phased = LVST_PARTICLE_PHASE != 0 && lvst_material_params.w > 0.0;
    lo += lvst_extra_light_reflected(0, n, q, t, wo, nn, phased);
#if LVST_EXTRA_LIGHTS > 1
    if (lvst_extra_count > 1) lo += lvst_extra_light_reflected(1, n, q, t, wo, nn, phased);
#endif
#if LVST_EXTRA_LIGHTS > 2
    if (lvst_extra_count > 2) lo += lvst_extra_light_reflected(2, n, q, t, wo, nn, phased);
#endif
#endif
    return lo;
}

// Level of detail (LVST_LOD): takes the footprint of the fragment's texel position p for the
// lookups (their mip level; lvst_lod_params.z biases it) and returns the weight of the
// collapsed layer, from rho, the texels per pixel along the longer screen axis: 1 where the
// largest offset between the stack's layers along the view or the light, in pixels, is below
// half of lvst_lod_params.y, 0 above it, linear between (no popping). The offsets are taken
// at 45 degrees at least, so a stack seen or lit from above collapses only when minified by
// its own height. Call it in uniform control flow: it takes screen derivatives. Without
// LVST_LOD it returns 0 and leaves level 0.
float lvst_begin_lod(vec2 p, vec2 view_shift, vec2 light_shift) {
#if LVST_LOD
    vec2 dx = dFdx(p), dy = dFdy(p);
    float rho = max(sqrt(max(dot(dx, dx), dot(dy, dy))), 1e-6);
    lvst_lod_level = max(0.0, log2(rho) + lvst_lod_params.z);
#if !LVST_COLLAPSE
    return 0.0;  // the planes hold no collapsed layer
#else
    float limit = lvst_lod_params.y;
    if (limit <= 0.0) return 0.0;
    float slope = max(1.0, max(length(view_shift), length(light_shift)));
    float offset_pixels = lvst_lod_params.x * slope / rho;
    return clamp(2.0 * (limit - offset_pixels) / limit, 0.0, 1.0);
#endif
#else
    return 0.0;
#endif
}

#if LVST_COLLAPSE
#if LVST_MAX_LIGHTS > 1
// Light k on the collapsed layer t (tx: t without Ld), with constant k (as above).
vec3 lvst_extra_light_collapsed(int k, LvstTexel t, LvstTexel tx, vec3 wo) {
    if (k >= lvst_extra_count || lvst_extra_horizon[k] <= 0.0) return vec3(0.0);
    float lit_k = 1.0;
#if LVST_SHADOWS
    lit_k = mix(t.lit, t.a, clamp(length(lvst_extra_shift[k]), 0.0, 1.0));
#endif
    return lvst_extra_horizon[k] *
           lvst_layer_reflected(tx, lvst_extra_wi[k], wo, lvst_extra_li[k] * lit_k,
                                lvst_extra_phase[k]);
}
#endif

// The collapsed layer (layer LVST_LAYER_COUNT of lvst_layers) at p: the stack seen from
// above as one opaque layer. With LVST_SHADOWS it is lit through the stack's shadow on itself:
// for light from above the part of slice 1 .a, for light from 45 degrees and lower the part of
// slice 0 .a (shadows cast from a distance, uncorrelated with what the view sees), blended
// by |t(wi)| between. Ambient light comes from above.
vec3 lvst_shade_collapsed(vec2 p, vec3 wi, vec3 wo, vec3 li, vec2 light_shift, float phase) {
    LvstTexel t = lvst_seen_from(lvst_sample_layer(LVST_LAYER_COUNT, p),
                                 lvst_visible_slope_lean(lvst_parallax_per_height(wo)));
    float lit_above = 1.0, lit = 1.0;
#if LVST_SHADOWS
    lit_above = t.lit;
    lit = mix(t.lit, t.a, clamp(length(light_shift), 0.0, 1.0));
#endif
    vec3 lo = vec3(0.0);
#if LVST_AMBIENT == 1
    if (any(greaterThan(lvst_ambient.rgb, vec3(0.0)))) lo += t.kd * lvst_ambient.rgb * lit_above;
#elif LVST_AMBIENT == 2
    lo += t.kd * lvst_environment(lvst_normal(t.nxy)) * lit_above;
#endif
    float horizon = lvst_horizon(wi);
    if (horizon > 0.0) lo += horizon * lvst_layer_reflected(t, wi, wo, li * lit, phase);
#if LVST_MAX_LIGHTS > 1
    // The other lights as the key light: the stack's own shadow by their |t(wi)|, no Ld.
    LvstTexel tx = t;
    tx.ld = 0.0;
    lo += lvst_extra_light_collapsed(0, t, tx, wo);
#if LVST_EXTRA_LIGHTS > 1
    if (lvst_extra_count > 1) lo += lvst_extra_light_collapsed(1, t, tx, wo);
#endif
#if LVST_EXTRA_LIGHTS > 2
    if (lvst_extra_count > 2) lo += lvst_extra_light_collapsed(2, t, tx, wo);
#endif
#endif
    return lo;
}
#endif

// What the layers of one fragment share: the directions (tangent frame), the light's
// radiance, and the per-direction terms derived from them once.
struct LvstRays {
    vec3 wi, wo, li;
    vec2 view_shift, light_shift;  // t(wo), t(wi)
    float s_o, s_i;                // slab exponents of the view and the light ray
    float shift_gap;               // |t(wo) - t(wi)|, for correlated shadows
    float phase;                   // the particle phase of (wi, wo)
    vec2 lean;                     // the visible-normal lean of the view
    float horizon;                 // the key light's share, lvst_horizon(wi)
};

// One step of the front-to-back compositing of lvst_shade_layers(): layer n at the view
// ray's lookup p + h_n t(wo), lit through the layers above, added to `lo` under the
// transmittance of the layers above it, which it then attenuates. Called once per layer with
// n a constant, not from a loop over n: a loop holding the shadow loop is past what compilers
// unroll on their own (Mesa: 4 layers already), and a loop that is not unrolled runs the
// shadow loop to its full bound for every layer with the lookups masked, and indexes the
// layer heights dynamically (parallax with shadows, 4 layers, llvmpipe: 0.5x the frame time
// of the loop).
void lvst_composite_layer(int n, vec2 p, LvstRays r, inout vec3 lo, inout float transmittance) {
    // The layers below add at most transmittance * their largest radiance: left out (a
    // constant test, gone with the default cutoff 0).
    if (LVST_TRANSMITTANCE_CUTOFF > 0.0 && transmittance <= LVST_TRANSMITTANCE_CUTOFF) return;
    vec3 wi = r.wi;
    vec2 q = p + lvst_layer_height_of(n) * r.view_shift;
    LvstTexel t = lvst_seen_from(lvst_sample_layer(n, q), r.lean);
    // lvst_layer_radiance() inlined so that the shadow lookups are skipped where they cannot
    // matter: a layer lit from behind its normal reflects nothing, and below a fully opaque
    // layer nothing is seen (the CPU adds exact zeros there). On a mesh the light can also
    // sink below the base surface (wi.z <= 0), a case the model (fitted to directions above
    // the surface) does not cover: the light fades from the theta cap to 0 there
    // (lvst_horizon()).
#if LVST_AMBIENT == 1
    if (any(greaterThan(lvst_ambient.rgb, vec3(0.0))) && transmittance > 0.0)
        lo += transmittance * t.kd * lvst_ambient.rgb * lvst_light_transmittance(n, q, vec2(0.0));
#elif LVST_AMBIENT == 2
    if (transmittance > 0.0)
        lo += transmittance * t.kd * lvst_environment(lvst_normal(t.nxy)) *
              lvst_light_transmittance(n, q, vec2(0.0));
#endif
#if LVST_MAX_LIGHTS > 1
    if (transmittance > 0.0) lo += transmittance * lvst_extra_lights_reflected(n, q, t, r.wo);
#endif
    vec3 nn = lvst_normal(t.nxy);
    float cos_i = dot(nn, wi);
    bool phased = LVST_PARTICLE_PHASE != 0 && lvst_material_params.w > 0.0;
    if ((cos_i > 0.0 || phased) && transmittance > 0.0 && r.horizon > 0.0) {
        vec3 light = r.li * lvst_shadow(n, q, r.light_shift, r.s_i, r.shift_gap);
        lo += (transmittance * r.horizon) * lvst_layer_reflected(t, wi, r.wo, light, r.phase);
    }
    transmittance *= lvst_ray_attenuation(t.a, r.s_o);
}

// Entry point 1 (parallax layers): the radiance leaving the material at texel position p
// toward wo, lit from wi (both in the tangent frame) with radiance li. Layer n is looked up at
// p + h_n t(wo), lit through the layers above along wi, and the layers are composited front
// to back: Lo = sum_n Ll_n prod_{m<n} a_m. `coverage` receives 1 - prod_n a_n.
vec3 lvst_shade_layers(vec2 p, vec3 wi, vec3 wo, vec3 li, out float coverage) {
    LvstRays r;
    r.wi = wi;
    r.wo = wo;
    r.li = li;
    r.view_shift = lvst_parallax_per_height(wo);
    r.light_shift = lvst_parallax_per_height(wi);
    r.s_o = lvst_slab_exponent(r.view_shift);
    r.s_i = lvst_slab_exponent(r.light_shift);
    r.shift_gap = length(r.view_shift - r.light_shift);
    r.phase = lvst_sphere_phase(wi, wo);
    r.lean = lvst_visible_slope_lean(r.view_shift);
    r.horizon = lvst_horizon(wi);
    float collapsed = lvst_begin_lod(p, r.view_shift, r.light_shift);
    vec3 lo = vec3(0.0);
    float transmittance = 1.0;
    if (collapsed < 1.0) {
        // Layer by layer with a constant index: see lvst_composite_layer().
#if LVST_LAYER_COUNT > 0
        lvst_composite_layer(0, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 1
        lvst_composite_layer(1, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 2
        lvst_composite_layer(2, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 3
        lvst_composite_layer(3, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 4
        lvst_composite_layer(4, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 5
        lvst_composite_layer(5, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 6
        lvst_composite_layer(6, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 7
        lvst_composite_layer(7, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 8
        lvst_composite_layer(8, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 9
        lvst_composite_layer(9, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 10
        lvst_composite_layer(10, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 11
        lvst_composite_layer(11, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 12
        lvst_composite_layer(12, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 13
        lvst_composite_layer(13, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 14
        lvst_composite_layer(14, p, r, lo, transmittance);
#endif
#if LVST_LAYER_COUNT > 15
        lvst_composite_layer(15, p, r, lo, transmittance);
#endif
    }
#if LVST_COLLAPSE
    if (collapsed > 0.0) {
        vec3 c = lvst_shade_collapsed(p, wi, wo, li, r.light_shift, r.phase);
        lo = mix(lo, c, collapsed);
        transmittance = mix(transmittance, 0.0, collapsed);
    }
#endif
    coverage = 1.0 - transmittance;
    return lo;
}

// Entry point 1 with every light of LvstView: the key light (directional or point), the
// lvst_lights (LVST_MAX_LIGHTS > 1) and the environment (LVST_AMBIENT 2, in the world frame),
// for a fragment at world_pos with tangent frame (t, b, n) and tangent-frame view direction wo.
vec3 lvst_shade_layers_lit(vec2 p, vec3 world_pos, vec3 t, vec3 b, vec3 n, vec3 wo,
                           out float coverage) {
    vec3 li;
    vec3 wi = lvst_begin_lights(world_pos, t, b, n, wo, li);
    return lvst_shade_layers(p, wi, wo, li, coverage);
}

#endif  // LVST_LAYERS_GLSL
