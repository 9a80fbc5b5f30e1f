// lvst_common.glsl -- feature switches, the uniform blocks and the texture bindings of the LVST
// GLSL library. Include it (through the other lvst_*.glsl files) after a #version line and the
// feature #defines; it declares no main().
//
// Feature switches (define before including; defaults below):
//   LVST_LAYER_COUNT     number of layers N of the material (1..16), top layer first
//   LVST_SLAB            1: the material reads a as the transmittance of a slab, a^(1/cos theta)
//                        along a ray (Material::transmittance, docs/format.md); 0: thin sheets
//   LVST_BRDF_LAFORTUNE  0: diffuse BRDF (Kd only); 1: one-lobe diagonal Lafortune
//   LVST_SHADOWS         1: layers above attenuate the light along wi (docs/model.md); 0: no shadows
//   LVST_FINS            1: the fin slice array lvst_fin_slices is present (lvst_fins.* only)
//   LVST_LOD             1: level of detail (docs/integration.md): lookups read the
//                        coverage-preserving mip level of the fragment's footprint; needs
//                        lvst_layers with mip levels (below); 0 (default): level 0, always
//   LVST_COLLAPSE        1 (with LVST_LOD, not LVST_PLANES): where the whole stack's parallax
//                        and shadow offsets are below lvst_lod_params.y pixels the collapsed
//                        layer replaces the layers; needs lvst_layers with the collapsed layer
//                        after the material's. 0 (default): the mip levels alone, which
//                        measured closer to the supersampled image (docs/integration.md)
//   LVST_PLANES          1: the parameters come from one texture array per kind, the KTX2
//                        arrays of the glTF asset sampled as stored (BC, ASTC, 8-bit or half
//                        floats: lvst_plane_*, below) instead of lvst_layers; with LVST_LOD
//                        their mip levels, but no collapsed layer (the asset has none).
//                        0 (default): lvst_layers
//   LVST_AMBIENT         1 (default): the ambient term (lvst_ambient) through the layers above;
//                        0: compiled out, for a renderer that knows lvst_ambient is 0 (exact:
//                        the term is 0 then; it saves the ambient shadow lookups, which a
//                        uniform test does not skip on every driver, llvmpipe among them);
//                        2: the environment: lvst_ambient plus the irradiance of the order-2
//                        SH coefficients lvst_sh at each layer's normal (docs/model.md)
//   LVST_VISIBLE_NORMALS, LVST_PARTICLE_PHASE, LVST_CORRELATED_SHADOWS
//                        1 (default): the material's reading as its uniforms say (visible
//                        normals, the particle phase, correlated shadows: docs/format.md);
//                        0: that part compiled out, for a material whose slope variance,
//                        phase weight or correlation length is 0 (exact: the uniform test
//                        then skips it; ShaderFeatures::of() sets them so). Like LVST_SLAB
//                        they are switches, not uniform tests only: llvmpipe runs the body of
//                        an untaken uniform branch under lane masks.
//   LVST_MAX_LIGHTS      K (1..4, default 1): the lights evaluated, the key light and up to
//                        K - 1 of lvst_lights (lvst_light_count.x of them); 1: the key light
//                        only, the code of the other lights compiled out
//   LVST_SHELL_LAYER     n >= 0: the shells program draws layer n alone (one draw per layer,
//                        bottom first); -1 (default): every layer, one instance each
//                        (lvst_shells.vert)
//   Shortcuts, off by default (docs/integration.md, Frame time, states their measured error):
//   LVST_SHADOW_LAYERS   K > 0: a layer's shadow from the K layers right above it only (the
//                        lookups of the layers higher up skipped: they pass all the light);
//                        0 (default): every layer above, the CPU model
//   LVST_TRANSMITTANCE_CUTOFF  eps > 0: the parallax layers stop where the view ray's
//                        transmittance is at most eps; what is left out is at most
//                        eps * the largest radiance of the layers below. 0.0 (default): exact
//
// Uniform blocks (std140), mirrored in C++ by lvst/runtime/gl/uniform_blocks.hpp and split by
// how often they change. Binding points LVST_VIEW_BINDING (0), LVST_OBJECT_BINDING (1),
// LVST_MATERIAL_BINDING (2); stated in the source for GLSL 4.20+ and Vulkan, set by the
// application after linking otherwise (glUniformBlockBinding).
//   LvstView      lvst_view_proj       world -> clip
//                 lvst_camera          w = 1: camera position (perspective); w = 0: unit
//                                      direction toward the camera (orthographic)
//                 lvst_light_dir       the key light (the one whose shading carries Ld):
//                                      w = 0: xyz the unit world direction toward a directional
//                                      light; w = 1: xyz the world position of a point light
//                 lvst_light_radiance  rgb: incident radiance Li of the light (point: intensity
//                                      I, Li = I / d^2 at world distance d)
//                 lvst_ambient         rgb: uniform ambient light from above (0: none); each
//                                      layer adds Kd * ambient through the layers above it
//                 lvst_light_count     x: how many of lvst_lights light the draw (0..3; read
//                                      with LVST_MAX_LIGHTS > 1, at most K - 1 of them)
//                 lvst_lights[3]       more lights: .position as lvst_light_dir, .radiance as
//                                      lvst_light_radiance; no Ld of their own
//                 lvst_sh[9]           rgb: order-2 SH coefficients of the environment's
//                                      radiance in the world frame, L00, L1-1, L10, L11, L2-2,
//                                      L2-1, L20, L21, L22 (LVST_AMBIENT 2)
//   LvstObject    lvst_model           object -> world
//                 lvst_normal_matrix   inverse transpose of lvst_model (its upper 3x3 is used)
//                 lvst_object_params   x: object units per texel (turns texel heights into
//                                      offsets along the normal), z, w: the range of |N.V| over
//                                      which fins fade out (z: fully visible below, w: gone)
//   LvstMaterial  lvst_size            (width, height, 1/width, 1/height) of the material's
//                                      window in texels (uv = 1 is one window, or one tile)
//                 lvst_extent          xy: window texel position of texel (0, 0) of the
//                                      lvst_layers slices (<= 0: the union of the layers'
//                                      extents may start before the window), zw: 1 / (width,
//                                      height) of the slices
//                 lvst_material_params x: tan(theta cap) capping |t(w)| (docs/model.md);
//                                      y: unused (the slab reading is LVST_SLAB); z: shadow
//                                      correlation length (texels, 0: off); w: phase weight
//                 lvst_lod_params      x: the stack's height span h_0 - h_(N-1) in texels;
//                                      y: offsets in pixels below which the collapsed layer
//                                      takes over (fully below half of it; 0: never); z: bias
//                                      added to the mip level (LVST_LOD only)
//                 lvst_normal_params   x: the slope variance of visible normals (0: one
//                                      normal for every view)
//                 lvst_plane_offset[6], lvst_plane_scale[6]  LVST_PLANES: component c of kind
//                                      k is offset[k][c] + scale[k][c] * the texel's; k =
//                                      colour, attenuation, normal, radiance, specular, lobe
//                                      (the KTX2 files' offset and scale; half floats 0 and 1)
//                 lvst_layer_height    x: height of layer n above the mesh surface in texels,
//                                      n = 0 the top layer (docs/format.md, mesh surface)
//
// Textures, on units LVST_LAYERS_UNIT (0), LVST_FIN_SLICES_UNIT (1), LVST_BASE_COLOR_UNIT (2)
// (the application sets the sampler uniforms to them before GLSL 4.20):
//   unit 0  lvst_layers      sampler2DArray, RGBA16F or RGBA32F, LINEAR, no mipmaps (with
//                            LVST_LOD: LINEAR_MIPMAP_LINEAR over the coverage-preserving
//                            levels of lvst/runtime/gl/layer_mips.hpp), REPEAT
//                            for a tileable material else CLAMP_TO_EDGE. Every slice covers
//                            the union of the layers' extents (lvst_extent); a layer smaller
//                            than the union is padded by replicating its edge texels, so that
//                            CLAMP_TO_EDGE clamps each layer to its own extent. Layer n occupies
//                            the slices n*LVST_SLICES_PER_LAYER + j:
//                              j = 0: Kd.R Kd.G Kd.B a
//                              j = 1: Ld   N.x  N.y  -
//                              j = 2: Ks.R Ks.G Ks.B k    (Lafortune only)
//                              j = 3: C.x  C.y  C.z  -    (Lafortune only)
//                            With LVST_COLLAPSE the collapsed layer follows as layer N, the same
//                            slices; it is opaque, and the fourth channels hold the part of
//                            its reflection that the light reaches (the stack's shadow on
//                            itself): j = 1 .a from above, j = 0 .a from 45 degrees and lower
//   units 3-8 (LVST_PLANES only; LVST_PLANES_UNIT + k) lvst_plane_colour, _attenuation,
//                            _normal, _radiance, _specular, _lobe: sampler2DArray, array layer n
//                            material layer n, the components in .r, .rg, .rgb or .rgba in
//                            the kind's order (docs/format.md, KTX2 containers), filtered and
//                            wrapped as lvst_layers; Lafortune only for the last two
//   unit 1  lvst_fin_slices  sampler2DArray, RGBA (premultiplied colour, opacity) slices of the
//                            volume seen edge-on: K slices across rows, then K across columns
//   unit 2  lvst_base_color  sampler2D, the plain colour texture of the baseline shader
//
// Vulkan (VULKAN defined, as glslang -V and shaderc do for SPIR-V; #version 450): blocks and
// samplers share one binding space per descriptor set, so the samplers are combined image
// samplers at LVST_LAYERS_BINDING (3), LVST_FIN_SLICES_BINDING (4), LVST_BASE_COLOR_BINDING (5)
// (the units above are GL only), the planes at LVST_PLANES_BINDING + k (6-11), and every block and sampler is in descriptor set
// LVST_<NAME>_SET, by default LVST_DESCRIPTOR_SET (0): LVST_VIEW_SET, LVST_OBJECT_SET,
// LVST_MATERIAL_SET, LVST_LAYERS_SET, LVST_FIN_SLICES_SET, LVST_BASE_COLOR_SET, LVST_PLANES_SET. Two of them on
// the same set and binding are an #error.
//   LVST_OBJECT_PUSH_CONSTANT  1: LvstObject is the push constant block (144 bytes, the same
//                              layout) instead of a uniform block; Vulkan only. 0 (default)
//   LVST_INSTANCE_ID           the shell instance: gl_InstanceID; under Vulkan gl_InstanceIndex,
//                              which counts from the draw's firstInstance: draw the shells
//                              with firstInstance 0, or define it (e.g. gl_InstanceIndex -
//                              gl_BaseInstance with GL_ARB_shader_draw_parameters)
//
// Inputs and outputs of every stage have explicit locations (docs/integration.md): vertex
// attributes and fragment outputs in every dialect, the varyings between the stages through
// LVST_VARYING_LAYOUT where the dialect allows them (GLSL 4.10+, ES 3.10+, Vulkan).
#ifndef LVST_COMMON_GLSL
#define LVST_COMMON_GLSL

#ifndef LVST_LAYER_COUNT
#define LVST_LAYER_COUNT 2
#endif
#if LVST_LAYER_COUNT < 1 || LVST_LAYER_COUNT > 16
#error "LVST_LAYER_COUNT must be 1..16"
#endif
#ifndef LVST_SLAB
#define LVST_SLAB 0
#endif
#ifndef LVST_BRDF_LAFORTUNE
#define LVST_BRDF_LAFORTUNE 0
#endif
#ifndef LVST_SHADOWS
#define LVST_SHADOWS 1
#endif
#ifndef LVST_FINS
#define LVST_FINS 0
#endif
#ifndef LVST_LOD
#define LVST_LOD 0
#endif
#ifndef LVST_PLANES
#define LVST_PLANES 0
#endif
#ifndef LVST_COLLAPSE
#define LVST_COLLAPSE 0
#endif
#if LVST_COLLAPSE && (!LVST_LOD || LVST_PLANES)
#error "LVST_COLLAPSE needs LVST_LOD and lvst_layers (not LVST_PLANES)"
#endif
#ifndef LVST_AMBIENT
#define LVST_AMBIENT 1
#endif
#ifndef LVST_SHELL_LAYER
#define LVST_SHELL_LAYER -1
#endif
#if LVST_SHELL_LAYER >= LVST_LAYER_COUNT
#error "LVST_SHELL_LAYER must be below LVST_LAYER_COUNT"
#endif
#ifndef LVST_VISIBLE_NORMALS
#define LVST_VISIBLE_NORMALS 1
#endif
#ifndef LVST_PARTICLE_PHASE
#define LVST_PARTICLE_PHASE 1
#endif
#ifndef LVST_CORRELATED_SHADOWS
#define LVST_CORRELATED_SHADOWS 1
#endif
#if LVST_AMBIENT < 0 || LVST_AMBIENT > 2
#error "LVST_AMBIENT must be 0, 1 or 2"
#endif
#ifndef LVST_MAX_LIGHTS
#define LVST_MAX_LIGHTS 1
#endif
#if LVST_MAX_LIGHTS < 1 || LVST_MAX_LIGHTS > 4
#error "LVST_MAX_LIGHTS must be 1..4"
#endif
#ifndef LVST_SHADOW_LAYERS
#define LVST_SHADOW_LAYERS 0
#endif
#ifndef LVST_TRANSMITTANCE_CUTOFF
#define LVST_TRANSMITTANCE_CUTOFF 0.0
#endif

#if LVST_BRDF_LAFORTUNE
#define LVST_SLICES_PER_LAYER 4
#else
#define LVST_SLICES_PER_LAYER 2
#endif

#ifndef LVST_VIEW_BINDING
#define LVST_VIEW_BINDING 0
#endif
#ifndef LVST_OBJECT_BINDING
#define LVST_OBJECT_BINDING 1
#endif
#ifndef LVST_MATERIAL_BINDING
#define LVST_MATERIAL_BINDING 2
#endif
#ifndef LVST_LAYERS_UNIT
#define LVST_LAYERS_UNIT 0
#endif
#ifndef LVST_FIN_SLICES_UNIT
#define LVST_FIN_SLICES_UNIT 1
#endif
#ifndef LVST_BASE_COLOR_UNIT
#define LVST_BASE_COLOR_UNIT 2
#endif
#ifndef LVST_LAYERS_BINDING
#define LVST_LAYERS_BINDING 3
#endif
#ifndef LVST_FIN_SLICES_BINDING
#define LVST_FIN_SLICES_BINDING 4
#endif
#ifndef LVST_BASE_COLOR_BINDING
#define LVST_BASE_COLOR_BINDING 5
#endif
#ifndef LVST_PLANES_UNIT
#define LVST_PLANES_UNIT 3
#endif
#ifndef LVST_PLANES_BINDING
#define LVST_PLANES_BINDING 6
#endif
#ifndef LVST_DESCRIPTOR_SET
#define LVST_DESCRIPTOR_SET 0
#endif
#ifndef LVST_VIEW_SET
#define LVST_VIEW_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_OBJECT_SET
#define LVST_OBJECT_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_MATERIAL_SET
#define LVST_MATERIAL_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_LAYERS_SET
#define LVST_LAYERS_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_FIN_SLICES_SET
#define LVST_FIN_SLICES_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_BASE_COLOR_SET
#define LVST_BASE_COLOR_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_PLANES_SET
#define LVST_PLANES_SET LVST_DESCRIPTOR_SET
#endif
#ifndef LVST_OBJECT_PUSH_CONSTANT
#define LVST_OBJECT_PUSH_CONSTANT 0
#endif

// LVST_BLOCK_LAYOUT(set, binding), LVST_SAMPLER_LAYOUT(set, binding, unit): the qualifiers
// the dialect allows (Vulkan: set and binding; GLSL 4.20+: the binding point or unit; else
// none). LVST_VARYING_LAYOUT(location): the location of a varying where the dialect allows it.
#if defined(VULKAN)
#define LVST_BLOCK_LAYOUT(s, b) layout(std140, set = s, binding = b)
#define LVST_SAMPLER_LAYOUT(s, b, u) layout(set = s, binding = b)
#elif __VERSION__ >= 420 && !defined(GL_ES)
#define LVST_BLOCK_LAYOUT(s, b) layout(std140, binding = b)
#define LVST_SAMPLER_LAYOUT(s, b, u) layout(binding = u)
#else
#define LVST_BLOCK_LAYOUT(s, b) layout(std140)
#define LVST_SAMPLER_LAYOUT(s, b, u)
#endif
#if defined(VULKAN) || (defined(GL_ES) && __VERSION__ >= 310)
#define LVST_VARYING_LAYOUT(n) layout(location = n)
#elif !defined(GL_ES) && __VERSION__ >= 410
#define LVST_VARYING_LAYOUT(n) layout(location = n)
#else
#define LVST_VARYING_LAYOUT(n)
#endif
#ifndef LVST_INSTANCE_ID
#if defined(VULKAN)
#define LVST_INSTANCE_ID gl_InstanceIndex
#else
#define LVST_INSTANCE_ID gl_InstanceID
#endif
#endif

#if defined(VULKAN)
// No two of the six on one set and binding (bindings below 4096).
#define LVST_SLOT(x) (LVST_##x##_SET * 4096 + LVST_##x##_BINDING)
#if LVST_SLOT(VIEW) == LVST_SLOT(OBJECT) || LVST_SLOT(VIEW) == LVST_SLOT(MATERIAL)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(VIEW) == LVST_SLOT(LAYERS) || LVST_SLOT(VIEW) == LVST_SLOT(FIN_SLICES)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(VIEW) == LVST_SLOT(BASE_COLOR) || LVST_SLOT(OBJECT) == LVST_SLOT(MATERIAL)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(OBJECT) == LVST_SLOT(LAYERS) || LVST_SLOT(OBJECT) == LVST_SLOT(FIN_SLICES)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(OBJECT) == LVST_SLOT(BASE_COLOR) || LVST_SLOT(MATERIAL) == LVST_SLOT(LAYERS)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(MATERIAL) == LVST_SLOT(FIN_SLICES) || LVST_SLOT(MATERIAL) == LVST_SLOT(BASE_COLOR)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(LAYERS) == LVST_SLOT(FIN_SLICES) || LVST_SLOT(LAYERS) == LVST_SLOT(BASE_COLOR)
#define LVST_SLOT_COLLISION
#endif
#if LVST_SLOT(FIN_SLICES) == LVST_SLOT(BASE_COLOR)
#define LVST_SLOT_COLLISION
#endif
#if LVST_PLANES
// The six planes take bindings LVST_PLANES_BINDING .. + 5 of their set (lvst_layers is absent).
// (One line each: GLSL before 4.20 and ES 3.00 have no line continuation.)
#define LVST_PLANES_HOLD(b) (b >= LVST_PLANES_BINDING && b < LVST_PLANES_BINDING + 6)
#define LVST_IN_PLANES(x) (LVST_##x##_SET == LVST_PLANES_SET && LVST_PLANES_HOLD(LVST_##x##_BINDING))
#if LVST_IN_PLANES(VIEW) || LVST_IN_PLANES(OBJECT) || LVST_IN_PLANES(MATERIAL)
#define LVST_SLOT_COLLISION
#endif
#if LVST_IN_PLANES(FIN_SLICES) || LVST_IN_PLANES(BASE_COLOR)
#define LVST_SLOT_COLLISION
#endif
#endif
#ifdef LVST_SLOT_COLLISION
#error "two LVST uniform blocks or samplers share a descriptor set and binding"
#endif
#elif LVST_OBJECT_PUSH_CONSTANT
#error "LVST_OBJECT_PUSH_CONSTANT needs Vulkan"
#endif

// One light of lvst_lights: as lvst_light_dir (position) and lvst_light_radiance (radiance).
struct LvstLight {
    vec4 position;
    vec4 radiance;
};
// The block's first 128 bytes are those of the one-light library; the rest follows them, so
// a renderer of one light may keep filling those (the rest reads as no more light when 0).
LVST_BLOCK_LAYOUT(LVST_VIEW_SET, LVST_VIEW_BINDING) uniform LvstView {
    mat4 lvst_view_proj;
    vec4 lvst_camera;
    vec4 lvst_light_dir;
    vec4 lvst_light_radiance;
    vec4 lvst_ambient;
    ivec4 lvst_light_count;
    LvstLight lvst_lights[3];
    vec4 lvst_sh[9];
};
#if LVST_OBJECT_PUSH_CONSTANT
layout(push_constant, std140) uniform LvstObject {
#else
LVST_BLOCK_LAYOUT(LVST_OBJECT_SET, LVST_OBJECT_BINDING) uniform LvstObject {
#endif
    mat4 lvst_model;
    mat4 lvst_normal_matrix;
    vec4 lvst_object_params;
};
LVST_BLOCK_LAYOUT(LVST_MATERIAL_SET, LVST_MATERIAL_BINDING) uniform LvstMaterial {
    vec4 lvst_size;
    vec4 lvst_extent;
    vec4 lvst_material_params;
    vec4 lvst_lod_params;
    vec4 lvst_normal_params;
    vec4 lvst_plane_offset[6];
    vec4 lvst_plane_scale[6];
    vec4 lvst_layer_height[LVST_LAYER_COUNT];
};

#if LVST_PLANES
LVST_SAMPLER_LAYOUT(LVST_PLANES_SET, LVST_PLANES_BINDING, LVST_PLANES_UNIT)
uniform highp sampler2DArray lvst_plane_colour;
LVST_SAMPLER_LAYOUT(LVST_PLANES_SET, LVST_PLANES_BINDING + 1, LVST_PLANES_UNIT + 1)
uniform highp sampler2DArray lvst_plane_attenuation;
LVST_SAMPLER_LAYOUT(LVST_PLANES_SET, LVST_PLANES_BINDING + 2, LVST_PLANES_UNIT + 2)
uniform highp sampler2DArray lvst_plane_normal;
LVST_SAMPLER_LAYOUT(LVST_PLANES_SET, LVST_PLANES_BINDING + 3, LVST_PLANES_UNIT + 3)
uniform highp sampler2DArray lvst_plane_radiance;
#if LVST_BRDF_LAFORTUNE
LVST_SAMPLER_LAYOUT(LVST_PLANES_SET, LVST_PLANES_BINDING + 4, LVST_PLANES_UNIT + 4)
uniform highp sampler2DArray lvst_plane_specular;
LVST_SAMPLER_LAYOUT(LVST_PLANES_SET, LVST_PLANES_BINDING + 5, LVST_PLANES_UNIT + 5)
uniform highp sampler2DArray lvst_plane_lobe;
#endif
#else
LVST_SAMPLER_LAYOUT(LVST_LAYERS_SET, LVST_LAYERS_BINDING, LVST_LAYERS_UNIT)
uniform highp sampler2DArray lvst_layers;
#endif
LVST_SAMPLER_LAYOUT(LVST_FIN_SLICES_SET, LVST_FIN_SLICES_BINDING, LVST_FIN_SLICES_UNIT)
uniform highp sampler2DArray lvst_fin_slices;
LVST_SAMPLER_LAYOUT(LVST_BASE_COLOR_SET, LVST_BASE_COLOR_BINDING, LVST_BASE_COLOR_UNIT)
uniform highp sampler2D lvst_base_color;

// Unit direction toward the camera from a world position.
vec3 lvst_view_direction(vec3 world_pos) {
    return lvst_camera.w > 0.5 ? normalize(lvst_camera.xyz - world_pos) : lvst_camera.xyz;
}

// The unit world direction toward a light (lvst_light_dir or lvst_lights[k].position) from a
// world position, and the radiance it receives there (Li = I / d^2 for a point light).
vec3 lvst_light_incidence(vec4 position, vec3 radiance, vec3 world_pos, out vec3 li) {
    if (position.w < 0.5) {
        li = radiance;
        return position.xyz;
    }
    vec3 d = position.xyz - world_pos;
    float d2 = max(dot(d, d), 1e-20);
    li = radiance / d2;
    return d * inversesqrt(d2);
}

// The environment (LVST_AMBIENT 2): E(n) / pi of the order-2 SH radiance lvst_sh at the unit
// world normal n, by Ramamoorthi & Hanrahan 2001 (the clamped cosine scales band l by A_l / pi
// = 1, 2/3, 1/4); a constant radiance L gives L. The runtime's sh_irradiance() is the same.
vec3 lvst_sh_irradiance(vec3 n) {
    vec3 band0 = 0.282094792 * lvst_sh[0].rgb;
    vec3 band1 = 0.488602512 * (lvst_sh[1].rgb * n.y + lvst_sh[2].rgb * n.z + lvst_sh[3].rgb * n.x);
    vec3 band2 = 1.092548431 * (lvst_sh[4].rgb * (n.x * n.y) + lvst_sh[5].rgb * (n.y * n.z) +
                                lvst_sh[7].rgb * (n.x * n.z)) +
                 0.315391565 * lvst_sh[6].rgb * (3.0 * n.z * n.z - 1.0) +
                 0.546274215 * lvst_sh[8].rgb * (n.x * n.x - n.y * n.y);
    return band0 + (2.0 / 3.0) * band1 + 0.25 * band2;
}

// The light a plain Lambert surface of world normal n at world_pos receives, per unit albedo:
// the key light's Li max(0, N.L) plus the ambient, the other lights (LVST_MAX_LIGHTS > 1) and
// the environment at n (LVST_AMBIENT 2). For the fins and the diffuse baseline.
vec3 lvst_lambert_lights(vec3 n, vec3 world_pos) {
    vec3 li;
    vec3 l = lvst_light_incidence(lvst_light_dir, lvst_light_radiance.rgb, world_pos, li);
    float cos_i = max(dot(n, l), 0.0);
    vec3 e = li * cos_i + lvst_ambient.rgb;
#if LVST_MAX_LIGHTS > 1
    for (int k = 0; k < LVST_MAX_LIGHTS - 1; ++k) {
        if (k >= lvst_light_count.x) break;
        vec3 lk;
        vec3 w = lvst_light_incidence(lvst_lights[k].position, lvst_lights[k].radiance.rgb,
                                      world_pos, lk);
        e += lk * max(dot(n, w), 0.0);
    }
#endif
#if LVST_AMBIENT == 2
    e += lvst_sh_irradiance(n);
#endif
    return e;
}

// World direction -> the tangent frame of docs/model.md, Conventions (X = +column = T, Y = +row = B, Z = N).
vec3 lvst_to_tangent(vec3 w, vec3 t, vec3 b, vec3 n) {
    return vec3(dot(w, t), dot(w, b), dot(w, n));
}

// The orthonormal tangent frame of a fragment from the interpolated vertex frame: T is made
// orthogonal to N again (interpolation breaks it) and B = sign * cross(N, T).
void lvst_tangent_frame(vec3 normal, vec4 tangent, out vec3 t, out vec3 b, out vec3 n) {
    n = normalize(normal);
    t = normalize(tangent.xyz - n * dot(n, tangent.xyz));
    b = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
}

#endif  // LVST_COMMON_GLSL
