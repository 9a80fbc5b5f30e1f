#pragma once
// Where the GLSL library expects its uniform blocks and textures. No GL.
namespace lvst::gl {

// Uniform buffer binding points and texture units the GLSL library uses. The defaults match
// the #ifndef defaults of lvst_common.glsl; to move them, set these and pass the same values
// as ShaderFeatures::bindings (assemble_shader() then #defines them for GLSL versions that
// state bindings in the source; with GLSL 3.30 the application sets them after linking, as
// Renderer does).
struct Bindings {
    int view_block = 0;
    int object_block = 1;
    int material_block = 2;
    int layers_unit = 0;      // sampler2DArray lvst_layers
    int fin_slices_unit = 1;  // sampler2DArray lvst_fin_slices
    int base_color_unit = 2;  // sampler2D lvst_base_color

    bool operator==(const Bindings&) const = default;
};

}  // namespace lvst::gl
