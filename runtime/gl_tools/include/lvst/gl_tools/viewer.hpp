#pragma once
// An interactive GLFW window around Renderer (what `lvst view` runs). GLFW in Debian is X11
// only, so it needs a display.
#include <string>

#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/renderer.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::gl {

struct ViewerOptions {
    std::string title = "lvst view";
    int width = 1024, height = 768;
    RendererOptions renderer;
    float camera_theta = 60.f, camera_phi = -90.f;  // degrees, orbit around the mesh
    float camera_distance = 3.f;                    // bounding radii
    float light_theta = 45.f, light_phi = 30.f;     // degrees
    int max_frames = 0;                             // > 0: close after that many frames
};

// The problem that keeps a window from opening ("no display: DISPLAY is not set ..."), or an
// empty string when GLFW initialises.
std::string window_system_problem();

// Opens the window and runs until it is closed (Esc) or max_frames frames were shown.
// Controls: left drag orbits the camera, right drag moves the light, wheel zooms, 1/2/3 choose
// parallax / shells / plain diffuse, F toggles fins, S toggles shadows. Throws InputError when
// no window can be opened (one line, naming the display), std::runtime_error on GL failures.
void run_viewer(const Material& material, const MeshData& mesh, const ViewerOptions& options);

}  // namespace lvst::gl
