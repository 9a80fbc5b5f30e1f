// `lvst view M.lvst [--mesh ...]`: an interactive GLFW window. Without a display it fails with
// one line (GLFW in Debian is X11 only).
#include "commands.hpp"

#ifdef LVST_HAVE_GL

#include <cstdio>
#include <memory>
#include <string>

#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/gl_tools/viewer.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/runtime/error.hpp>

#include "tool_common.hpp"

namespace {

struct ViewArgs {
    std::string material;
    std::string mesh = "sphere";
    std::string size = "1024x768";
    std::string mode = "parallax";
    bool fins = false;
    int frames = 0;
};

void run_view(const ViewArgs& a) {
    using namespace lvst;
    using namespace lvst::gl;
    const glm::ivec2 size = tool::parse_size(a.size, "--size");
    ViewerOptions vo;
    vo.width = size.x;
    vo.height = size.y;
    vo.max_frames = a.frames;
    vo.renderer.fins = a.fins;
    if (a.mode == "parallax") {
        vo.renderer.mode = DrawMode::Parallax;
    } else if (a.mode == "shells") {
        vo.renderer.mode = DrawMode::Shells;
    } else if (a.mode == "fins") {
        vo.renderer.fins = true;
    } else if (a.mode == "diffuse") {
        vo.renderer.mode = DrawMode::Diffuse;
    } else {
        throw InputError("--mode '" + a.mode + "': expected parallax, shells, fins or diffuse");
    }
    // Fail on a missing display before reading anything large.
    if (const std::string problem = window_system_problem(); !problem.empty()) {
        throw InputError(problem);
    }
    const Material material = read_material(a.material);
    if (material.layer_count() > kMaxShaderLayers) {
        throw InputError(a.material, "has " + std::to_string(material.layer_count()) +
                                         " layers; the GLSL library draws at most " +
                                         std::to_string(kMaxShaderLayers));
    }
    const MeshData mesh = make_named_mesh(a.mesh);
    vo.title = "lvst view: " + a.material;
    run_viewer(material, mesh, vo);
}

}  // namespace

LVST_COMMAND(80, [](CLI::App& app) {
    auto args = std::make_shared<ViewArgs>();
    auto* sub = app.add_subcommand(
        "view",
        "show a material in an interactive window (GLFW). Keys: 1 parallax, 2 shells, "
        "3 diffuse, F fins, S shadows, Esc quit; left drag: camera, right drag: light, "
        "wheel: zoom");
    sub->add_option("material", args->material, "the .lvst material")->required();
    sub->add_option("--mesh", args->mesh, "plane | sphere | cylinder | torus | FILE.obj")
        ->capture_default_str();
    sub->add_option("--size", args->size, "window size WxH")->capture_default_str();
    sub->add_option("--mode", args->mode, "parallax | shells | fins | diffuse")
        ->capture_default_str();
    sub->add_flag("--fins", args->fins, "add fins at silhouettes");
    sub->add_option("--frames", args->frames, "close after N frames (0: run until closed)")
        ->check(CLI::NonNegativeNumber);
    sub->callback([args] { run_view(*args); });
});

#endif  // LVST_HAVE_GL
