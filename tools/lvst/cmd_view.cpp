// `lvst view M.lvst [--mesh ...] [--frames N --keys K,... --screenshot FILE]`: an interactive
// GLFW window (docs/integration.md, "Command line"). Without a display it fails with one line
// (GLFW in Debian is X11 only). --frames, --keys and --screenshot script a run, so that the
// window path can be checked under Xvfb.
#include "commands.hpp"

#ifdef LVST_HAVE_GL

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/gl_tools/viewer.hpp>
#include <lvst/io/image_file.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/error.hpp>

#include "interrupt.hpp"
#include "light_options.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

struct ViewArgs {
    std::string material;
    std::string mesh = "sphere";
    std::string size = "1024x768";
    std::string mode = "parallax";
    std::string light = "45,30";
    std::string camera = "60,-90,3";
    std::string keys;
    std::string screenshot;
    float tile_scale = 1.f;
    float intensity = 1.f;
    float ambient = 0.3f;
    bool fins = false;
    bool no_shadows = false;
    bool no_lod = false;
    int frames = 0;
    std::vector<std::string> add_lights;  // --add-light dir|point:X,Y,Z:R,G,B
    bool sky = false;                     // --sky: the built-in SH sky instead of the ambient
    std::string environment;              // --environment FILE: a radiance map or SH (.json)
    bool planes = false;  // --planes: a glTF asset's KTX2 arrays sampled as stored (LVST_PLANES)
};

// "2,f,+" -> the viewer's actions, each name as viewer_key_bindings() spells it.
std::vector<lvst::gl::ViewerAction> parse_keys(const std::string& text) {
    std::vector<lvst::gl::ViewerAction> actions;
    if (text.empty()) return actions;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string name = text.substr(start, comma - start);
        lvst::gl::ViewerAction action;
        if (!lvst::gl::viewer_action_from_name(name, action)) {
            std::string known;
            for (const auto& b : lvst::gl::viewer_key_bindings()) {
                if (!known.empty()) known += ' ';
                known += b.name;
            }
            throw lvst::InputError("--keys '" + text + "': unknown key '" + name +
                                   "' (keys: " + known + ")");
        }
        actions.push_back(action);
        start = comma + 1;
    }
    return actions;
}

// The meshes M cycles through: the primitives, and the OBJ file if one was named, starting at
// the one --mesh chose.
std::vector<lvst::gl::ViewerMesh> make_meshes(const std::string& chosen) {
    using namespace lvst::gl;
    std::vector<ViewerMesh> meshes;
    std::size_t first = 0;
    for (const char* name : {"plane", "sphere", "cylinder", "torus"}) {
        if (chosen == name) first = meshes.size();
        meshes.push_back({name, make_named_mesh(name)});
    }
    if (std::none_of(meshes.begin(), meshes.end(),
                     [&](const ViewerMesh& m) { return m.name == chosen; })) {
        first = meshes.size();
        meshes.push_back({fs::path(chosen).filename().string(), make_named_mesh(chosen)});
    }
    std::rotate(meshes.begin(), meshes.begin() + static_cast<std::ptrdiff_t>(first), meshes.end());
    return meshes;
}

void run_view(const ViewArgs& a) {
    // Nothing to clean up while the window waits: Ctrl-C closes it at once.
    lvst::tool::restore_default_signal_actions();
    using namespace lvst;
    using namespace lvst::gl;
    const glm::ivec2 size = tool::parse_size(a.size, "--size");
    if (size.x > 8192 || size.y > 8192) {
        throw InputError("--size '" + a.size + "': at most 8192x8192");
    }
    ViewerOptions vo;
    vo.width = size.x;
    vo.height = size.y;
    vo.max_frames = a.frames;
    vo.renderer.fins = a.fins;
    vo.renderer.shadows = !a.no_shadows;
    vo.renderer.level_of_detail = !a.no_lod;
    if (a.mode == "parallax") {
        vo.renderer.mode = DrawMode::Parallax;
    } else if (a.mode == "shells") {
        vo.renderer.mode = DrawMode::Shells;
    } else if (a.mode == "fins") {
        vo.renderer.fins = true;  // fins stand on the parallax-layered surface, as in render
    } else if (a.mode == "diffuse") {
        vo.renderer.mode = DrawMode::Diffuse;
    } else {
        throw InputError("--mode '" + a.mode + "': expected parallax, shells, fins or diffuse");
    }
    const glm::vec2 light = tool::parse_pair(a.light, "--light");
    if (light.x < 0.f || light.x > 180.f) {
        throw InputError("--light '" + a.light + "': theta must be in [0, 180] degrees");
    }
    vo.light_theta = light.x;
    vo.light_phi = light.y;
    const glm::vec3 camera = tool::parse_camera(a.camera, "--camera");
    vo.camera_theta = camera.x;
    vo.camera_phi = camera.y;
    if (camera.z > 0.f) vo.camera_distance = camera.z;
    vo.tile_scale = a.tile_scale;
    vo.light_radiance = a.intensity;
    vo.ambient = a.ambient;
    vo.added_lights = tool::parse_added_lights(a.add_lights);
    if (a.sky) vo.environment = tool::sky_environment(glm::vec3(a.ambient * a.intensity));
    if (auto env = tool::environment_option(a.environment, a.intensity, a.sky))
        vo.environment = env;
    vo.script = parse_keys(a.keys);
    if (a.frames > 0 && static_cast<std::size_t>(a.frames) <= vo.script.size()) {
        throw InputError("--frames " + std::to_string(a.frames) + ": too few for the " +
                         std::to_string(vo.script.size()) +
                         " keys of --keys (one key a frame after the first: at least " +
                         std::to_string(vo.script.size() + 1) + ")");
    }
    const fs::path shot{a.screenshot};
    if (!a.screenshot.empty()) {
        if (!is_picture_extension(shot)) {
            throw InputError(shot, "the screenshot must be a .png, .jpg or .exr image");
        }
        std::vector<io::OutputInput> inputs{{a.material, "material"}};
        if (fs::path(a.mesh).extension() != "") inputs.push_back({a.mesh, "mesh"});
        io::check_output(shot, io::OutputKind::Image, inputs);
    }
    // Cheap checks of the material before the display: a missing file is named as such, with
    // or without a display.
    const fs::path material_path{a.material};
    if (!fs::exists(material_path)) throw InputError(material_path, "no such material");
    std::vector<ViewerMesh> meshes = make_meshes(a.mesh);
    // Fail on a missing display before reading anything large.
    if (const std::string problem = window_system_problem(); !problem.empty()) {
        throw InputError(problem);
    }
    tool::OpenedMaterial opened = tool::open_material(material_path, a.planes);
    const Material& material = opened.material;
    vo.planes = std::move(opened.planes);
    if (material.layer_count() > kMaxShaderLayers) {
        throw InputError(a.material, "has " + std::to_string(material.layer_count()) +
                                         " layers; the GLSL library draws at most " +
                                         std::to_string(kMaxShaderLayers));
    }
    vo.title = "lvst view: " + material_path.filename().string();
    const bool quiet = tool::global_options().quiet;
    vo.print_state_changes = !quiet;
    if (!quiet) std::fputs(viewer_help_text().c_str(), stderr);

    const ViewerResult result = run_viewer(material, meshes, vo, !a.screenshot.empty());
    if (!a.screenshot.empty()) {
        if (result.last_frame.rgb.empty()) throw InputError(shot, "no frame was drawn to save");
        RgbImage img(result.last_frame.width, result.last_frame.height);
        img.rgb = result.last_frame.rgb;
        write_image(shot, img);
    }
    auto progress = tool::make_progress();
    std::string summary = "view: ";
    summary += std::to_string(result.frames);
    summary += result.frames == 1 ? " frame, " : " frames, ";
    summary += result.state;
    if (!a.screenshot.empty()) {
        summary += "; saved ";
        summary += shot.string();
    }
    progress->note(summary);
}

}  // namespace

LVST_COMMAND(80, [](CLI::App& app) {
    auto args = std::make_shared<ViewArgs>();
    auto* sub = app.add_subcommand(
        "view",
        "show a material in an interactive window (GLFW; keys are printed at start: 1/2/3 "
        "parallax/shells/diffuse, F fins, +/- tiling, M mesh, arrows and left drag: camera, "
        "IJKL and right drag: light, wheel: zoom, Esc quit)");
    sub->add_option("material", args->material,
                    "the material: an .lvst folder, a packed file or an exported .gltf or .glb")
        ->required();
    sub->add_option("--mesh", args->mesh,
                    "first mesh: plane | sphere | cylinder | torus | FILE.obj (M cycles)")
        ->capture_default_str();
    sub->add_option("--size", args->size, "window size WxH")->capture_default_str();
    sub->add_option("--mode", args->mode, "parallax | shells | fins | diffuse")
        ->capture_default_str();
    sub->add_flag("--fins", args->fins, "add fins at silhouettes");
    sub->add_flag("--no-shadows", args->no_shadows, "no shadows from the layers above");
    sub->add_flag("--no-lod", args->no_lod,
                  "start without level of detail (key D toggles it): every lookup at full "
                  "resolution, every layer");
    sub->add_option("--light", args->light, "light direction THETA,PHI in degrees (world frame)")
        ->capture_default_str();
    sub->add_option("--camera", args->camera,
                    "camera THETA,PHI[,D] in degrees, D = distance in bounding radii")
        ->capture_default_str();
    sub->add_option("--tile-scale", args->tile_scale,
                    "multiplies each mesh's own tiling (lvst render's defaults)")
        ->capture_default_str()
        ->check(lvst::tool::real_in(1.0 / 16.0, 64.0, ""));
    sub->add_option("--intensity", args->intensity, "light radiance Li")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 1000.0, ""));
    sub->add_option("--ambient", args->ambient,
                    "ambient light from above, as a fraction of the key light")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 10.0, ""));
    sub->add_option("--add-light", args->add_lights,
                    "another light besides the key light, up to 3: dir:X,Y,Z (world direction "
                    "toward it) or point:X,Y,Z (world position), then :R,G,B (radiance; point: "
                    "intensity); e.g. dir:-1,0,1:0.5,0.4,0.3");
    sub->add_flag("--planes", args->planes, lvst::tool::kPlanesHelp);
    sub->add_flag("--sky", args->sky,
                  "light the environment by a built-in SH sky (zenith --ambient) instead of the "
                  "constant ambient from above");
    sub->add_option("--environment", args->environment, lvst::tool::kEnvironmentHelp);
    sub->add_option("--frames", args->frames, "close after N frames (0: run until closed)")
        ->check(lvst::tool::integer_in(0, 1000000, ""));
    sub->add_option("--keys", args->keys,
                    "keys pressed one a frame from the second frame on, comma-separated names "
                    "as in the key list (e.g. 2,f,+,m,left)");
    sub->add_option("--screenshot", args->screenshot,
                    "save the last frame when the window closes (.png sRGB, .exr linear)");
    sub->callback([args] { run_view(*args); });
});

#endif  // LVST_HAVE_GL
