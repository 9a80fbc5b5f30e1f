#pragma once
// Where the GLSL library expects its uniform blocks and textures. No GL.
#include <compare>

namespace lvst::gl {

// Uniform buffer binding points and texture units the GLSL library uses. The defaults match
// the #ifndef defaults of lvst_common.glsl; to move them, set these and pass the same values
// as ShaderFeatures::bindings (assemble_shader() then #defines them for GLSL versions that
// state bindings in the source; with GLSL 3.30 the application sets them after linking, as
// Renderer does).
//
// Under Vulkan (GlslDialect::Glsl450 compiled with VULKAN defined) the blocks keep their
// binding numbers, the samplers are combined image samplers at the *_binding numbers below
// (blocks and samplers share one binding space per descriptor set, so the defaults differ from
// the units), and each block and sampler is in descriptor set *_set. Two of them on the same
// set and binding do not compile.
struct Bindings {
    int view_block = 0;
    int object_block = 1;
    int material_block = 2;
    int layers_unit = 0;      // sampler2DArray lvst_layers
    int fin_slices_unit = 1;  // sampler2DArray lvst_fin_slices
    int base_color_unit = 2;  // sampler2D lvst_base_color
    // LVST_PLANES: the kinds' sampler2DArray lvst_plane_* at units planes_unit + k (k the
    // PlaneArray::Kind), in place of lvst_layers.
    int planes_unit = 3;
    // Vulkan only: sampler bindings (LVST_*_BINDING) and descriptor sets (LVST_*_SET).
    int layers_binding = 3;
    int fin_slices_binding = 4;
    int base_color_binding = 5;
    int planes_binding = 6;  // LVST_PLANES: planes_binding + k, k = 0..5
    int view_set = 0;
    int object_set = 0;
    int material_set = 0;
    int layers_set = 0;
    int fin_slices_set = 0;
    int base_color_set = 0;
    int planes_set = 0;

    auto operator<=>(const Bindings&) const = default;
};

}  // namespace lvst::gl
