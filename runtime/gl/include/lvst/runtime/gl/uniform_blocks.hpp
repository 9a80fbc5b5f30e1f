#pragma once
// The uniform blocks of lvst_common.glsl as C++ structs, std140 layout asserted at compile time
// (and checked against the GL linker's offsets by the GL tests), split by how often they change:
//   LvstView      once per view (camera, lights, environment)
//   LvstObject    once per drawn object (its transform, the mesh's scale, fin fading)
//   LvstMaterial  once per material (sizes, parallax cap, level of detail, layer heights)
// An engine fills these and uploads them into its own uniform buffers (memcpy of
// upload_size bytes), bound to the binding points of Bindings; no GL in this header.
#include <cstddef>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>
#include <glm/ext/vector_int4.hpp>

#include <lvst/runtime/gl/plane_arrays.hpp>
#include <lvst/runtime/gl/shader_library.hpp>
#include <lvst/runtime/lighting.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::gl {

// One of LvstViewBlock::lights (GLSL struct LvstLight; 32 bytes in std140).
struct LvstLightBlock {
    glm::vec4 position{0.f, 0.f, 1.f, 0.f};  // w = 0: xyz unit direction toward; 1: world position
    glm::vec4 radiance{0.f};                 // rgb: Li (directional) or intensity I (point)
};
static_assert(sizeof(LvstLightBlock) == 32);

struct LvstViewBlock {
    glm::mat4 view_proj{1.f};                 // world -> clip
    glm::vec4 camera{0.f, 0.f, 1.f, 0.f};     // w = 1: position; w = 0: unit direction to camera
    // The key light (it carries Ld): w = 0: xyz unit world direction toward it; w = 1: xyz its
    // world position (a point light).
    glm::vec4 light_dir{0.f, 0.f, 1.f, 0.f};
    glm::vec4 light_radiance{1.f};  // rgb: incident radiance Li (point: intensity, Li = I / d^2)
    glm::vec4 ambient{0.f};         // rgb: uniform ambient light from above (0: none)
    // The first 128 bytes above are the block of the one-light library; zeros below are no
    // more light and no environment.
    glm::ivec4 light_count{0};  // x: how many of `lights` are lit (0..kMaxLights - 1)
    LvstLightBlock lights[kMaxLights - 1]{};
    glm::vec4 sh[9]{};  // rgb: order-2 SH radiance coefficients, world frame (LVST_AMBIENT 2)
};
static_assert(offsetof(LvstViewBlock, view_proj) == 0);
static_assert(offsetof(LvstViewBlock, camera) == 64);
static_assert(offsetof(LvstViewBlock, light_dir) == 80);
static_assert(offsetof(LvstViewBlock, light_radiance) == 96);
static_assert(offsetof(LvstViewBlock, ambient) == 112);
static_assert(offsetof(LvstViewBlock, light_count) == 128);
static_assert(offsetof(LvstViewBlock, lights) == 144);
static_assert(offsetof(LvstViewBlock, sh) == 240);
static_assert(sizeof(LvstViewBlock) == 384);

// Fills the light part of `view` (key light, lights, ambient, SH) from `lighting`, in the world
// frame: lights[0] becomes the key light (radiance 0 without lights), the rest `lights`, the
// environment `sh` (zeros without). `lighting` must pass lighting_problem().
void set_view_lighting(LvstViewBlock& view, const Lighting& lighting);

struct LvstObjectBlock {
    glm::mat4 model{1.f};          // object -> world
    glm::mat4 normal_matrix{1.f};  // inverse transpose of model (its upper 3x3 is used)
    // x: object units per texel of height (mesh scale times the engine's height scale),
    // y: unused, z, w: the |N.V| range over which fins fade (visible below z, gone above w)
    glm::vec4 params{1.f, 0.f, 0.25f, 0.55f};
};
static_assert(offsetof(LvstObjectBlock, model) == 0);
static_assert(offsetof(LvstObjectBlock, normal_matrix) == 64);
static_assert(offsetof(LvstObjectBlock, params) == 128);
static_assert(sizeof(LvstObjectBlock) == 144);

struct LvstMaterialBlock {
    glm::vec4 size{1.f};    // (width, height, 1/width, 1/height) of the window in texels
    glm::vec4 extent{0.f};  // xy: window position of the slices' texel (0, 0); zw: 1 / their size
    // x: tan(theta cap) capping |t(w)|; y: unused (Transmittance::Slab is the LVST_SLAB
    // switch, ShaderFeatures); z: shadow_correlation; w: phase_weight (Material)
    glm::vec4 params{0.f};
    // Level of detail (LVST_LOD): x: the stack's height span h_0 - h_(N-1) in texels; y: the
    // offsets in pixels below which the collapsed layer takes over (0: never); z: mip bias.
    glm::vec4 lod{0.f};
    // x: the slope variance of visible normals (Material::slope_variance; 0: one normal for
    // every view).
    glm::vec4 normals{0.f};
    // LVST_PLANES: component c of plane k (PlaneArray::Kind: colour, attenuation, normal,
    // radiance, specular, lobe) is plane_offset[k][c] + plane_scale[k][c] * the stored texel;
    // set_plane_values() fills them from the planes. Unused by lvst_layers.
    glm::vec4 plane_offset[kPlaneKinds]{};
    glm::vec4 plane_scale[kPlaneKinds]{};
    // x: the height of layer n above the mesh surface, in texels (see mesh_surface_height()),
    // n = 0 the top layer. std140 gives every array element a 16-byte stride.
    glm::vec4 layer_height[kMaxShaderLayers]{};
    // Bytes to upload for a material of `layers` layers (the GLSL array has LVST_LAYER_COUNT).
    static constexpr std::size_t upload_size(int layers) {
        return offsetof(LvstMaterialBlock, layer_height) + 16 * static_cast<std::size_t>(layers);
    }
};
static_assert(offsetof(LvstMaterialBlock, size) == 0);
static_assert(offsetof(LvstMaterialBlock, extent) == 16);
static_assert(offsetof(LvstMaterialBlock, params) == 32);
static_assert(offsetof(LvstMaterialBlock, lod) == 48);
static_assert(offsetof(LvstMaterialBlock, normals) == 64);
static_assert(offsetof(LvstMaterialBlock, plane_offset) == 80);
static_assert(offsetof(LvstMaterialBlock, plane_scale) == 176);
static_assert(offsetof(LvstMaterialBlock, layer_height) == 272);
static_assert(sizeof(glm::vec4) == 16 && sizeof(glm::mat4) == 64);

// The Material block of `m`, as every drawer of the library fills it (the GL renderer, the
// Vulkan and web samples): `slices` the texels the uploaded layer slices cover
// (texture_extent()), `surface` the height of the mesh surface (mesh_surface_height() unless
// the application moves it), `collapse_pixels` and `lod_bias` the level of detail's settings.
LvstMaterialBlock material_block(const Material& m, const TexelRect& slices, float theta_cap_deg,
                                 float surface, float collapse_pixels, float lod_bias);

// The planes' offsets and scales into `b` (LVST_PLANES), each kind at its PlaneArray::Kind.
void set_plane_values(LvstMaterialBlock& b, std::span<const PlaneArray> planes);

}  // namespace lvst::gl
