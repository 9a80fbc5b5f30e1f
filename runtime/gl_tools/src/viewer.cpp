#include <lvst/gl_tools/viewer.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <lvst/gl_tools/gl_loader.hpp>
// After glad: GLFW must not pull in a system GL header of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::gl {

namespace {

std::string g_glfw_error;

void on_glfw_error(int, const char* description) { g_glfw_error = description ? description : ""; }

std::string display_name() {
    const char* d = std::getenv("DISPLAY");
    return d && *d ? std::string("DISPLAY=") + d : std::string("DISPLAY is not set");
}

struct ViewState {
    Renderer* renderer = nullptr;
    float cam_theta, cam_phi, cam_distance, light_theta, light_phi;
    bool left = false, right = false;
    double last_x = 0, last_y = 0;
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    auto* s = static_cast<ViewState*>(glfwGetWindowUserPointer(w));
    RendererOptions o = s->renderer->options();
    switch (key) {
        case GLFW_KEY_ESCAPE:
            glfwSetWindowShouldClose(w, GLFW_TRUE);
            return;
        case GLFW_KEY_1:
            o.mode = DrawMode::Parallax;
            break;
        case GLFW_KEY_2:
            o.mode = DrawMode::Shells;
            break;
        case GLFW_KEY_3:
            o.mode = DrawMode::Diffuse;
            break;
        case GLFW_KEY_F:
            o.fins = !o.fins;
            break;
        case GLFW_KEY_S:
            o.shadows = !o.shadows;
            break;
        default:
            return;
    }
    s->renderer->set_options(o);
}

void on_button(GLFWwindow* w, int button, int action, int) {
    auto* s = static_cast<ViewState*>(glfwGetWindowUserPointer(w));
    const bool down = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_LEFT) s->left = down;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) s->right = down;
    glfwGetCursorPos(w, &s->last_x, &s->last_y);
}

void on_move(GLFWwindow* w, double x, double y) {
    auto* s = static_cast<ViewState*>(glfwGetWindowUserPointer(w));
    const float dx = float(x - s->last_x) * 0.4f, dy = float(y - s->last_y) * 0.4f;
    s->last_x = x;
    s->last_y = y;
    if (s->left) {
        s->cam_phi -= dx;
        s->cam_theta = std::clamp(s->cam_theta - dy, 1.f, 179.f);
    } else if (s->right) {
        s->light_phi -= dx;
        s->light_theta = std::clamp(s->light_theta - dy, 0.f, 89.f);
    }
}

void on_scroll(GLFWwindow* w, double, double dy) {
    auto* s = static_cast<ViewState*>(glfwGetWindowUserPointer(w));
    s->cam_distance = std::clamp(s->cam_distance * (dy > 0 ? 0.9f : 1.1f), 1.1f, 50.f);
}

}  // namespace

std::string window_system_problem() {
    glfwSetErrorCallback(on_glfw_error);
    g_glfw_error.clear();
    if (!glfwInit()) {
        return "no display: cannot open a window (" + display_name() + ": " +
               (g_glfw_error.empty() ? "glfwInit failed" : g_glfw_error) +
               "); use lvst render for images without a display";
    }
    return {};
}

void run_viewer(const Material& material, const MeshData& mesh, const ViewerOptions& options) {
    if (const std::string problem = window_system_problem(); !problem.empty()) {
        throw InputError(problem);
    }
    struct Terminate {
        ~Terminate() { glfwTerminate(); }
    } terminate;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window =
        glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (!window) {
        throw InputError("cannot open a GL 3.3 core window on " + display_name() + ": " +
                         (g_glfw_error.empty() ? "unknown GLFW error" : g_glfw_error));
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);
    if (!load_gl_functions(reinterpret_cast<GLADloadfunc>(&glfwGetProcAddress))) {
        glfwDestroyWindow(window);
        throw std::runtime_error("cannot load the GL functions of the window's context");
    }
    {
        const GlApi api = GlApi::load(
            [](const char* name) { return reinterpret_cast<GlProc>(glfwGetProcAddress(name)); });
        if (!api.ok()) throw std::runtime_error("the GL context lacks " + api.missing());
        Renderer renderer(api, material, options.renderer);
        renderer.set_mesh(mesh);
        const glm::vec4 bounds = bounding_sphere(mesh);
        ViewState state{&renderer,           options.camera_theta,
                        options.camera_phi,  options.camera_distance,
                        options.light_theta, options.light_phi};
        glfwSetWindowUserPointer(window, &state);
        glfwSetKeyCallback(window, on_key);
        glfwSetMouseButtonCallback(window, on_button);
        glfwSetCursorPosCallback(window, on_move);
        glfwSetScrollCallback(window, on_scroll);
        int frames = 0;
        while (!glfwWindowShouldClose(window)) {
            int w = 0, h = 0;
            glfwGetFramebufferSize(window, &w, &h);
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glViewport(0, 0, std::max(w, 1), std::max(h, 1));
            glClearColor(0.05f, 0.05f, 0.06f, 1.f);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            Light light;
            light.direction = direction_from_degrees(state.light_theta, state.light_phi);
            light.ambient = glm::vec3(0.3f);  // as lvst render: no black side
            const Camera cam =
                orbit_camera(bounds, state.cam_theta, state.cam_phi, state.cam_distance,
                             float(std::max(w, 1)) / float(std::max(h, 1)));
            renderer.draw(cam, light);
            glfwSwapBuffers(window);
            glfwPollEvents();
            if (options.max_frames > 0 && ++frames >= options.max_frames) break;
        }
    }
    glfwDestroyWindow(window);
}

}  // namespace lvst::gl
