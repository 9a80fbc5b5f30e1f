#include <lvst/gl_tools/viewer.hpp>

#include <algorithm>
#include <optional>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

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

// "%g" with at most two decimals: tile counts after sqrt(2) steps read 5.66, not 5.65685.
std::string short_number(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", std::round(double(v) * 100.0) / 100.0);
    return buf;
}

// The material's texels are drawn into this RGBA32F target (as lvst render's Framebuffer, but
// with a texture, so that the present pass can read it) and then encoded to sRGB on the way to
// the window. GL 3.3 core calls through glad, which the window's context loaded.
class FrameTarget {
public:
    FrameTarget() = default;
    FrameTarget(const FrameTarget&) = delete;
    FrameTarget& operator=(const FrameTarget&) = delete;
    ~FrameTarget() { release(); }

    int width() const { return width_; }
    int height() const { return height_; }
    unsigned texture() const { return color_; }

    // (Re)creates the storage when the size changed.
    void resize(int width, int height) {
        if (width == width_ && height == height_ && fbo_ != 0) return;
        release();
        width_ = width;
        height_ = height;
        glGenTextures(1, &color_);
        glBindTexture(GL_TEXTURE_2D, color_);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, width, height, 0, GL_RGBA, GL_FLOAT, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glBindTexture(GL_TEXTURE_2D, 0);
        glGenRenderbuffers(1, &depth_);
        glBindRenderbuffer(GL_RENDERBUFFER, depth_);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
        glGenFramebuffers(1, &fbo_);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            throw std::runtime_error("the viewer's RGBA32F frame target is incomplete");
        }
        check_gl("viewer frame target");
    }

    void bind() const {
        glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
        glViewport(0, 0, width_, height_);
    }

    // Linear RGB, rows top-down.
    ViewerFrame read() const {
        ViewerFrame f;
        f.width = width_;
        f.height = height_;
        std::vector<float> rgba(static_cast<std::size_t>(width_) * height_ * 4);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, rgba.data());
        check_gl("viewer frame read-back");
        f.rgb.resize(static_cast<std::size_t>(width_) * height_ * 3);
        for (int y = 0; y < height_; ++y) {
            const float* src = rgba.data() + static_cast<std::size_t>(height_ - 1 - y) * width_ * 4;
            float* dst = f.rgb.data() + static_cast<std::size_t>(y) * width_ * 3;
            for (int x = 0; x < width_; ++x) {
                for (int c = 0; c < 3; ++c) dst[x * 3 + c] = src[x * 4 + c];
            }
        }
        return f;
    }

private:
    void release() {
        if (fbo_) glDeleteFramebuffers(1, &fbo_);
        if (depth_) glDeleteRenderbuffers(1, &depth_);
        if (color_) glDeleteTextures(1, &color_);
        fbo_ = depth_ = color_ = 0;
        width_ = height_ = 0;
    }

    int width_ = 0, height_ = 0;
    unsigned fbo_ = 0, color_ = 0, depth_ = 0;
};

// A full-window triangle that copies the frame target, encoding linear radiance as sRGB
// (IEC 61966-2-1, as lvst::linear_to_srgb), so that no sRGB-capable window is needed.
class PresentPass {
public:
    PresentPass() {
        static const char* vs =
            "#version 330 core\n"
            "void main() {\n"
            "    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));\n"
            "    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n"
            "}\n";
        static const char* fs =
            "#version 330 core\n"
            "uniform sampler2D frame;\n"
            "out vec4 color;\n"
            "void main() {\n"
            "    vec3 c = clamp(texelFetch(frame, ivec2(gl_FragCoord.xy), 0).rgb, 0.0, 1.0);\n"
            "    vec3 srgb = mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055,\n"
            "                    step(vec3(0.0031308), c));\n"
            "    color = vec4(srgb, 1.0);\n"
            "}\n";
        const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
        program_ = glCreateProgram();
        glAttachShader(program_, v);
        glAttachShader(program_, f);
        glLinkProgram(program_);
        glDeleteShader(v);
        glDeleteShader(f);
        GLint ok = 0;
        glGetProgramiv(program_, GL_LINK_STATUS, &ok);
        if (!ok) throw std::runtime_error("the viewer's present pass does not link");
        glUseProgram(program_);
        glUniform1i(glGetUniformLocation(program_, "frame"), 0);
        glUseProgram(0);
        // A core profile draws nothing without a bound vertex array, even with no attributes.
        glGenVertexArrays(1, &vao_);
        check_gl("viewer present pass");
    }
    PresentPass(const PresentPass&) = delete;
    PresentPass& operator=(const PresentPass&) = delete;
    ~PresentPass() {
        glDeleteVertexArrays(1, &vao_);
        glDeleteProgram(program_);
    }

    void draw(const FrameTarget& target, int window_width, int window_height) const {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glViewport(0, 0, window_width, window_height);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        glDisable(GL_BLEND);
        glUseProgram(program_);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, target.texture());
        glBindVertexArray(vao_);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindVertexArray(0);
        glBindTexture(GL_TEXTURE_2D, 0);
        glUseProgram(0);
    }

private:
    static GLuint compile(GLenum type, const char* source) {
        const GLuint s = glCreateShader(type);
        glShaderSource(s, 1, &source, nullptr);
        glCompileShader(s);
        GLint ok = 0;
        glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[1024] = {};
            glGetShaderInfoLog(s, sizeof log, nullptr, log);
            throw std::runtime_error(std::string("the viewer's present shader: ") + log);
        }
        return s;
    }

    GLuint program_ = 0, vao_ = 0;
};

struct ViewState {
    Renderer* renderer = nullptr;
    const std::vector<ViewerMesh>* meshes = nullptr;
    const ViewerOptions* options = nullptr;
    std::size_t mesh = 0;
    int tile_steps = 0;  // tile scale = options.tile_scale * sqrt(2)^tile_steps
    float cam_theta = 0, cam_phi = 0, cam_distance = 0, light_theta = 0, light_phi = 0;
    bool mesh_stale = true;   // the mesh or its tiling changed: upload before the next draw
    bool state_changed = true;  // the title (and the printed state) must be rewritten
    bool left = false, right = false;
    double last_x = 0, last_y = 0;

    float tile_scale() const {
        return options->tile_scale * std::pow(2.f, 0.5f * static_cast<float>(tile_steps));
    }
    void reset() {
        cam_theta = options->camera_theta;
        cam_phi = options->camera_phi;
        cam_distance = options->camera_distance;
        light_theta = options->light_theta;
        light_phi = options->light_phi;
        if (tile_steps != 0) mesh_stale = true;
        tile_steps = 0;
    }
};

// The uv extent of a mesh: its number of tiles at tile scale 1 (4x2 for the sphere).
glm::vec2 uv_extent(const MeshData& m) {
    if (m.vertices.empty()) return {0.f, 0.f};
    glm::vec2 lo = m.vertices[0].uv, hi = lo;
    for (const Vertex& v : m.vertices) {
        lo = glm::min(lo, v.uv);
        hi = glm::max(hi, v.uv);
    }
    return hi - lo;
}

std::string describe(const ViewState& s, const Material& material) {
    const RendererOptions& o = s.renderer->options();
    std::string text;
    switch (o.mode) {
        case DrawMode::Parallax:
            text += "parallax layers";
            break;
        case DrawMode::Shells:
            text += "shells";
            break;
        case DrawMode::Diffuse:
            text += "plain diffuse";
            break;
    }
    if (o.fins) text += " + fins";
    if (o.mode != DrawMode::Diffuse) text += o.shadows ? ", shadows" : ", no shadows";
    if (o.mode != DrawMode::Diffuse && !o.level_of_detail) text += ", no level of detail";
    text += " | ";
    text += std::to_string(material.layer_count());
    text += material.brdf == BrdfModel::Lafortune ? " Lafortune" : " diffuse";
    text += material.layer_count() == 1 ? " layer" : " layers";
    const ViewerMesh& mesh = (*s.meshes)[s.mesh];
    const glm::vec2 tiles = uv_extent(mesh.mesh) * s.tile_scale();
    text += " | tiles ";
    text += short_number(tiles.x);
    text += "x";
    text += short_number(tiles.y);
    text += " (scale ";
    text += short_number(s.tile_scale());
    text += ") | ";
    text += mesh.name;
    return text;
}

void apply(ViewState& s, ViewerAction action, GLFWwindow* window) {
    RendererOptions o = s.renderer->options();
    bool options_changed = true;
    switch (action) {
        case ViewerAction::Parallax:
            o.mode = DrawMode::Parallax;
            break;
        case ViewerAction::Shells:
            o.mode = DrawMode::Shells;
            break;
        case ViewerAction::Diffuse:
            o.mode = DrawMode::Diffuse;
            break;
        case ViewerAction::ToggleFins:
            o.fins = !o.fins;
            break;
        case ViewerAction::ToggleShadows:
            o.shadows = !o.shadows;
            break;
        case ViewerAction::ToggleLevelOfDetail:
            o.level_of_detail = !o.level_of_detail;
            break;
        default:
            options_changed = false;
            break;
    }
    if (options_changed) {
        s.renderer->set_options(o);
        s.state_changed = true;
        return;
    }
    // Past 1/16 or 64 repeats a tile is a few pixels or a texel covers the mesh: no use.
    const auto scale_step = [&](int step) {
        const int next = s.tile_steps + step;
        const float scale = s.options->tile_scale * std::pow(2.f, 0.5f * float(next));
        if (scale < 1.f / 16.f || scale > 64.f) return;
        s.tile_steps = next;
        s.mesh_stale = s.state_changed = true;
    };
    switch (action) {
        case ViewerAction::MoreTiles:
            scale_step(+1);
            break;
        case ViewerAction::FewerTiles:
            scale_step(-1);
            break;
        case ViewerAction::NextMesh:
            s.mesh = (s.mesh + 1) % s.meshes->size();
            s.mesh_stale = s.state_changed = true;
            break;
        case ViewerAction::OrbitLeft:
            s.cam_phi -= 5.f;
            break;
        case ViewerAction::OrbitRight:
            s.cam_phi += 5.f;
            break;
        case ViewerAction::OrbitUp:
            s.cam_theta = std::clamp(s.cam_theta - 5.f, 1.f, 179.f);
            break;
        case ViewerAction::OrbitDown:
            s.cam_theta = std::clamp(s.cam_theta + 5.f, 1.f, 179.f);
            break;
        case ViewerAction::ZoomIn:
            s.cam_distance = std::clamp(s.cam_distance * 0.9f, 1.1f, 50.f);
            break;
        case ViewerAction::ZoomOut:
            s.cam_distance = std::clamp(s.cam_distance / 0.9f, 1.1f, 50.f);
            break;
        case ViewerAction::LightLeft:
            s.light_phi -= 10.f;
            break;
        case ViewerAction::LightRight:
            s.light_phi += 10.f;
            break;
        case ViewerAction::LightUp:
            s.light_theta = std::clamp(s.light_theta - 5.f, 0.f, 180.f);
            break;
        case ViewerAction::LightDown:
            s.light_theta = std::clamp(s.light_theta + 5.f, 0.f, 180.f);
            break;
        case ViewerAction::Reset:
            s.reset();
            s.state_changed = true;
            break;
        case ViewerAction::Quit:
            glfwSetWindowShouldClose(window, GLFW_TRUE);
            break;
        default:
            break;
    }
}

ViewState& state_of(GLFWwindow* w) { return *static_cast<ViewState*>(glfwGetWindowUserPointer(w)); }

// Printable keys arrive as characters, so that + and - work on any keyboard layout (and on the
// keypad); '=' counts as '+' because '+' is shifted '=' on US layouts, and q as Esc.
void on_char(GLFWwindow* w, unsigned int codepoint) {
    if (codepoint == 0 || codepoint > 127) return;
    const char name[2] = {static_cast<char>(codepoint), '\0'};
    ViewerAction action;
    if (viewer_action_from_name(name, action)) apply(state_of(w), action, w);
}

// Keys without a character: arrows, page up/down, Esc (held arrows repeat).
void on_key(GLFWwindow* w, int key, int, int action, int) {
    if (action == GLFW_RELEASE) return;
    ViewerAction a;
    switch (key) {
        case GLFW_KEY_ESCAPE:
            a = ViewerAction::Quit;
            break;
        case GLFW_KEY_LEFT:
            a = ViewerAction::OrbitLeft;
            break;
        case GLFW_KEY_RIGHT:
            a = ViewerAction::OrbitRight;
            break;
        case GLFW_KEY_UP:
            a = ViewerAction::OrbitUp;
            break;
        case GLFW_KEY_DOWN:
            a = ViewerAction::OrbitDown;
            break;
        case GLFW_KEY_PAGE_UP:
            a = ViewerAction::ZoomIn;
            break;
        case GLFW_KEY_PAGE_DOWN:
            a = ViewerAction::ZoomOut;
            break;
        default:
            return;
    }
    apply(state_of(w), a, w);
}

void on_button(GLFWwindow* w, int button, int action, int) {
    ViewState& s = state_of(w);
    const bool down = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_LEFT) s.left = down;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) s.right = down;
    glfwGetCursorPos(w, &s.last_x, &s.last_y);
}

void on_move(GLFWwindow* w, double x, double y) {
    ViewState& s = state_of(w);
    const float dx = float(x - s.last_x) * 0.4f, dy = float(y - s.last_y) * 0.4f;
    s.last_x = x;
    s.last_y = y;
    if (s.left) {
        s.cam_phi -= dx;
        s.cam_theta = std::clamp(s.cam_theta - dy, 1.f, 179.f);
    } else if (s.right) {
        s.light_phi -= dx;
        s.light_theta = std::clamp(s.light_theta - dy, 0.f, 180.f);
    }
}

void on_scroll(GLFWwindow* w, double, double dy) {
    apply(state_of(w), dy > 0 ? ViewerAction::ZoomIn : ViewerAction::ZoomOut, w);
}

}  // namespace

const std::vector<ViewerKeyBinding>& viewer_key_bindings() {
    static const std::vector<ViewerKeyBinding> bindings{
        {ViewerAction::Parallax, "1", "1", "parallax layers"},
        {ViewerAction::Shells, "2", "2", "shells"},
        {ViewerAction::Diffuse, "3", "3", "plain diffuse texture (the baseline)"},
        {ViewerAction::ToggleFins, "f", "F", "fins on/off"},
        {ViewerAction::ToggleShadows, "s", "S", "shadows from the layers above on/off"},
        {ViewerAction::ToggleLevelOfDetail, "d", "D",
         "level of detail on/off (off: minified layers alias)"},
        {ViewerAction::MoreTiles, "+", "+ or =", "more repeats of the material (x1.41)"},
        {ViewerAction::FewerTiles, "-", "-", "fewer repeats of the material (/1.41)"},
        {ViewerAction::NextMesh, "m", "M", "next mesh"},
        {ViewerAction::OrbitLeft, "left", "arrow left", "orbit the camera left"},
        {ViewerAction::OrbitRight, "right", "arrow right", "orbit the camera right"},
        {ViewerAction::OrbitUp, "up", "arrow up", "orbit the camera up"},
        {ViewerAction::OrbitDown, "down", "arrow down", "orbit the camera down"},
        {ViewerAction::ZoomIn, "pageup", "Page Up", "zoom in"},
        {ViewerAction::ZoomOut, "pagedown", "Page Down", "zoom out"},
        {ViewerAction::LightLeft, "j", "J", "light: turn left (phi - 10)"},
        {ViewerAction::LightRight, "l", "L", "light: turn right (phi + 10)"},
        {ViewerAction::LightUp, "i", "I", "light: higher (theta - 5)"},
        {ViewerAction::LightDown, "k", "K", "light: lower (theta + 5)"},
        {ViewerAction::Reset, "r", "R", "reset camera, light and tiling"},
        {ViewerAction::Quit, "esc", "Esc or Q", "quit"},
    };
    return bindings;
}

bool viewer_action_from_name(std::string_view name, ViewerAction& action) {
    std::string lower(name);
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower == "q") lower = "esc";
    if (lower == "=") lower = "+";
    for (const ViewerKeyBinding& b : viewer_key_bindings()) {
        if (lower == b.name) {
            action = b.action;
            return true;
        }
    }
    return false;
}

std::string viewer_help_text() {
    std::string text = "lvst view: keys\n";
    const auto line = [&text](const std::string& keys, const char* what) {
        text += "  ";
        text += keys;
        text.append(keys.size() < 12 ? 12 - keys.size() : 1, ' ');
        text += what;
        text += '\n';
    };
    for (const ViewerKeyBinding& b : viewer_key_bindings()) line(b.keys, b.what);
    line("left drag", "orbit the camera");
    line("right drag", "move the light");
    line("wheel", "zoom");
    return text;
}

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

ViewerResult run_viewer(const Material& material, const std::vector<ViewerMesh>& meshes,
                        const ViewerOptions& options, bool keep_last_frame) {
    if (meshes.empty()) throw std::invalid_argument("run_viewer: no mesh to show");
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
    // The window only shows the frame target: it needs no depth buffer of its own.
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    GLFWwindow* window =
        glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (!window) {
        throw InputError("cannot open a GL 3.3 core window on " + display_name() + ": " +
                         (g_glfw_error.empty() ? "unknown GLFW error" : g_glfw_error));
    }
    struct Destroy {
        GLFWwindow* w;
        ~Destroy() { glfwDestroyWindow(w); }
    } destroy{window};
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);
    if (!load_gl_functions(reinterpret_cast<GLADloadfunc>(&glfwGetProcAddress))) {
        throw std::runtime_error("cannot load the GL functions of the window's context");
    }
    ViewerResult result;
    // GL objects go before the context does (the scope ends before Destroy runs).
    {
        const GlApi api = GlApi::load(
            [](const char* name) { return reinterpret_cast<GlProc>(glfwGetProcAddress(name)); });
        if (!api.ok()) throw std::runtime_error("the GL context lacks " + api.missing());
        std::optional<Renderer> drawer;
        if (options.planes.empty()) {
            drawer.emplace(api, material, options.renderer);
        } else {
            drawer.emplace(api, material, options.planes, options.renderer);
        }
        Renderer& renderer = *drawer;
        FrameTarget target;
        const PresentPass present;
        ViewState state;
        state.renderer = &renderer;
        state.meshes = &meshes;
        state.options = &options;
        state.reset();
        glfwSetWindowUserPointer(window, &state);
        glfwSetCharCallback(window, on_char);
        glfwSetKeyCallback(window, on_key);
        glfwSetMouseButtonCallback(window, on_button);
        glfwSetCursorPosCallback(window, on_move);
        glfwSetScrollCallback(window, on_scroll);
        glm::vec4 bounds{0.f};
        std::size_t script_next = 0;
        while (!glfwWindowShouldClose(window)) {
            if (result.frames > 0 && script_next < options.script.size()) {
                apply(state, options.script[script_next++], window);
                if (glfwWindowShouldClose(window)) break;
            }
            if (state.mesh_stale) {
                // Scaling the uvs scales the tiling; set_mesh re-derives the object units per
                // texel from them, so shells and fins keep their height in texels.
                MeshData scaled = meshes[state.mesh].mesh;
                const float scale = state.tile_scale();
                for (Vertex& v : scaled.vertices) v.uv *= scale;
                renderer.set_mesh(scaled);
                bounds = bounding_sphere(scaled);
                state.mesh_stale = false;
            }
            if (state.state_changed) {
                result.state = describe(state, material);
                glfwSetWindowTitle(window, (options.title + " | " + result.state).c_str());
                if (options.print_state_changes) {
                    std::fprintf(stderr, "view: %s\n", result.state.c_str());
                }
                state.state_changed = false;
            }
            int w = 0, h = 0;
            glfwGetFramebufferSize(window, &w, &h);
            if (w < 1 || h < 1) {  // minimised: nothing to draw until it comes back
                glfwWaitEvents();
                continue;
            }
            target.resize(w, h);
            target.bind();
            glClearColor(options.background, options.background, options.background, 1.f);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            Light light;
            light.direction = direction_from_degrees(state.light_theta, state.light_phi);
            light.radiance = glm::vec3(options.light_radiance);
            light.ambient = glm::vec3(options.ambient * options.light_radiance);
            const Camera cam = orbit_camera(bounds, state.cam_theta, state.cam_phi,
                                            state.cam_distance, float(w) / float(h));
            if (options.added_lights.empty() && !options.environment) {
                renderer.draw(cam, light);
            } else {
                Lighting lighting;
                lighting.lights = {{LightKind::Directional, light.direction, light.radiance}};
                lighting.lights.insert(lighting.lights.end(), options.added_lights.begin(),
                                       options.added_lights.end());
                if (options.environment)
                    lighting.environment = options.environment;
                else
                    lighting.ambient = light.ambient;
                renderer.draw(cam, lighting);
            }
            present.draw(target, w, h);
            check_gl("lvst view frame");
            glfwSwapBuffers(window);
            ++result.frames;
            glfwPollEvents();
            if (options.max_frames > 0 && result.frames >= options.max_frames) break;
        }
        // The target still holds the last frame drawn (the window's buffer may not, after
        // the swap).
        if (keep_last_frame && result.frames > 0) result.last_frame = target.read();
    }
    return result;
}

}  // namespace lvst::gl
