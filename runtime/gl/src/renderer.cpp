#include <lvst/runtime/gl/renderer.hpp>

#include <cmath>
#include <regex>
#include <stdexcept>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <lvst/runtime/direction.hpp>

namespace lvst::gl {

namespace {

GLuint compile(GLenum stage, const std::string& source) {
    const GLuint s = glCreateShader(stage);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
        glGetShaderInfoLog(s, len, nullptr, log.data());
        glDeleteShader(s);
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

}  // namespace

GLuint build_program(const std::string& vertex_source, const std::string& fragment_source) {
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fragment_source);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    const GLuint p = glCreateProgram();
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glLinkProgram(p);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
        std::string log(static_cast<std::size_t>(std::max(len, 1)), '\0');
        glGetProgramInfoLog(p, len, nullptr, log.data());
        glDeleteProgram(p);
        throw std::runtime_error("program link failed: " + log);
    }
    // Bindings of lvst_common.glsl (GLSL 3.30 / ES 3.00 cannot state them in the source).
    const GLuint block = glGetUniformBlockIndex(p, "LvstFrame");
    if (block != GL_INVALID_INDEX) glUniformBlockBinding(p, block, 0);
    glUseProgram(p);
    const char* samplers[] = {"lvst_layers", "lvst_fin_slices", "lvst_base_color"};
    for (int unit = 0; unit < 3; ++unit) {
        const GLint loc = glGetUniformLocation(p, samplers[unit]);
        if (loc >= 0) glUniform1i(loc, unit);
    }
    glUseProgram(0);
    check_gl("build_program");
    return p;
}

struct Renderer::GpuGeometry {
    GLuint vao = 0, vbo = 0, ebo = 0;
    GLsizei count = 0;

    template <class V>
    GpuGeometry(const std::vector<V>& vertices, const std::vector<std::uint32_t>& indices,
                bool fin_layout) {
        glGenVertexArrays(1, &vao);
        glBindVertexArray(vao);
        glGenBuffers(1, &vbo);
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(V)),
                     vertices.data(), GL_STATIC_DRAW);
        glGenBuffers(1, &ebo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                     static_cast<GLsizeiptr>(indices.size() * sizeof(std::uint32_t)),
                     indices.data(), GL_STATIC_DRAW);
        const auto attrib = [](GLuint loc, GLint size, std::size_t offset) {
            glEnableVertexAttribArray(loc);
            glVertexAttribPointer(loc, size, GL_FLOAT, GL_FALSE, sizeof(V),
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
        glBindVertexArray(0);
        count = static_cast<GLsizei>(indices.size());
        check_gl("GpuGeometry");
    }
    ~GpuGeometry() {
        glDeleteVertexArrays(1, &vao);
        const GLuint b[] = {vbo, ebo};
        glDeleteBuffers(2, b);
    }
    GpuGeometry(const GpuGeometry&) = delete;
    GpuGeometry& operator=(const GpuGeometry&) = delete;

    void draw(GLsizei instances = 1) const {
        glBindVertexArray(vao);
        if (instances == 1) {
            glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
        } else {
            glDrawElementsInstanced(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr, instances);
        }
        glBindVertexArray(0);
    }
};

Renderer::Renderer(const Material& material, const RendererOptions& options)
    : material_(material), options_(options) {
    if (material.layer_count() < 1 || material.layer_count() > kMaxShaderLayers) {
        throw std::invalid_argument(
            "the GLSL library draws 1.." + std::to_string(kMaxShaderLayers) +
            " layers, the material has " + std::to_string(material.layer_count()));
    }
    // Fins are resampled once, when the material is loaded.
    const FinSlices fins = compute_fin_slices(material_, options_.fin_slices);
    fin_slices_per_axis_ = fins.slices_per_axis;
    textures_ = MaterialTextures(material_, options_.format, &fins);
    glGenBuffers(1, &ubo_);
    check_gl("Renderer");
}

Renderer::~Renderer() {
    for (auto& [key, p] : programs_) glDeleteProgram(p);
    glDeleteBuffers(1, &ubo_);
}

void Renderer::set_mesh(const MeshData& mesh) {
    mesh_ = std::make_unique<GpuGeometry>(mesh.vertices, mesh.indices, false);
    mesh_data_ = mesh;
    const FinGeometry fins =
        build_fins(mesh, material_.width, material_.height, fin_slices_per_axis_);
    fins_ = std::make_unique<GpuGeometry>(fins.vertices, fins.indices, true);
    const float texels = std::sqrt(float(material_.width) * float(material_.height));
    units_per_texel_ = object_units_per_tile(mesh) / texels;
}

void Renderer::set_options(const RendererOptions& options) {
    const bool reload = options.format != options_.format ||
                        options.fin_slices.slices_per_axis != options_.fin_slices.slices_per_axis ||
                        options.fin_slices.depth != options_.fin_slices.depth;
    options_ = options;
    if (reload) {
        const FinSlices fins = compute_fin_slices(material_, options_.fin_slices);
        const bool new_slices = fins.slices_per_axis != fin_slices_per_axis_;
        fin_slices_per_axis_ = fins.slices_per_axis;
        textures_ = MaterialTextures(material_, options_.format, &fins);
        // The fin geometry names slices by index: rebuild it for the new count.
        if (new_slices && mesh_) set_mesh(mesh_data_);
    }
}

GLuint Renderer::program(ShaderEntry entry) {
    const bool coverage = entry == ShaderEntry::Shells && options_.shell_coverage;
    const auto key = std::make_tuple(static_cast<int>(entry), options_.shadows, coverage,
                                     entry == ShaderEntry::Fins);
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    ShaderFeatures f = ShaderFeatures::of(material_);
    f.shadows = options_.shadows;
    f.shell_coverage = coverage;
    f.fins = entry == ShaderEntry::Fins;
    const ShaderStageFiles files = shader_entry_files(entry);
    const GLuint p = build_program(assemble_shader(files.vertex, GlslDialect::Glsl330Core, f),
                                   assemble_shader(files.fragment, GlslDialect::Glsl330Core, f));
    programs_.emplace(key, p);
    return p;
}

void Renderer::update_uniforms(const Camera& camera, const Light& light, const glm::mat4& model) {
    namespace fb = frame_block;
    std::vector<float> block(fb::float_count(material_.layer_count()), 0.f);
    float* b = block.data();
    const glm::mat4 normal_matrix = glm::inverseTranspose(model);
    std::copy_n(glm::value_ptr(model), 16, b + fb::kModel);
    std::copy_n(glm::value_ptr(normal_matrix), 16, b + fb::kNormalMatrix);
    std::copy_n(glm::value_ptr(camera.view_proj), 16, b + fb::kViewProj);
    const auto vec4 = [b](std::size_t offset, float x, float y, float z, float w) {
        b[offset] = x;
        b[offset + 1] = y;
        b[offset + 2] = z;
        b[offset + 3] = w;
    };
    const glm::vec3 l = glm::normalize(light.direction);
    const float tan_cap = std::tan(options_.theta_cap_deg * kDegToRad);
    vec4(fb::kCamera, camera.eye.x, camera.eye.y, camera.eye.z, camera.eye.w);
    vec4(fb::kLightDir, l.x, l.y, l.z, 0.f);
    vec4(fb::kLightRadiance, light.radiance.r, light.radiance.g, light.radiance.b, 1.f);
    // uv -> window texel positions use the window; lookups use what the slices cover.
    vec4(fb::kSize, float(material_.width), float(material_.height), 1.f / float(material_.width),
         1.f / float(material_.height));
    const TexelRect& e = textures_.extent();
    vec4(fb::kExtent, float(e.x), float(e.y), 1.f / float(e.width), 1.f / float(e.height));
    vec4(fb::kParams, tan_cap, units_per_texel_ * options_.height_scale, options_.fin_fade_full,
         options_.fin_fade_none);
    for (int n = 0; n < material_.layer_count(); ++n) {
        b[fb::kLayerHeight + 4 * static_cast<std::size_t>(n)] = material_.layers[n].height;
    }
    glBindBuffer(GL_UNIFORM_BUFFER, ubo_);
    glBufferData(GL_UNIFORM_BUFFER, static_cast<GLsizeiptr>(block.size() * sizeof(float)),
                 block.data(), GL_DYNAMIC_DRAW);
    glBindBufferBase(GL_UNIFORM_BUFFER, 0, ubo_);
}

void Renderer::draw(const Camera& camera, const Light& light, const glm::mat4& model) {
    if (!mesh_) throw std::logic_error("Renderer::draw before set_mesh");
    update_uniforms(camera, light, model);
    textures_.bind();
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glDisable(GL_BLEND);
    glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);

    switch (options_.mode) {
        case DrawMode::Parallax:
            glUseProgram(program(ShaderEntry::Parallax));
            mesh_->draw();
            break;
        case DrawMode::Diffuse:
            glUseProgram(program(ShaderEntry::Diffuse));
            mesh_->draw();
            break;
        case DrawMode::Shells:
            glUseProgram(program(ShaderEntry::Shells));
            if (options_.shell_coverage) {
                glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
            } else {
                // dst = Ll_n + a_n dst (colour); alpha keeps the product of transmittances.
                glEnable(GL_BLEND);
                glBlendFuncSeparate(GL_ONE, GL_SRC_ALPHA, GL_ZERO, GL_SRC_ALPHA);
            }
            mesh_->draw(material_.layer_count());
            glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
            break;
    }
    if (options_.fins && material_.layer_count() > 1) {
        glUseProgram(program(ShaderEntry::Fins));
        glEnable(GL_BLEND);
        glBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        glDisable(GL_CULL_FACE);
        fins_->draw();
        glDepthMask(GL_TRUE);
    }
    glDisable(GL_BLEND);
    glUseProgram(0);
    check_gl("Renderer::draw");
}

}  // namespace lvst::gl
