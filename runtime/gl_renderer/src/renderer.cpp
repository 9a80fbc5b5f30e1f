#include <lvst/runtime/gl/renderer.hpp>

#include <algorithm>
#include <cmath>
#include <regex>
#include <stdexcept>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <lvst/runtime/direction.hpp>

#include "gl_function_table.hpp"

namespace lvst::gl {

namespace {

GLuint compile(const GlFunctionTable* gl_, GLenum stage, const std::string& source) {
    const GLuint s = gl_->CreateShader(stage);
    const char* text = source.c_str();
    gl_->ShaderSource(s, 1, &text, nullptr);
    gl_->CompileShader(s);
    GLint ok = 0;
    gl_->GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        gl_->GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
        gl_->GetShaderInfoLog(s, len, nullptr, log.data());
        gl_->DeleteShader(s);
        // Mesa reports "<source>:<line>(<col>)": put the file name back.
        const auto names = shader_file_names();
        std::string named;
        std::smatch m;
        std::string rest = log;
        const std::regex where(R"((\d+):(\d+)\()");
        while (std::regex_search(rest, m, where)) {
            named += m.prefix();
            const std::size_t idx = std::stoul(m[1]);
            named += (idx < names.size() ? names[idx] : m[1].str()) + ":" + m[2].str() + "(";
            rest = m.suffix();
        }
        named += rest;
        throw std::runtime_error(std::string(stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                                 " shader compile failed: " + named);
    }
    return s;
}

// `planes` when they stand for `material`'s layers (checked before anything is uploaded).
std::vector<PlaneArray> checked_planes(std::vector<PlaneArray> planes, const Material& material) {
    if (planes.empty()) throw std::invalid_argument("Renderer: no planes");
    const std::string problem = plane_arrays_problem(planes, material, texture_extent(material));
    if (!problem.empty()) throw std::invalid_argument("Renderer: " + problem);
    return planes;
}

// What the layer array holds for `o`: the collapsed layer only where it can take over.
LayerLevels layer_levels(const RendererOptions& o) {
    if (!o.level_of_detail) return LayerLevels::Base;
    return o.collapse_pixels > 0.f ? LayerLevels::MipsAndCollapsed : LayerLevels::Mips;
}

}  // namespace

unsigned build_program(const GlApi& gl, const std::string& vertex_source,
                       const std::string& fragment_source, const Bindings& bindings) {
    if (!gl.ok()) throw std::invalid_argument("build_program: the GlApi is not loaded");
    const GlFunctionTable* gl_ = &gl.table();
    const GLuint vs = compile(gl_, GL_VERTEX_SHADER, vertex_source);
    GLuint fs = 0;
    try {
        fs = compile(gl_, GL_FRAGMENT_SHADER, fragment_source);
    } catch (...) {
        gl_->DeleteShader(vs);
        throw;
    }
    const GLuint p = gl_->CreateProgram();
    gl_->AttachShader(p, vs);
    gl_->AttachShader(p, fs);
    gl_->LinkProgram(p);
    gl_->DeleteShader(vs);
    gl_->DeleteShader(fs);
    GLint ok = 0;
    gl_->GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        gl_->GetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
        gl_->GetProgramInfoLog(p, len, nullptr, log.data());
        gl_->DeleteProgram(p);
        throw std::runtime_error("program link failed: " + log);
    }
    // Bindings of lvst_common.glsl (GLSL 3.30 / ES 3.00 cannot state them in the source).
    const std::pair<const char*, int> blocks[] = {{"LvstView", bindings.view_block},
                                                  {"LvstObject", bindings.object_block},
                                                  {"LvstMaterial", bindings.material_block}};
    for (const auto& [name, binding] : blocks) {
        const GLuint block = gl_->GetUniformBlockIndex(p, name);
        if (block != GL_INVALID_INDEX)
            gl_->UniformBlockBinding(p, block, static_cast<GLuint>(binding));
    }
    gl_->UseProgram(p);
    const int planes = bindings.planes_unit;
    const std::pair<const char*, int> samplers[] = {{"lvst_layers", bindings.layers_unit},
                                                    {"lvst_fin_slices", bindings.fin_slices_unit},
                                                    {"lvst_base_color", bindings.base_color_unit},
                                                    {"lvst_plane_colour", planes},
                                                    {"lvst_plane_attenuation", planes + 1},
                                                    {"lvst_plane_normal", planes + 2},
                                                    {"lvst_plane_radiance", planes + 3},
                                                    {"lvst_plane_specular", planes + 4},
                                                    {"lvst_plane_lobe", planes + 5}};
    for (const auto& [name, unit] : samplers) {
        const GLint loc = gl_->GetUniformLocation(p, name);
        if (loc >= 0) gl_->Uniform1i(loc, unit);
    }
    gl_->UseProgram(0);
    check_gl(*gl_, "build_program");
    return p;
}

struct Renderer::GpuGeometry {
    const GlFunctionTable* gl_;
    GLuint vao = 0, vbo = 0, ebo = 0;
    GLsizei count = 0;

    template <class V>
    GpuGeometry(const GlFunctionTable* gl, const std::vector<V>& vertices,
                const std::vector<std::uint32_t>& indices, bool fin_layout)
        : gl_(gl) {
        gl_->GenVertexArrays(1, &vao);
        gl_->BindVertexArray(vao);
        gl_->GenBuffers(1, &vbo);
        gl_->BindBuffer(GL_ARRAY_BUFFER, vbo);
        gl_->BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(V)),
                        vertices.data(), GL_STATIC_DRAW);
        gl_->GenBuffers(1, &ebo);
        gl_->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
        gl_->BufferData(GL_ELEMENT_ARRAY_BUFFER,
                        static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)),
                        indices.data(), GL_STATIC_DRAW);
        const auto attrib = [this](GLuint loc, GLint size, std::size_t offset) {
            gl_->EnableVertexAttribArray(loc);
            gl_->VertexAttribPointer(loc, size, GL_FLOAT, GL_FALSE, sizeof(V),
                                     reinterpret_cast<const void*>(offset));
        };
        if (fin_layout) {
            attrib(0, 3, offsetof(FinVertex, position));
            attrib(1, 3, offsetof(FinVertex, normal));
            attrib(2, 4, offsetof(FinVertex, fin));
        } else {
            attrib(0, 3, offsetof(Vertex, position));
            attrib(1, 3, offsetof(Vertex, normal));
            attrib(2, 4, offsetof(Vertex, tangent));
            attrib(3, 2, offsetof(Vertex, uv));
        }
        gl_->BindVertexArray(0);
        count = static_cast<GLsizei>(indices.size());
        check_gl(*gl_, "GpuGeometry");
    }
    ~GpuGeometry() {
        gl_->DeleteVertexArrays(1, &vao);
        const GLuint b[] = {vbo, ebo};
        gl_->DeleteBuffers(2, b);
    }
    GpuGeometry(const GpuGeometry&) = delete;
    GpuGeometry& operator=(const GpuGeometry&) = delete;

    void draw(GLsizei instances = 1) const {
        gl_->BindVertexArray(vao);
        if (instances == 1) {
            gl_->DrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
        } else {
            gl_->DrawElementsInstanced(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr, instances);
        }
        gl_->BindVertexArray(0);
    }
};

Renderer::Renderer(const GlApi& gl, const Material& material, const RendererOptions& options)
    : Renderer(gl, material, options, std::vector<PlaneArray>{}) {}

void Renderer::init() {
    const Material& material = *material_;
    if (!api_.ok()) throw std::invalid_argument("Renderer: the GlApi is not loaded");
    gl_ = &api_.table();
    if (material.layer_count() < 1 || material.layer_count() > kMaxShaderLayers) {
        throw std::invalid_argument(
            "the GLSL library draws 1.." + std::to_string(kMaxShaderLayers) +
            " layers, the material has " + std::to_string(material.layer_count()));
    }
    // Fins are resampled once, when the material is loaded.
    const FinSlices fins = compute_fin_slices(material, options_.fin_slices);
    fin_slices_per_axis_ = fins.slices_per_axis;
    upload_textures(fins);
    // The three blocks get their storage once; draws only rewrite their contents.
    GLuint ubos[3];
    gl_->GenBuffers(3, ubos);
    view_ubo_ = ubos[0];
    object_ubo_ = ubos[1];
    material_ubo_ = ubos[2];
    const std::pair<GLuint, std::size_t> sizes[] = {
        {view_ubo_, sizeof(LvstViewBlock)},
        {object_ubo_, sizeof(LvstObjectBlock)},
        {material_ubo_, LvstMaterialBlock::upload_size(material.layer_count())}};
    for (const auto& [ubo, size] : sizes) {
        gl_->BindBuffer(GL_UNIFORM_BUFFER, ubo);
        gl_->BufferData(GL_UNIFORM_BUFFER, static_cast<GLsizeiptr>(size), nullptr, GL_DYNAMIC_DRAW);
    }
    gl_->BindBuffer(GL_UNIFORM_BUFFER, 0);
    check_gl(*gl_, "Renderer");
}

Renderer::Renderer(const GlApi& gl, const Material& material, std::vector<PlaneArray> planes,
                   const RendererOptions& options)
    : Renderer(gl, material, options, checked_planes(std::move(planes), material)) {}

Renderer::Renderer(const GlApi& gl, const Material& material, const RendererOptions& options,
                   std::vector<PlaneArray>&& planes)
    : api_(gl), material_(&material), options_(options), planes_(std::move(planes)) {
    init();
}

void Renderer::upload_textures(const FinSlices& fins) {
    textures_ = MaterialTextures(api_, *material_, options_.format, &fins, layer_levels(options_),
                                 planes_.empty());
    if (!planes_.empty())
        plane_textures_ =
            PlaneTextures(api_, planes_, material_->tileable, options_.level_of_detail);
}

std::size_t Renderer::layer_bytes() const {
    return planes_.empty() ? textures_.layer_bytes() : plane_textures_.bytes();
}

Renderer::~Renderer() {
    for (auto& [key, p] : programs_) gl_->DeleteProgram(p);
    const GLuint ubos[] = {view_ubo_, object_ubo_, material_ubo_};
    gl_->DeleteBuffers(3, ubos);
}

void Renderer::set_mesh(const MeshData& mesh) {
    mesh_ = std::make_unique<GpuGeometry>(gl_, mesh.vertices, mesh.indices, false);
    mesh_data_ = mesh;
    const FinGeometry fins =
        build_fins(mesh, material_->width, material_->height, fin_slices_per_axis_);
    fins_ = std::make_unique<GpuGeometry>(gl_, fins.vertices, fins.indices, true);
    const float texels = std::sqrt(float(material_->width) * float(material_->height));
    units_per_texel_ = object_units_per_tile(mesh) / texels;
    material_block_stale_ = true;
}

void Renderer::set_options(const RendererOptions& options) {
    const bool reload = options.format != options_.format ||
                        options.fin_slices.slices_per_axis != options_.fin_slices.slices_per_axis ||
                        options.fin_slices.depth != options_.fin_slices.depth ||
                        layer_levels(options) != layer_levels(options_);
    const bool new_bindings = options.bindings != options_.bindings;
    options_ = options;
    material_block_stale_ = true;
    if (new_bindings) {
        for (auto& [key, p] : programs_) gl_->DeleteProgram(p);
        programs_.clear();
    }
    if (reload) {
        const FinSlices fins = compute_fin_slices(*material_, options_.fin_slices);
        const bool new_slices = fins.slices_per_axis != fin_slices_per_axis_;
        fin_slices_per_axis_ = fins.slices_per_axis;
        upload_textures(fins);
        // The fin geometry names slices by index: rebuild it for the new count.
        if (new_slices && mesh_) set_mesh(mesh_data_);
    }
}

unsigned Renderer::program(ShaderEntry entry, int shell_layer) {
    // The material's switches are read here, not at construction: set_options() after a
    // change of the material's reading draws it with the programs of the new one.
    ShaderFeatures f = ShaderFeatures::of(*material_);
    f.shadows = options_.shadows;
    f.shell_coverage = entry == ShaderEntry::Shells && options_.shell_coverage;
    f.shell_layer = shell_layer;
    f.fins = entry == ShaderEntry::Fins;
    f.level_of_detail = options_.level_of_detail;
    f.planes = !planes_.empty();
    f.collapse = layer_levels(options_) == LayerLevels::MipsAndCollapsed;
    f.ambient = ambient_ > 0;
    f.environment = ambient_ == 2;
    f.max_lights = max_lights_;
    f.shadow_layers = options_.shadow_layers;
    f.transmittance_cutoff = options_.transmittance_cutoff;
    f.bindings = options_.bindings;
    const auto key = std::make_pair(static_cast<int>(entry), f);
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    const ShaderStageFiles files = shader_entry_files(entry);
    const GLuint p =
        build_program(api_, assemble_shader(files.vertex, GlslDialect::Glsl330Core, f),
                      assemble_shader(files.fragment, GlslDialect::Glsl330Core, f), f.bindings);
    programs_.emplace(key, p);
    return p;
}

void Renderer::update_material_block() {
    const Material& m = *material_;
    material_block_ = lvst::gl::material_block(
        m, textures_.extent(), options_.theta_cap_deg,
        options_.surface_height.value_or(mesh_surface_height(m)),
        planes_.empty() ? options_.collapse_pixels : 0.f, options_.lod_bias);
    set_plane_values(material_block_, planes_);
    const LvstMaterialBlock& b = material_block_;
    gl_->BindBuffer(GL_UNIFORM_BUFFER, material_ubo_);
    gl_->BufferSubData(GL_UNIFORM_BUFFER, 0,
                       static_cast<GLsizeiptr>(LvstMaterialBlock::upload_size(m.layer_count())),
                       &b);
    material_block_stale_ = false;
}

void Renderer::draw(const Camera& camera, const Light& light, const glm::mat4& model) {
    if (!mesh_) throw std::logic_error("Renderer::draw before set_mesh");
    view_.view_proj = camera.view_proj;
    view_.camera = camera.eye;
    view_.light_dir = glm::vec4(glm::normalize(light.direction), 0.f);
    view_.light_radiance = glm::vec4(light.radiance, 1.f);
    view_.ambient = glm::vec4(light.ambient, 0.f);
    view_.light_count = glm::ivec4(0);
    // Without ambient light the programs leave the ambient term out (0 then: exact).
    ambient_ = light.ambient.x > 0.f || light.ambient.y > 0.f || light.ambient.z > 0.f ? 1 : 0;
    max_lights_ = 1;
    draw_with_view(model);
}

void Renderer::draw(const Camera& camera, const Lighting& lighting, const glm::mat4& model) {
    if (!mesh_) throw std::logic_error("Renderer::draw before set_mesh");
    if (const std::string problem = lighting_problem(lighting); !problem.empty())
        throw std::invalid_argument("Renderer::draw: " + problem);
    view_.view_proj = camera.view_proj;
    view_.camera = camera.eye;
    set_view_lighting(view_, lighting);
    const glm::vec3 a = lighting.ambient;
    ambient_ = lighting.environment ? 2 : (a.x > 0.f || a.y > 0.f || a.z > 0.f ? 1 : 0);
    // The programs are compiled for the lights drawn (LVST_MAX_LIGHTS = their count, each
    // count's programs cached): a program for more lights than it draws pays for them where
    // branches are run masked (llvmpipe: 2 lights in a 4-light program cost what 4 do).
    max_lights_ = std::max(1, static_cast<int>(lighting.lights.size()));
    draw_with_view(model);
}

void Renderer::draw_with_view(const glm::mat4& model) {
    if (material_block_stale_) update_material_block();
    object_.model = model;
    object_.normal_matrix = glm::inverseTranspose(model);
    object_.params = {units_per_texel_ * options_.height_scale, 0.f, options_.fin_fade_full,
                      options_.fin_fade_none};
    gl_->BindBuffer(GL_UNIFORM_BUFFER, view_ubo_);
    gl_->BufferSubData(GL_UNIFORM_BUFFER, 0, sizeof view_, &view_);
    gl_->BindBuffer(GL_UNIFORM_BUFFER, object_ubo_);
    gl_->BufferSubData(GL_UNIFORM_BUFFER, 0, sizeof object_, &object_);
    const Bindings& bind = options_.bindings;
    gl_->BindBufferBase(GL_UNIFORM_BUFFER, static_cast<GLuint>(bind.view_block), view_ubo_);
    gl_->BindBufferBase(GL_UNIFORM_BUFFER, static_cast<GLuint>(bind.object_block), object_ubo_);
    gl_->BindBufferBase(GL_UNIFORM_BUFFER, static_cast<GLuint>(bind.material_block), material_ubo_);
    textures_.bind(bind);
    if (!planes_.empty()) plane_textures_.bind(bind);
    gl_->Enable(GL_DEPTH_TEST);
    gl_->DepthFunc(GL_LESS);
    gl_->DepthMask(GL_TRUE);
    gl_->Enable(GL_CULL_FACE);
    gl_->CullFace(GL_BACK);
    gl_->FrontFace(GL_CCW);
    gl_->Disable(GL_BLEND);
    gl_->Disable(GL_SAMPLE_ALPHA_TO_COVERAGE);

    switch (options_.mode) {
        case DrawMode::Parallax:
            gl_->UseProgram(program(ShaderEntry::Parallax));
            mesh_->draw();
            break;
        case DrawMode::Diffuse:
            gl_->UseProgram(program(ShaderEntry::Diffuse));
            mesh_->draw();
            break;
        case DrawMode::Shells:
            if (options_.shell_coverage) {
                gl_->Enable(GL_SAMPLE_ALPHA_TO_COVERAGE);
            } else {
                // dst = Ll_n + a_n dst (colour); alpha keeps the product of transmittances.
                gl_->Enable(GL_BLEND);
                gl_->BlendFuncSeparate(GL_ONE, GL_SRC_ALPHA, GL_ZERO, GL_SRC_ALPHA);
            }
            if (options_.shell_instancing) {
                gl_->UseProgram(program(ShaderEntry::Shells));
                mesh_->draw(material_->layer_count());
            } else {
                // Bottom first, as the instances are drawn.
                for (int n = material_->layer_count() - 1; n >= 0; --n) {
                    gl_->UseProgram(program(ShaderEntry::Shells, n));
                    mesh_->draw();
                }
            }
            gl_->Disable(GL_SAMPLE_ALPHA_TO_COVERAGE);
            break;
    }
    if (options_.fins && material_->layer_count() > 1) {
        gl_->UseProgram(program(ShaderEntry::Fins));
        gl_->Enable(GL_BLEND);
        gl_->BlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE_MINUS_SRC_ALPHA);
        gl_->DepthMask(GL_FALSE);
        gl_->Disable(GL_CULL_FACE);
        fins_->draw();
        gl_->DepthMask(GL_TRUE);
    }
    gl_->Disable(GL_BLEND);
    gl_->UseProgram(0);
    check_gl(*gl_, "Renderer::draw");
}

}  // namespace lvst::gl
