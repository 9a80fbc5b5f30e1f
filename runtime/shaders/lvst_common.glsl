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
//   LVST_LOD             1: level of detail (docs/integration.md): lookups read the mip level
//                        of the fragment's footprint, and where the whole stack's parallax and
//                        shadow offsets are below lvst_lod_params.y pixels the collapsed layer
//                        replaces the layers; needs lvst_layers with the collapsed layer and
//                        mip levels (below); 0 (default): level 0, every layer, always
//   LVST_AMBIENT         1 (default): the ambient term (lvst_ambient) through the layers above;
//                        0: compiled out, for a renderer that knows lvst_ambient is 0 (exact:
//                        the term is 0 then; it saves the ambient shadow lookups, which a
//                        uniform test does not skip on every driver, llvmpipe among them)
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
//                 lvst_light_dir       xyz: unit world direction toward the directional light
//                 lvst_light_radiance  rgb: incident radiance Li of the light
//                 lvst_ambient         rgb: uniform ambient light from above (0: none); each
//                                      layer adds Kd * ambient through the layers above it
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
//                            With LVST_LOD the collapsed layer follows as layer N, the same
//                            slices; it is opaque, and the fourth channels hold the part of
//                            its reflection that the light reaches (the stack's shadow on
//                            itself): j = 1 .a from above, j = 0 .a from 45 degrees and lower
//   unit 1  lvst_fin_slices  sampler2DArray, RGBA (premultiplied colour, opacity) slices of the
//                            volume seen edge-on: K slices across rows, then K across columns
//   unit 2  lvst_base_color  sampler2D, the plain colour texture of the baseline shader
//
// Vulkan (VULKAN defined, as glslang -V and shaderc do for SPIR-V; #version 450): blocks and
// samplers share one binding space per descriptor set, so the samplers are combined image
// samplers at LVST_LAYERS_BINDING (3), LVST_FIN_SLICES_BINDING (4), LVST_BASE_COLOR_BINDING (5)
// (the units above are GL only), and every block and sampler is in descriptor set
// LVST_<NAME>_SET, by default LVST_DESCRIPTOR_SET (0): LVST_VIEW_SET, LVST_OBJECT_SET,
// LVST_MATERIAL_SET, LVST_LAYERS_SET, LVST_FIN_SLICES_SET, LVST_BASE_COLOR_SET. Two of them on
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
#ifndef LVST_AMBIENT
#define LVST_AMBIENT 1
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
#ifdef LVST_SLOT_COLLISION
#error "two LVST uniform blocks or samplers share a descriptor set and binding"
#endif
#elif LVST_OBJECT_PUSH_CONSTANT
#error "LVST_OBJECT_PUSH_CONSTANT needs Vulkan"
#endif

LVST_BLOCK_LAYOUT(LVST_VIEW_SET, LVST_VIEW_BINDING) uniform LvstView {
    mat4 lvst_view_proj;
    vec4 lvst_camera;
    vec4 lvst_light_dir;
    vec4 lvst_light_radiance;
    vec4 lvst_ambient;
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
    vec4 lvst_layer_height[LVST_LAYER_COUNT];
};

LVST_SAMPLER_LAYOUT(LVST_LAYERS_SET, LVST_LAYERS_BINDING, LVST_LAYERS_UNIT)
uniform highp sampler2DArray lvst_layers;
LVST_SAMPLER_LAYOUT(LVST_FIN_SLICES_SET, LVST_FIN_SLICES_BINDING, LVST_FIN_SLICES_UNIT)
uniform highp sampler2DArray lvst_fin_slices;
LVST_SAMPLER_LAYOUT(LVST_BASE_COLOR_SET, LVST_BASE_COLOR_BINDING, LVST_BASE_COLOR_UNIT)
uniform highp sampler2D lvst_base_color;

// Unit direction toward the camera from a world position.
vec3 lvst_view_direction(vec3 world_pos) {
    return lvst_camera.w > 0.5 ? normalize(lvst_camera.xyz - world_pos) : lvst_camera.xyz;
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
