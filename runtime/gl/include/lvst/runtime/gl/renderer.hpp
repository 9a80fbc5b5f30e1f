#pragma once
// Draws a material on a mesh with the GLSL library: compiles the entry points for the
// material's features, uploads textures and geometry, fills the LvstFrame uniform block and
// sets the GL state each way of drawing needs. Needs a current GL 3.3+ core context with the
// functions loaded (OffscreenContext, or a GLFW window + load_gl_functions()).
//
// Target convention: clear colour to the background and alpha to 1. After draw(), colour is
// the composite over the background and alpha the transmittance of everything drawn (0 where
// the opaque base surface is, 1 where nothing was drawn).
#include <cstddef>
#include <map>
#include <memory>
#include <tuple>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <lvst/runtime/gl/camera.hpp>
#include <lvst/runtime/gl/fin_slices.hpp>
#include <lvst/runtime/gl/gl.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/shader_library.hpp>
#include <lvst/runtime/gl/textures.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::gl {

// The std140 layout of the LvstFrame uniform block of lvst_common.glsl, as float offsets from
// its start (bytes = 4x). The renderer fills the block by hand with these; a test checks them
// against the offsets the GL linker reports, so the shader and the C++ side cannot drift apart.
namespace frame_block {
inline constexpr std::size_t kModel = 0;           // mat4
inline constexpr std::size_t kNormalMatrix = 16;   // mat4
inline constexpr std::size_t kViewProj = 32;       // mat4
inline constexpr std::size_t kCamera = 48;         // vec4
inline constexpr std::size_t kLightDir = 52;       // vec4
inline constexpr std::size_t kLightRadiance = 56;  // vec4
inline constexpr std::size_t kSize = 60;           // vec4 lvst_size
inline constexpr std::size_t kExtent = 64;         // vec4 lvst_extent
inline constexpr std::size_t kParams = 68;         // vec4
inline constexpr std::size_t kLayerHeight = 72;    // vec4 per layer (std140 array stride 16 bytes)
// Floats in the block for `layers` layers.
constexpr std::size_t float_count(int layers) {
    return kLayerHeight + 4 * static_cast<std::size_t>(layers);
}
}  // namespace frame_block

enum class DrawMode {
    Parallax,  // entry point 1 on the base mesh
    Shells,    // entry point 2
    Diffuse,   // the plain textured baseline (not LVST)
};

struct RendererOptions {
    DrawMode mode = DrawMode::Parallax;
    bool fins = false;            // entry point 3 drawn after the surface
    bool shadows = true;          // LVST_SHADOWS
    bool shell_coverage = false;  // shells by alpha-to-coverage (needs an MSAA target)
    float theta_cap_deg = 85.f;   // SPEC §2 cap on |t(w)|
    float height_scale = 1.f;     // multiplies the object-space offset of shells and fins
    float fin_fade_full = 0.25f;  // fins fully visible for |N.V| below this ...
    float fin_fade_none = 0.55f;  // ... and invisible above this
    TextureFormat format = TextureFormat::Float;
    FinSliceOptions fin_slices;
};

struct Light {
    glm::vec3 direction{0.f, 0.f, 1.f};  // world, toward the light (normalised by draw)
    glm::vec3 radiance{1.f};             // Li
};

class Renderer {
public:
    // Throws std::invalid_argument for a material the shaders cannot take (more than
    // kMaxShaderLayers layers), std::runtime_error for a GL compile/link failure.
    Renderer(const Material& material, const RendererOptions& options = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Uploads the mesh (and its fins) and derives object units per texel from it.
    void set_mesh(const MeshData& mesh);
    // Changes mode/fins/shadows/...; programs are compiled on first use and cached. A new
    // texture format or fin slice size re-uploads the textures (and rebuilds the fins).
    void set_options(const RendererOptions& options);
    const RendererOptions& options() const { return options_; }

    // Draws into the bound framebuffer (depth test on; does not clear).
    void draw(const Camera& camera, const Light& light, const glm::mat4& model = glm::mat4(1.f));

    // Object units per texel height of the current mesh (before height_scale).
    float object_units_per_texel() const { return units_per_texel_; }

private:
    struct GpuGeometry;
    GLuint program(ShaderEntry entry);
    void update_uniforms(const Camera& camera, const Light& light, const glm::mat4& model);

    Material material_;
    RendererOptions options_;
    MaterialTextures textures_;
    std::unique_ptr<GpuGeometry> mesh_;
    MeshData mesh_data_;  // kept to rebuild the fins when their slice count changes
    std::unique_ptr<GpuGeometry> fins_;
    float units_per_texel_ = 1.f;
    int fin_slices_per_axis_ = 1;
    GLuint ubo_ = 0;
    std::map<std::tuple<int, bool, bool, bool>, GLuint> programs_;
};

// Compiles and links a program from assembled vertex and fragment sources; on failure throws
// std::runtime_error with the log (file names restored from the #line source numbers).
GLuint build_program(const std::string& vertex_source, const std::string& fragment_source);

}  // namespace lvst::gl
