#include <lvst/runtime/gl/shader_library.hpp>

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>

#include "shader_sources.hpp"

namespace lvst::gl {

std::string_view shader_entry_name(ShaderEntry e) {
    switch (e) {
        case ShaderEntry::Parallax:
            return "parallax";
        case ShaderEntry::Shells:
            return "shells";
        case ShaderEntry::Fins:
            return "fins";
        case ShaderEntry::Diffuse:
            return "diffuse";
    }
    return "?";
}

ShaderStageFiles shader_entry_files(ShaderEntry e) {
    switch (e) {
        case ShaderEntry::Parallax:
            return {"lvst_surface.vert", "lvst_parallax.frag"};
        case ShaderEntry::Shells:
            return {"lvst_shells.vert", "lvst_shells.frag"};
        case ShaderEntry::Fins:
            return {"lvst_fins.vert", "lvst_fins.frag"};
        case ShaderEntry::Diffuse:
            return {"lvst_surface.vert", "lvst_diffuse.frag"};
    }
    throw std::invalid_argument("unknown shader entry");
}

std::vector<std::string> shader_file_names() {
    std::vector<std::string> names;
    for (const auto& s : detail::embedded_shaders()) names.emplace_back(s.name);
    std::sort(names.begin(), names.end());
    return names;
}

namespace {

int file_index(std::string_view name) {
    const auto names = shader_file_names();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::out_of_range("no embedded shader file " + std::string(name));
    return static_cast<int>(it - names.begin());
}

// Appends `name` with its includes expanded; `done` holds the files already expanded (each
// file is expanded once; the include guards would make a second copy empty anyway).
void expand(std::string_view name, std::set<std::string>& done, std::ostringstream& out) {
    if (!done.insert(std::string(name)).second) return;
    const std::string_view text = shader_file(name);
    const int index = file_index(name);
    out << "#line 1 " << index << '\n';
    std::size_t pos = 0;
    int line = 1;
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        const std::string_view l = text.substr(pos, end - pos);
        const std::size_t first = l.find_first_not_of(" \t");
        if (first != std::string_view::npos && l.substr(first).starts_with("#include")) {
            const std::size_t q0 = l.find('"');
            const std::size_t q1 = q0 == std::string_view::npos ? q0 : l.find('"', q0 + 1);
            if (q1 == std::string_view::npos) {
                throw std::out_of_range(std::string(name) + ":" + std::to_string(line) +
                                        ": malformed #include");
            }
            expand(l.substr(q0 + 1, q1 - q0 - 1), done, out);
            // GLSL: the line after "#line N" is line N.
            out << "#line " << (line + 1) << ' ' << index << '\n';
        } else {
            out << l << '\n';
        }
        pos = end + 1;
        ++line;
    }
}

}  // namespace

std::string_view shader_file(std::string_view name) {
    for (const auto& s : detail::embedded_shaders()) {
        if (s.name == name) return s.text;
    }
    throw std::out_of_range("no embedded shader file " + std::string(name));
}

std::string shader_prologue(GlslDialect dialect, const ShaderFeatures& f) {
    if (f.layer_count < 1 || f.layer_count > kMaxShaderLayers) {
        throw std::invalid_argument("shader layer count " + std::to_string(f.layer_count) +
                                    " outside 1.." + std::to_string(kMaxShaderLayers));
    }
    if (f.shadow_layers < 0 || !(f.transmittance_cutoff >= 0.f && f.transmittance_cutoff < 1.f)) {
        throw std::invalid_argument("shadow_layers below 0 or transmittance cutoff outside [0, 1)");
    }
    if (f.shell_layer < -1 || f.shell_layer >= f.layer_count) {
        throw std::invalid_argument("shell_layer " + std::to_string(f.shell_layer) +
                                    " outside -1.." + std::to_string(f.layer_count - 1));
    }
    if (f.max_lights < 1 || f.max_lights > kMaxLights) {
        throw std::invalid_argument("max_lights " + std::to_string(f.max_lights) + " outside 1.." +
                                    std::to_string(kMaxLights));
    }
    if (f.object_push_constant && dialect != GlslDialect::Glsl450) {
        throw std::invalid_argument("push constants need GLSL 4.50 for Vulkan");
    }
    std::ostringstream out;
    if (dialect == GlslDialect::Glsl330Core) {
        out << "#version 330 core\n";
    } else if (dialect == GlslDialect::Glsl450) {
        out << "#version 450\n";
    } else {
        // WebGL2 / ES 3.0: no default float precision in fragment shaders; the model needs
        // highp (exp/log of the lobe, texel positions of large textures).
        out << "#version 300 es\nprecision highp float;\nprecision highp int;\n"
               "precision highp sampler2DArray;\nprecision highp sampler2D;\n";
    }
    out << "#define LVST_LAYER_COUNT " << f.layer_count << '\n'
        << "#define LVST_BRDF_LAFORTUNE " << (f.brdf == BrdfModel::Lafortune ? 1 : 0) << '\n'
        << "#define LVST_SLAB " << (f.slab ? 1 : 0) << '\n'
        << "#define LVST_SHADOWS " << (f.shadows ? 1 : 0) << '\n'
        << "#define LVST_FINS " << (f.fins ? 1 : 0) << '\n'
        << "#define LVST_LOD " << (f.level_of_detail ? 1 : 0) << '\n'
        << "#define LVST_PLANES " << (f.planes ? 1 : 0) << '\n'
        << "#define LVST_COLLAPSE " << (f.collapse && f.level_of_detail && !f.planes ? 1 : 0)
        << '\n'
        << "#define LVST_SHELL_COVERAGE " << (f.shell_coverage ? 1 : 0) << '\n'
        << "#define LVST_SHELL_LAYER " << f.shell_layer << '\n'
        << "#define LVST_AMBIENT " << (f.environment ? 2 : f.ambient ? 1 : 0) << '\n'
        << "#define LVST_VISIBLE_NORMALS " << (f.visible_normals ? 1 : 0) << '\n'
        << "#define LVST_PARTICLE_PHASE " << (f.particle_phase ? 1 : 0) << '\n'
        << "#define LVST_CORRELATED_SHADOWS " << (f.correlated_shadows ? 1 : 0) << '\n'
        << "#define LVST_MAX_LIGHTS " << f.max_lights << '\n'
        << "#define LVST_SHADOW_LAYERS " << f.shadow_layers << '\n'
        << "#define LVST_TRANSMITTANCE_CUTOFF " << std::scientific << f.transmittance_cutoff
        << std::defaultfloat << '\n'
        << "#define LVST_VIEW_BINDING " << f.bindings.view_block << '\n'
        << "#define LVST_OBJECT_BINDING " << f.bindings.object_block << '\n'
        << "#define LVST_MATERIAL_BINDING " << f.bindings.material_block << '\n'
        << "#define LVST_LAYERS_UNIT " << f.bindings.layers_unit << '\n'
        << "#define LVST_FIN_SLICES_UNIT " << f.bindings.fin_slices_unit << '\n'
        << "#define LVST_BASE_COLOR_UNIT " << f.bindings.base_color_unit << '\n'
        << "#define LVST_PLANES_UNIT " << f.bindings.planes_unit << '\n'
        << "#define LVST_OBJECT_PUSH_CONSTANT " << (f.object_push_constant ? 1 : 0) << '\n'
        << "#define LVST_LAYERS_BINDING " << f.bindings.layers_binding << '\n'
        << "#define LVST_FIN_SLICES_BINDING " << f.bindings.fin_slices_binding << '\n'
        << "#define LVST_BASE_COLOR_BINDING " << f.bindings.base_color_binding << '\n'
        << "#define LVST_PLANES_BINDING " << f.bindings.planes_binding << '\n'
        << "#define LVST_VIEW_SET " << f.bindings.view_set << '\n'
        << "#define LVST_OBJECT_SET " << f.bindings.object_set << '\n'
        << "#define LVST_MATERIAL_SET " << f.bindings.material_set << '\n'
        << "#define LVST_LAYERS_SET " << f.bindings.layers_set << '\n'
        << "#define LVST_FIN_SLICES_SET " << f.bindings.fin_slices_set << '\n'
        << "#define LVST_BASE_COLOR_SET " << f.bindings.base_color_set << '\n'
        << "#define LVST_PLANES_SET " << f.bindings.planes_set << '\n';
    return out.str();
}

std::string assemble_shader(std::string_view file, GlslDialect dialect,
                            const ShaderFeatures& features) {
    std::ostringstream out;
    out << shader_prologue(dialect, features);
    std::set<std::string> done;
    expand(file, done, out);
    return out.str();
}

}  // namespace lvst::gl
