#pragma once
// An optional renderer on top of the GLSL library: compiles the entry points for the material's
// features, uploads textures and geometry once, keeps its uniform buffers across draws and sets
// the GL state each way of drawing needs. It calls GL only through a GlApi (the application's
// functions) and needs a current GL 3.3+ core context. A draw allocates nothing and creates no
// GL objects: it rewrites the view and object blocks in place (glBufferSubData), and the
// material block only after set_mesh() or set_options().
//
// Target convention: clear colour to the background and alpha to 1. After draw(), colour is
// the composite over the background and alpha the transmittance of everything drawn (0 where
// the opaque base surface is, 1 where nothing was drawn).
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <lvst/runtime/gl/camera.hpp>
#include <lvst/runtime/gl/fin_slices.hpp>
#include <lvst/runtime/gl/gl_api.hpp>
#include <lvst/runtime/gl/material_textures.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/plane_arrays.hpp>
#include <lvst/runtime/gl/plane_textures.hpp>
#include <lvst/runtime/gl/shader_library.hpp>
#include <lvst/runtime/gl/uniform_blocks.hpp>
#include <lvst/runtime/lighting.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::gl {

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
    // Shells in one instanced draw (LVST_SHELL_LAYER -1) instead of one draw per layer, each
    // with its layer's program: the same image; on llvmpipe 1.4x the frame time at 4 layers.
    bool shell_instancing = false;
    float theta_cap_deg = 85.f;   // docs/model.md, Parallax: cap on |t(w)|
    float height_scale = 1.f;     // multiplies the object-space offset of shells and fins
    float fin_fade_full = 0.25f;  // fins fully visible for |N.V| below this ...
    float fin_fade_none = 0.55f;  // ... and invisible above this
    // Where the mesh surface lies in the stack, in texels of height: layers are drawn at
    // (h_n - surface) above the mesh. Unset: mesh_surface_height() of the material (its
    // `surface_height`, else its bottom layer), so the volume stands on the mesh.
    std::optional<float> surface_height;
    // Level of detail (LVST_LOD, docs/integration.md): lookups read coverage-preserving mip
    // levels of the layers at the fragment's footprint. Off: every lookup at level 0 (aliases
    // when minified). With `collapse_pixels` > 0 (LVST_COLLAPSE, opt-in), where the offsets
    // between the stack's layers are below that many pixels the collapsed layer replaces the
    // stack: an extra layer's storage, and measured farther from the supersampled image than
    // the mip levels alone; what it may save is the layers' lookups on a GPU at a distance.
    bool level_of_detail = true;
    float collapse_pixels = 0.f;
    float lod_bias = 0.f;  // added to the mip level (negative: sharper, more aliasing)
    // Shortcuts, off by default (docs/integration.md, Frame time: their image error):
    int shadow_layers = 0;             // LVST_SHADOW_LAYERS: shadows from the K layers above
    float transmittance_cutoff = 0.f;  // LVST_TRANSMITTANCE_CUTOFF: stop below this
    TextureFormat format = TextureFormat::Float;
    FinSliceOptions fin_slices;
    Bindings bindings;  // uniform buffer binding points and texture units
};

struct Light {
    glm::vec3 direction{0.f, 0.f, 1.f};  // world, toward the light (normalised by draw)
    glm::vec3 radiance{1.f};             // Li
    glm::vec3 ambient{0.f};              // uniform ambient light from above (0: key light only)
};

class Renderer {
public:
    // `material` is not copied and must outlive the renderer: it is read at construction and
    // again only when set_options() changes the texture format or the fin slices. Throws
    // std::invalid_argument for an unloaded GlApi or a material the shaders cannot take (more
    // than kMaxShaderLayers layers), std::runtime_error for a GL compile/link failure.
    Renderer(const GlApi& gl, const Material& material, const RendererOptions& options = {});
    // Draws `material`'s layers from its planes as the asset stores them (LVST_PLANES: the
    // GPU samples the compressed arrays; no lvst_layers is uploaded). `material` gives the
    // stack, the baseline and the fins: the one the planes were loaded with
    // (lvst::asset::load_material_gltf(file, nullptr, &planes)). The planes' mip levels serve
    // level of detail; there is no collapsed layer, so collapse_pixels is not used. Throws
    // std::invalid_argument when plane_arrays_problem() names one, std::runtime_error when GL
    // does not sample a plane's format.
    Renderer(const GlApi& gl, const Material& material, std::vector<PlaneArray> planes,
             const RendererOptions& options = {});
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
    // The same under several lights and an environment, in the world frame (docs/integration.md,
    // Lights): lighting.lights[0] is the key light. One light and no environment compile the
    // programs of the draw above; more lights LVST_MAX_LIGHTS = their count, an environment
    // LVST_AMBIENT 2. Throws std::invalid_argument for lighting that fails lighting_problem().
    void draw(const Camera& camera, const Lighting& lighting,
              const glm::mat4& model = glm::mat4(1.f));

    // Object units per texel height of the current mesh (before height_scale).
    float object_units_per_texel() const { return units_per_texel_; }
    // Whether the layers come from the planes, and the bytes the layers' texels take on the
    // GPU (every level: the planes as stored, or lvst_layers).
    bool draws_planes() const { return !planes_.empty(); }
    std::size_t layer_bytes() const;
    // The blocks as the last draw uploaded them.
    const LvstViewBlock& view_block() const { return view_; }
    const LvstObjectBlock& object_block() const { return object_; }
    const LvstMaterialBlock& material_block() const { return material_block_; }

private:
    struct GpuGeometry;
    Renderer(const GlApi& gl, const Material& material, const RendererOptions& options,
             std::vector<PlaneArray>&& planes);
    void init();
    void upload_textures(const FinSlices& fins);
    // The program of `entry` for the current options; `shell_layer` >= 0: the shells program
    // of that layer alone (LVST_SHELL_LAYER).
    unsigned program(ShaderEntry entry, int shell_layer = -1);
    void update_material_block();
    void draw_with_view(const glm::mat4& model);

    GlApi api_;
    const GlFunctionTable* gl_ = nullptr;
    const Material* material_;
    RendererOptions options_;
    MaterialTextures textures_;
    std::vector<PlaneArray> planes_;  // empty: lvst_layers
    PlaneTextures plane_textures_;
    std::unique_ptr<GpuGeometry> mesh_;
    MeshData mesh_data_;  // kept to rebuild the fins when their slice count changes
    std::unique_ptr<GpuGeometry> fins_;
    float units_per_texel_ = 1.f;
    int fin_slices_per_axis_ = 1;
    unsigned view_ubo_ = 0, object_ubo_ = 0, material_ubo_ = 0;
    LvstViewBlock view_;
    LvstObjectBlock object_;
    LvstMaterialBlock material_block_;
    bool material_block_stale_ = true;
    // LVST_AMBIENT of the current draw: 0 no ambient, 1 an ambient term, 2 an environment.
    int ambient_ = 0;
    int max_lights_ = 1;  // LVST_MAX_LIGHTS of the current draw
    std::map<std::pair<int, ShaderFeatures>, unsigned> programs_;  // by entry and switches
};

// Compiles and links a program from assembled vertex and fragment sources and points its
// blocks and samplers at `bindings`; on failure throws std::runtime_error with the log (file
// names restored from the #line source numbers).
unsigned build_program(const GlApi& gl, const std::string& vertex_source,
                       const std::string& fragment_source, const Bindings& bindings = {});

}  // namespace lvst::gl
