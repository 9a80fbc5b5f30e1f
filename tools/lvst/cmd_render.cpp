// `lvst render M.lvst -o IMG.png [--mesh plane|sphere|cylinder|torus|FILE.obj] [--light T,P]
// [--camera T,P[,D]] [--size WxH] [--mode parallax|shells|fins|diffuse] [--fins] [--no-lod]
// [--collapse-pixels P] [--add-light dir|point:X,Y,Z:R,G,B]... [--sky]`
// (docs/integration.md, "Command line"): headless rendering through OSMesa with the GLSL
// library, PNG (or EXR) written atomically.
#include "commands.hpp"

#ifdef LVST_HAVE_GL

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <lvst/gl_tools/gl_loader.hpp>
#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/gl_tools/offscreen_context.hpp>
#include <lvst/io/image_file.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/lighting.hpp>
#include <lvst/runtime/gl/framebuffer.hpp>
#include <lvst/runtime/gl/renderer.hpp>

#include "light_options.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

struct RenderArgs {
    std::string material;
    std::string output;
    std::string mesh = "plane";
    std::string light = "45,30";
    std::string camera = "50,-90";
    std::string size = "512x512";
    std::string mode = "parallax";
    std::string tiles;
    std::string shell_alpha = "blend";
    bool fins = false;
    bool no_shadows = false;
    bool no_lod = false;
    float collapse_pixels = lvst::gl::RendererOptions{}.collapse_pixels;
    float height_scale = 1.f;
    std::optional<float> surface_height;  // unset: the material's (mesh_surface_height)
    float background = 0.02f;
    float intensity = 1.f;
    float ambient = 0.3f;  // no side turned from the key light is black
    int samples = 0;
    std::vector<std::string> add_lights;  // --add-light dir|point:X,Y,Z:R,G,B
    bool sky = false;                     // --sky: the built-in SH sky instead of the ambient
    std::string environment;              // --environment FILE: a radiance map or SH (.json)
    bool planes = false;  // --planes: a glTF asset's KTX2 arrays sampled as stored (LVST_PLANES)
};

// The picture's geometry from the options: image size, light and camera directions, tiling.
struct RenderView {
    glm::ivec2 size{0};
    glm::vec2 light_theta_phi{0.f};
    glm::vec3 camera{0.f};  // theta, phi, distance (0: orthographic)
    glm::vec2 tiles{0.f};   // 0: the mesh's default
};

RenderView parse_view(const RenderArgs& a) {
    using lvst::InputError;
    namespace tool = lvst::tool;
    RenderView v;
    v.size = tool::parse_size(a.size, "--size");
    if (v.size.x > 8192 || v.size.y > 8192)
        throw InputError("--size '" + a.size + "': at most 8192x8192");
    v.light_theta_phi = tool::parse_pair(a.light, "--light");
    if (v.light_theta_phi.x < 0.f || v.light_theta_phi.x > 180.f)
        throw InputError("--light '" + a.light + "': theta must be in [0, 180] degrees");
    v.camera = tool::parse_camera(a.camera, "--camera");
    if (!a.tiles.empty()) {
        v.tiles = tool::parse_pair(a.tiles, "--tiles");
        if (!(v.tiles.x > 0.f && v.tiles.y > 0.f))
            throw InputError("--tiles '" + a.tiles + "': both counts must be positive");
    }
    return v;
}

// The renderer's options from --mode, --fins, --shell-alpha and the level-of-detail and height
// options, each checked.
lvst::gl::RendererOptions renderer_options(const RenderArgs& a) {
    using lvst::InputError;
    using lvst::gl::DrawMode;
    if (a.surface_height && !std::isfinite(*a.surface_height))
        throw InputError("--surface-height: must be a finite number of texels");
    if (!(a.height_scale >= 0.f) || !std::isfinite(a.height_scale))
        throw InputError("--height-scale: must be a finite number >= 0");
    lvst::gl::RendererOptions ro;
    ro.fins = a.fins;
    if (a.mode == "parallax") {
        ro.mode = DrawMode::Parallax;
    } else if (a.mode == "shells") {
        ro.mode = DrawMode::Shells;
    } else if (a.mode == "fins") {
        ro.mode = DrawMode::Parallax;  // fins stand on the parallax-layered surface
        ro.fins = true;
    } else if (a.mode == "diffuse") {
        ro.mode = DrawMode::Diffuse;
    } else {
        throw InputError("--mode '" + a.mode + "': expected parallax, shells, fins or diffuse");
    }
    ro.shadows = !a.no_shadows;
    ro.level_of_detail = !a.no_lod;
    ro.collapse_pixels = a.collapse_pixels;
    ro.height_scale = a.height_scale;
    ro.surface_height = a.surface_height;
    ro.shell_coverage = a.shell_alpha == "coverage";
    if (a.shell_alpha != "blend" && a.shell_alpha != "coverage")
        throw InputError("--shell-alpha '" + a.shell_alpha + "': expected blend or coverage");
    if (ro.shell_coverage && a.samples < 2)
        throw InputError("--shell-alpha coverage: needs a multisampled target (--samples 4)");
    return ro;
}

// Output checks before the work: the extension decides the format, and the output may not
// be or damage an input.
fs::path checked_output(const RenderArgs& a) {
    const fs::path out{a.output};
    std::string ext = out.extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".png" && ext != ".exr")
        throw lvst::InputError(out, "output must be a .png (sRGB 8-bit) or .exr (linear) image");
    std::vector<lvst::io::OutputInput> inputs{{a.material, "material"}};
    if (fs::path(a.mesh).extension() != "") inputs.push_back({a.mesh, "mesh"});
    lvst::io::check_output(out, lvst::io::OutputKind::Image, inputs);
    return out;
}

// What the draw reports: the GPU bytes of the layers' texels and the GL that drew (read while
// its context is current).
struct DrawReport {
    std::size_t layer_bytes = 0;
    std::string gl;
};

// Draws `material` (from `planes` as stored, when there are any) on `mesh` in an offscreen
// context; gives the linear RGB picture.
lvst::RgbImage draw_offscreen(const RenderArgs& a, const RenderView& v,
                              const lvst::gl::RendererOptions& ro, const lvst::Material& material,
                              const lvst::gl::MeshData& mesh,
                              std::vector<lvst::gl::PlaneArray> planes,
                              const std::optional<lvst::ShEnvironment>& environment,
                              DrawReport& report) {
    using namespace lvst;
    using namespace lvst::gl;
    // llvmpipe takes its thread count from the environment, read when the context is made.
    if (tool::global_options().threads > 0)
        setenv("LP_NUM_THREADS", std::to_string(tool::global_options().threads).c_str(), 1);
    OffscreenContext context;
    const GlApi gl = context.gl_api();
    std::optional<Renderer> drawer;
    if (planes.empty()) {
        drawer.emplace(gl, material, ro);
    } else {
        try {
            drawer.emplace(gl, material, std::move(planes), ro);
        } catch (const std::runtime_error& e) {
            throw InputError(a.material, std::string("--planes: ") + e.what());
        }
    }
    Renderer& renderer = *drawer;
    report.layer_bytes = renderer.layer_bytes();
    report.gl = gl_description();
    renderer.set_mesh(mesh);
    Framebuffer fb = [&] {
        try {
            return Framebuffer(gl, v.size.x, v.size.y, a.samples);
        } catch (const std::invalid_argument& e) {
            throw InputError("--samples " + std::to_string(a.samples), e.what());
        }
    }();
    fb.bind();
    glClearColor(a.background, a.background, a.background, 1.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    Light light;
    light.direction = direction_from_degrees(v.light_theta_phi.x, v.light_theta_phi.y);
    light.radiance = glm::vec3(a.intensity);
    light.ambient = glm::vec3(a.ambient * a.intensity);
    const Camera cam = orbit_camera(bounding_sphere(mesh), v.camera.x, v.camera.y, v.camera.z,
                                    float(v.size.x) / float(v.size.y));
    if (a.add_lights.empty() && !a.sky && !environment) {
        renderer.draw(cam, light);  // the one-light draw, as before the other lights existed
    } else {
        renderer.draw(cam, lvst::tool::added_lighting(
                               {LightKind::Directional, light.direction, light.radiance},
                               lvst::tool::parse_added_lights(a.add_lights), light.ambient, a.sky,
                               environment));
    }
    const std::vector<float> rgba = fb.read_rgba(true);
    RgbImage img(v.size.x, v.size.y);
    for (std::size_t i = 0; i < img.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) img.rgb[i * 3 + c] = rgba[i * 4 + c];
    return img;
}

void run_render(const RenderArgs& a) {
    using namespace lvst;
    const RenderView view = parse_view(a);
    tool::parse_added_lights(a.add_lights);  // checked before the work, like every other option
    const std::optional<ShEnvironment> environment =
        tool::environment_option(a.environment, a.intensity, a.sky);
    const gl::RendererOptions ro = renderer_options(a);
    const fs::path out = checked_output(a);
    tool::OpenedMaterial opened = tool::open_material(a.material, a.planes);
    const Material& material = opened.material;
    if (material.layer_count() > gl::kMaxShaderLayers)
        throw InputError(a.material, "has " + std::to_string(material.layer_count()) +
                                         " layers; the GLSL library draws at most " +
                                         std::to_string(gl::kMaxShaderLayers));
    const gl::MeshData mesh = gl::make_named_mesh(a.mesh, view.tiles);
    const auto t0 = std::chrono::steady_clock::now();
    DrawReport report;
    const RgbImage img =
        draw_offscreen(a, view, ro, material, mesh, std::move(opened.planes), environment, report);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    write_image(out, img);
    auto progress = tool::make_progress();
    progress->note("rendered " + out.string() + ": " + std::to_string(view.size.x) + "x" +
                   std::to_string(view.size.y) + ", " + a.mode +
                   (ro.fins && a.mode != "fins" ? " + fins" : "") + " on " + a.mesh + ", " +
                   std::to_string(static_cast<int>(std::lround(ms))) + " ms (" + report.gl +
                   "), layers " +
                   (a.planes ? "from the asset's planes as stored: " : "as float texels: ") +
                   std::to_string((report.layer_bytes + 512) / 1024) + " KiB on the GPU");
}

}  // namespace

LVST_COMMAND(70, [](CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    auto* sub = app.add_subcommand("render", "render a material on a mesh, headless (OSMesa)");
    sub->add_option("material", args->material,
                    "the material: an .lvst folder, a packed file or an exported .gltf or .glb")
        ->required();
    sub->add_option("-o,--output", args->output, "output image (.png sRGB 8-bit, .exr linear)")
        ->required();
    sub->add_option("--mesh", args->mesh, "plane | sphere | cylinder | torus | FILE.obj")
        ->capture_default_str();
    sub->add_option("--light", args->light, "light direction THETA,PHI in degrees (world frame)")
        ->capture_default_str();
    sub->add_option("--camera", args->camera,
                    "camera direction THETA,PHI[,D] in degrees; D = distance in bounding radii "
                    "(perspective), omitted: orthographic")
        ->capture_default_str();
    sub->add_option("--size", args->size, "image size WxH")->capture_default_str();
    sub->add_option("--mode", args->mode, "parallax | shells | fins | diffuse (plain baseline)")
        ->capture_default_str();
    sub->add_flag("--fins", args->fins, "add fins at silhouettes");
    sub->add_flag("--planes", args->planes, lvst::tool::kPlanesHelp);
    sub->add_flag("--no-shadows", args->no_shadows, "no shadows from the layers above");
    sub->add_flag("--no-lod", args->no_lod,
                  "no level of detail: every lookup at full resolution, every layer (aliases "
                  "where the material is minified)");
    sub->add_option("--collapse-pixels", args->collapse_pixels,
                    "level of detail: the stack is drawn as one collapsed layer where its layers' "
                    "offsets are below this many pixels (0: never, the mip levels alone)")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 64.0, "pixels"));
    sub->add_option("--tiles", args->tiles,
                    "texture repeats U,V over the mesh (default: per mesh)");
    sub->add_option("--surface-height", args->surface_height,
                    "height (texels) of the stack that lies on the mesh (default: the material's "
                    "surface_height, else its bottom layer)");
    sub->add_option("--height-scale", args->height_scale, "scales the height of shells and fins")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 1000.0, ""));
    // Radiance times the brightest texel stays well inside half precision (an EXR output).
    sub->add_option("--intensity", args->intensity, "light radiance Li")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 1000.0, ""));
    sub->add_option("--ambient", args->ambient,
                    "ambient light from above, as a fraction of the key light (0: key light only)")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 10.0, ""));
    sub->add_option("--add-light", args->add_lights,
                    "another light, repeatable (3 at most): dir:X,Y,Z:R,G,B (world direction "
                    "toward it, radiance) or point:X,Y,Z:R,G,B (world position, intensity)");
    sub->add_flag("--sky", args->sky,
                  "light the environment by a built-in SH sky (zenith --ambient) instead of the "
                  "constant ambient");
    sub->add_option("--environment", args->environment, lvst::tool::kEnvironmentHelp);
    sub->add_option("--background", args->background, "background grey (linear)")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 1000.0, ""));
    sub->add_option("--samples", args->samples, "MSAA samples (0: none)")
        ->check(CLI::Range(0, 16))
        ->capture_default_str();
    sub->add_option("--shell-alpha", args->shell_alpha,
                    "blend (ordered, exact) | coverage (alpha-to-coverage, needs --samples)")
        ->capture_default_str();
    sub->callback([args] { run_render(*args); });
});

#endif  // LVST_HAVE_GL
