// Integration sample for lvst::runtime_gl: draws a material on meshes headlessly with each of
// the three LVST draws and the plain baseline, and writes PNGs. Without a material argument it
// builds a procedural one (grass-like tufts over soil: four layers whose holes let the lower
// layers show, so parallax, shadows and fins are all visible).
//
//   lvst_sample_headless_render [M.lvst] [--out DIR] [--write-material OUT.lvst] [--size 384]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <lvst/gl_tools/gl_loader.hpp>
#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/gl_tools/offscreen_context.hpp>
#include <lvst/io/image_file.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/output_policy.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/gl/framebuffer.hpp>
#include <lvst/runtime/gl/renderer.hpp>

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::gl;

namespace {

// Tufts: random centres on a torus (so the tile wraps); each layer keeps the texels within a
// radius of a centre that shrinks with height, tilts their normals away from the centre and
// makes everything else transparent.
Material tufts_material(int size) {
    const std::vector<float> heights{4.5f, 3.f, 1.5f, 0.f};
    Material m = Material::create(size, size, BrdfModel::Lafortune, heights, true);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::vector<glm::vec3> tufts;  // x, y, radius
    for (int i = 0; i < size * size / 40; ++i) {
        tufts.push_back({u(rng) * size, u(rng) * size, 1.6f + 1.6f * u(rng)});
    }
    for (int n = 0; n < m.layer_count(); ++n) {
        Layer& l = m.layers[n];
        const bool bottom = n + 1 == m.layer_count();
        const float shrink = 1.f - 0.22f * float(m.layer_count() - 1 - n);
        for (int y = 0; y < size; ++y) {
            for (int x = 0; x < size; ++x) {
                // A tileable material holds only its window, so the loop covers every texel.
                const std::size_t t = l.extent.index(x, y);
                float best = 1e9f;
                glm::vec2 away{0.f};
                for (const glm::vec3& c : tufts) {
                    glm::vec2 d{float(x) - c.x, float(y) - c.y};
                    d -= float(size) * glm::round(d / float(size));  // wrap
                    const float r = std::sqrt(d.x * d.x + d.y * d.y) / (c.z * shrink);
                    if (r < best) {
                        best = r;
                        away = r > 0.f ? d / (r * c.z * shrink) : glm::vec2{0.f};
                    }
                }
                if (bottom) {
                    const float grain = 0.8f + 0.4f * u(rng);
                    l.plane(Channel::KdR)[t] = 0.20f * grain;
                    l.plane(Channel::KdG)[t] = 0.12f * grain;
                    l.plane(Channel::KdB)[t] = 0.06f * grain;
                    l.plane(Channel::KsR)[t] = l.plane(Channel::KsG)[t] = l.plane(Channel::KsB)[t] =
                        0.02f;
                    l.plane(Channel::Ld)[t] = 0.02f;
                    continue;
                }
                const float inside = std::clamp(1.3f - best, 0.f, 1.f);     // soft edge
                const float depth = float(n) / float(m.layer_count() - 1);  // 0 top .. 1
                // The model adds every layer's reflection whatever its transmittance, so the
                // empty parts of a layer must reflect nothing: albedos scale with opacity.
                const float opacity = 0.92f * inside;
                l.plane(Channel::A)[t] = 1.f - opacity;
                l.plane(Channel::KdR)[t] = opacity * (0.10f + 0.10f * depth + 0.05f * u(rng));
                l.plane(Channel::KdG)[t] = opacity * (0.32f - 0.10f * depth + 0.06f * u(rng));
                l.plane(Channel::KdB)[t] = opacity * 0.05f;
                l.plane(Channel::KsR)[t] = l.plane(Channel::KsG)[t] = l.plane(Channel::KsB)[t] =
                    0.12f * opacity;
                l.plane(Channel::K)[t] = 12.f;
                l.plane(Channel::Ld)[t] = 0.03f * (1.f - depth);
                l.plane(Channel::Nx)[t] = 0.6f * away.x * inside;
                l.plane(Channel::Ny)[t] = 0.6f * away.y * inside;
            }
        }
    }
    quantize_to_half(m);
    validate(m, "tufts material");
    return m;
}

void write_png(const fs::path& file, const std::vector<float>& rgba, int w, int h) {
    RgbImage image(w, h);
    for (std::size_t i = 0; i < image.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c) image.rgb[i * 3 + c] = rgba[i * 4 + c];
    write_image(file, image);
    std::printf("wrote %s\n", file.string().c_str());
}

}  // namespace

int main(int argc, char** argv) try {
    fs::path material_path, out_dir = ".", write_to;
    int size = 384;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--out" && i + 1 < argc) {
            out_dir = argv[++i];
        } else if (a == "--write-material" && i + 1 < argc) {
            write_to = argv[++i];
        } else if (a == "--size" && i + 1 < argc) {
            size = std::stoi(argv[++i]);
        } else {
            material_path = a;
        }
    }
    // The toolkit's output rule (lvst/io/output_policy.hpp), before any work: the material
    // written may not replace or lie inside the one read, nor replace a folder that is not one.
    if (!write_to.empty())
        lvst::io::check_output(write_to, lvst::io::OutputKind::MaterialFolder,
                               {{material_path, "material"}});
    const Material material =
        material_path.empty() ? tufts_material(64) : read_material(material_path);
    if (!write_to.empty()) write_material(material, write_to);
    // The folder of the renders: made when missing, inside a parent that must exist.
    if (std::error_code ec; !fs::is_directory(out_dir, ec)) {
        fs::create_directory(out_dir, ec);
        if (ec) throw lvst::InputError(out_dir, "cannot be made: " + ec.message());
    }

    // 1. A GL context (here OSMesa; in a window: glfwMakeContextCurrent + load_gl_functions).
    OffscreenContext context;
    // 2. One Renderer per material: uploads the texture arrays and resamples the fins.
    const GlApi gl = context.gl_api();
    Renderer renderer(gl, material);
    Light light;
    light.direction = direction_from_degrees(50.f, 20.f);
    light.radiance = glm::vec3(1.6f);
    light.ambient = glm::vec3(0.3f * 1.6f);  // a fill from above: no black side
    Framebuffer fb(gl, size, size, 4);

    struct Shot {
        const char* file;
        const char* mesh;
        DrawMode mode;
        bool fins;
        float theta, phi, distance;
    };
    const Shot shots[] = {
        {"sphere_diffuse.png", "sphere", DrawMode::Diffuse, false, 70.f, -90.f, 3.f},
        {"sphere_parallax.png", "sphere", DrawMode::Parallax, false, 70.f, -90.f, 3.f},
        {"sphere_shells.png", "sphere", DrawMode::Shells, false, 70.f, -90.f, 3.f},
        {"sphere_parallax_fins.png", "sphere", DrawMode::Parallax, true, 70.f, -90.f, 3.f},
        {"plane_grazing_diffuse.png", "plane", DrawMode::Diffuse, false, 70.f, -90.f, 0.f},
        {"plane_grazing_parallax.png", "plane", DrawMode::Parallax, false, 70.f, -90.f, 0.f},
        {"torus_parallax_fins.png", "torus", DrawMode::Parallax, true, 55.f, -70.f, 2.6f},
    };
    // Each render is an output under the toolkit's rule, checked before the first is drawn.
    for (const Shot& s : shots)
        lvst::io::check_output(out_dir / s.file, lvst::io::OutputKind::Image,
                               {{material_path, "material"}, {write_to, "written material"}});
    std::string current_mesh;
    MeshData mesh;
    for (const Shot& s : shots) {
        if (current_mesh != s.mesh) {
            current_mesh = s.mesh;
            // 3. Geometry: tangent frames come with the mesh; shells reuse it, fins are built.
            mesh = make_named_mesh(
                s.mesh, std::string(s.mesh) == "plane" ? glm::vec2{3.f, 3.f} : glm::vec2{0.f, 0.f});
            renderer.set_mesh(mesh);
        }
        RendererOptions o = renderer.options();
        o.mode = s.mode;
        o.fins = s.fins;
        renderer.set_options(o);
        // 4. Per frame: bind the target, clear (alpha 1), draw.
        fb.bind();
        glClearColor(0.03f, 0.03f, 0.035f, 1.f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        // The plane is seen from close above one edge so that the grazing far side fills the
        // frame; the other shots frame the whole mesh.
        const Camera cam =
            current_mesh == "plane"
                ? perspective_camera({0.f, -1.25f, 0.55f}, {0.f, 0.1f, 0.f}, {0.f, 0.f, 1.f}, 60.f,
                                     1.f, 0.05f, 10.f)
                : orbit_camera(bounding_sphere(mesh), s.theta, s.phi, s.distance, 1.f);
        renderer.draw(cam, light);
        write_png(out_dir / s.file, fb.read_rgba(true), size, size);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "lvst_sample_headless_render: error: %s\n", e.what());
    return 1;
}
