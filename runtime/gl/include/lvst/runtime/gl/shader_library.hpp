#pragma once
// The LVST GLSL library (runtime/shaders/, embedded into this library by the build) and the
// assembly of a compilable shader from it. Needs no GL context: tools and tests can produce
// the exact text that the renderer compiles.
//
// Files: include files (*.glsl) are guarded, have no #version and no main(); entry points
// (*.vert, *.frag) have a main() and no #version. assemble_shader() prepends the dialect's
// #version prologue and the feature #defines and resolves `#include "file"` lines (each file
// at most once), emitting #line directives whose source-string number is the file's index in
// shader_file_names() so that compiler messages can be mapped back to files.
#include <string>
#include <string_view>
#include <vector>

#include <lvst/runtime/gl/bindings.hpp>
#include <lvst/runtime/lighting.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::gl {

enum class GlslDialect {
    Glsl330Core,  // desktop OpenGL 3.3+ core ("#version 330 core")
    Essl300,      // OpenGL ES 3.0 / WebGL2 ("#version 300 es", highp defaults)
    Glsl450,      // "#version 450": Vulkan through glslang -V or shaderc (which define VULKAN:
                  // descriptor sets, push constants), or desktop OpenGL 4.5
};

// The documented ways to draw (see docs/integration.md).
enum class ShaderEntry {
    Parallax,  // lvst_surface.vert + lvst_parallax.frag: one pass on the base mesh
    Shells,    // lvst_shells.vert + lvst_shells.frag: N instanced offset copies of the mesh
    Fins,      // lvst_fins.vert + lvst_fins.frag: edge-on slices at silhouettes
    Diffuse,   // lvst_surface.vert + lvst_diffuse.frag: plain textured baseline
};
inline constexpr ShaderEntry kAllShaderEntries[] = {ShaderEntry::Parallax, ShaderEntry::Shells,
                                                    ShaderEntry::Fins, ShaderEntry::Diffuse};
std::string_view shader_entry_name(ShaderEntry e);  // "parallax" | "shells" | "fins" | "diffuse"

struct ShaderStageFiles {
    std::string_view vertex;
    std::string_view fragment;
};
ShaderStageFiles shader_entry_files(ShaderEntry e);

// The feature switches of lvst_common.glsl, as #defines. of() sets those the material
// decides; the rest are drawing options.
struct ShaderFeatures {
    int layer_count = 2;                  // LVST_LAYER_COUNT, 1..kMaxShaderLayers
    BrdfModel brdf = BrdfModel::Diffuse;  // LVST_BRDF_LAFORTUNE
    bool slab = false;                    // LVST_SLAB (Transmittance::Slab)
    bool shadows = true;                  // LVST_SHADOWS
    bool fins = false;                    // LVST_FINS
    bool shell_coverage = false;          // LVST_SHELL_COVERAGE (alpha-to-coverage shells)
    int shell_layer = -1;                 // LVST_SHELL_LAYER (-1: every layer, instanced)
    bool level_of_detail = false;         // LVST_LOD (mip levels and the collapsed layer)
    bool planes = false;                  // LVST_PLANES (the asset's arrays, no collapsed layer)
    bool collapse = false;                // LVST_COLLAPSE (with LVST_LOD, not LVST_PLANES)
    bool object_push_constant = false;    // LVST_OBJECT_PUSH_CONSTANT (Vulkan only)
    bool ambient = true;                  // LVST_AMBIENT (0: the ambient term compiled out)
    bool visible_normals = true;          // LVST_VISIBLE_NORMALS (Material::slope_variance > 0)
    bool particle_phase = true;           // LVST_PARTICLE_PHASE (Material::phase_weight > 0)
    bool correlated_shadows = true;       // LVST_CORRELATED_SHADOWS (shadow_correlation > 0)
    bool environment = false;             // LVST_AMBIENT 2: the SH environment too
    int max_lights = 1;                   // LVST_MAX_LIGHTS, 1..kMaxLights
    int shadow_layers = 0;                // LVST_SHADOW_LAYERS (0: every layer above)
    float transmittance_cutoff = 0.f;     // LVST_TRANSMITTANCE_CUTOFF
    Bindings bindings;                    // LVST_*_BINDING, LVST_*_UNIT, LVST_*_SET

    // Ordered, so that programs can be cached by their switches.
    auto operator<=>(const ShaderFeatures&) const = default;

    static ShaderFeatures of(const Material& m) {
        ShaderFeatures f;
        f.layer_count = m.layer_count();
        f.brdf = m.brdf;
        f.slab = m.transmittance == Transmittance::Slab;
        // What the material's reading leaves out is compiled out (exact).
        f.visible_normals = m.slope_variance > 0.f;
        f.particle_phase = m.phase_weight > 0.f;
        f.correlated_shadows = m.shadow_correlation > 0.f;
        return f;
    }
};
inline constexpr int kMaxShaderLayers = 16;

// Names of the embedded files, sorted ("lvst_brdf.glsl", ..., "lvst_surface.vert").
std::vector<std::string> shader_file_names();

// Text of an embedded file as stored in runtime/shaders/. Throws std::out_of_range if unknown.
std::string_view shader_file(std::string_view name);

// "#version ..." plus precision statements (ES) plus the feature #defines, ending in '\n'.
std::string shader_prologue(GlslDialect dialect, const ShaderFeatures& features);

// Prologue + `file` with its includes resolved. Throws std::out_of_range for an unknown file
// or include, std::invalid_argument for layer_count outside 1..kMaxShaderLayers or for
// object_push_constant in a dialect without push constants (GLSL 3.30, ES 3.00).
std::string assemble_shader(std::string_view file, GlslDialect dialect,
                            const ShaderFeatures& features);

}  // namespace lvst::gl
