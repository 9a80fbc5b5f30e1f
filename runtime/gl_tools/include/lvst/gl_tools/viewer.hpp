#pragma once
// An interactive GLFW window around Renderer (what `lvst view` runs). GLFW in Debian is X11
// only, so it needs a display (under Xvfb it runs on Mesa's software GLX).
//
// The material is drawn into an offscreen RGBA32F target, the same linear radiance that
// `lvst render` writes, and shown through a pass that encodes sRGB; so the window looks like
// the pictures, whatever the window's pixel format, and a screenshot is that target read back.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <lvst/runtime/environment.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/renderer.hpp>
#include <lvst/runtime/lighting.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::gl {

// What a key does in the viewer. Scripted runs (ViewerOptions::script) go through the same
// handler as the keyboard, so a script exercises the bindings a person uses.
enum class ViewerAction {
    Parallax,       // draw parallax layers (entry point 1)
    Shells,         // draw shells (entry point 2)
    Diffuse,        // draw the plain diffuse texture (the baseline)
    ToggleFins,     // fins at silhouettes on/off
    ToggleShadows,  // shadows from the layers above on/off
    ToggleLevelOfDetail,  // level of detail (mip levels, the collapsed layer) on/off
    MoreTiles,      // more repeats of the material over the mesh (x sqrt 2)
    FewerTiles,     // fewer repeats (/ sqrt 2)
    NextMesh,       // the next mesh of the list given to run_viewer
    OrbitLeft,      // camera: phi - 5 degrees
    OrbitRight,     // camera: phi + 5 degrees
    OrbitUp,        // camera: theta - 5 degrees (towards the +Z pole)
    OrbitDown,      // camera: theta + 5 degrees
    ZoomIn,         // camera distance x 0.9
    ZoomOut,        // camera distance / 0.9
    LightLeft,      // light: phi - 10 degrees
    LightRight,     // light: phi + 10 degrees
    LightUp,        // light: theta - 5 degrees (towards the zenith)
    LightDown,      // light: theta + 5 degrees
    Reset,          // camera, light and tiling back to the options' values
    Quit,
};

// One key binding: the name a script uses for it (also printed in the help), the keys that
// trigger it and what it does.
struct ViewerKeyBinding {
    ViewerAction action;
    const char* name;  // "1", "f", "+", "left", "esc", ...
    const char* keys;  // as printed in the help: "+ or =", "arrow left"
    const char* what;
};

// Every binding, in the order the help lists them.
const std::vector<ViewerKeyBinding>& viewer_key_bindings();

// The action a script names ("2", "F", "+", "left", ...; case-insensitive), or false.
bool viewer_action_from_name(std::string_view name, ViewerAction& action);

// The key and mouse bindings as lines of text (for stderr at start and for --help).
std::string viewer_help_text();

// A mesh the viewer can show; NextMesh cycles through them in order.
struct ViewerMesh {
    std::string name;  // shown in the title
    MeshData mesh;     // uvs as drawn at tile scale 1 (the mesh's own tiling)
};

struct ViewerOptions {
    std::string title = "lvst view";  // the window title starts with it; the state follows
    int width = 1024, height = 768;
    RendererOptions renderer;
    // Non-empty: the layers are drawn from these planes as stored (LVST_PLANES; the material
    // is the one they were loaded with: Renderer's planes constructor).
    std::vector<PlaneArray> planes;
    float camera_theta = 60.f, camera_phi = -90.f;  // degrees, orbit around the mesh
    float camera_distance = 3.f;                    // bounding radii (perspective), > 1
    float light_theta = 45.f, light_phi = 30.f;     // degrees, world frame
    float light_radiance = 1.f;                     // Li of the key light
    float ambient = 0.3f;                           // ambient from above, fraction of Li
    // Lights besides the key light (at most kMaxLights - 1; world frame), and an environment
    // in place of the ambient: with either, each frame draws the key light, these and the
    // environment or the ambient together (Renderer::draw(camera, Lighting)).
    std::vector<LightSource> added_lights;
    std::optional<ShEnvironment> environment;
    float tile_scale = 1.f;                         // multiplies every mesh's own tiling
    float background = 0.05f;                       // linear grey behind the mesh
    int max_frames = 0;                             // > 0: close after that many frames
    // Actions applied one per frame, the first after frame 1 is shown (frame k + 1 shows the
    // effect of script[k]), then the keyboard as usual.
    std::vector<ViewerAction> script;
    bool print_state_changes = false;  // one line on stderr whenever the mode or tiling changes
};

// The last frame drawn: linear RGB, rows top-down (what write_image takes).
struct ViewerFrame {
    int width = 0, height = 0;
    std::vector<float> rgb;
};

struct ViewerResult {
    int frames = 0;         // frames shown
    std::string state;      // the state at the end, as the title shows it
    ViewerFrame last_frame; // filled when ViewerOptions asked for it (keep_last_frame)
};

// The problem that keeps a window from opening ("no display: DISPLAY is not set ..."), or an
// empty string when GLFW initialises.
std::string window_system_problem();

// Opens the window on meshes[0] and runs until it is closed (Esc, Q, the window's close
// button) or max_frames frames were shown. Controls: viewer_help_text(). With
// keep_last_frame the result holds the last frame read back from the offscreen target.
// Throws std::invalid_argument for an empty mesh list, InputError when no window can be
// opened (one line, naming the display), std::runtime_error on GL failures.
ViewerResult run_viewer(const Material& material, const std::vector<ViewerMesh>& meshes,
                        const ViewerOptions& options, bool keep_last_frame = false);

}  // namespace lvst::gl
