// Frame time of the three LVST draws against a plain diffuse textured shader on the same mesh,
// at 1280x720 through OSMesa (llvmpipe: the figures measure the software rasteriser, whose
// ratios, not absolute times, carry over). Each frame is cleared, drawn and finished with
// glFinish plus a one-pixel glReadPixels, so no work is skipped or left queued.
//
//   lvst_bench_render [--size 1280x720] [--frames 3] [--rounds 5] [--texels 64] [--layers 4]
//                     [--mesh sphere|plane|cylinder|torus] [--beyond B]
// --beyond B > 0 benches a capture window instead of a tile: layer n holds B h_n / h_1 texels
// beyond the window on every side (what a fit of oblique views gives), so the layer textures
// are larger than the window; default 0, a tileable material.
// The benchmark needs lvst::runtime_gl (LVST_BUILD_GL=ON); without it, it only says so.
#if __has_include(<lvst/runtime/gl/renderer.hpp>)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <lvst/gl_tools/gl_call_counter.hpp>
#include <lvst/gl_tools/gl_loader.hpp>
#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/gl_tools/offscreen_context.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/gl/framebuffer.hpp>
#include <lvst/runtime/gl/renderer.hpp>

// Every C++ allocation of the process is counted, to show what a draw costs beyond the GPU.
namespace {
std::size_t g_allocations = 0;
}
void* operator new(std::size_t size) {
    ++g_allocations;
    if (void* p = std::malloc(size ? size : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace lvst;
using namespace lvst::gl;
using Clock = std::chrono::steady_clock;

namespace {

Material bench_material(int size, int layers, BrdfModel brdf, int beyond) {
    std::vector<float> heights;
    for (int n = 0; n < layers; ++n)
        heights.push_back(3.f * float(layers - 1 - n) / float(std::max(1, layers - 1)));
    std::vector<TexelRect> extents;
    if (beyond > 0) {
        for (int n = 0; n < layers; ++n) {
            const int g = static_cast<int>(std::lround(float(beyond) * heights[n] / heights[0]));
            extents.push_back({-g, -g, size + 2 * g, size + 2 * g});
        }
    }
    Material m = Material::create(size, size, brdf, heights, beyond == 0, extents);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int n = 0; n < layers; ++n) {
        Layer& l = m.layers[n];
        for (std::size_t t = 0; t < l.texel_count(); ++t) {  // every texel the layer holds
            l.plane(Channel::KdR)[t] = 0.1f + 0.5f * u(rng);
            l.plane(Channel::KdG)[t] = 0.1f + 0.5f * u(rng);
            l.plane(Channel::KdB)[t] = 0.1f + 0.5f * u(rng);
            if (n + 1 < layers) l.plane(Channel::A)[t] = u(rng);
            l.plane(Channel::Nx)[t] = 0.3f * (u(rng) - 0.5f);
            l.plane(Channel::Ny)[t] = 0.3f * (u(rng) - 0.5f);
            if (brdf == BrdfModel::Lafortune) {
                l.plane(Channel::KsR)[t] = l.plane(Channel::KsG)[t] = l.plane(Channel::KsB)[t] =
                    0.3f;
                l.plane(Channel::K)[t] = 5.f + 20.f * u(rng);
            }
        }
    }
    return m;
}

double ms_per_frame(Renderer& r, const Camera& cam, const Light& light, const Framebuffer& fb,
                    int frames) {
    float pixel[4];
    const auto frame = [&] {
        glClearColor(0.f, 0.f, 0.f, 1.f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        r.draw(cam, light);
        glFinish();
        glReadPixels(fb.width() / 2, fb.height() / 2, 1, 1, GL_RGBA, GL_FLOAT, pixel);
    };
    frame();  // compiles the program and warms the caches
    const auto t0 = Clock::now();
    for (int i = 0; i < frames; ++i) frame();
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / frames;
}

}  // namespace

int main(int argc, char** argv) {
    int width = 1280, height = 720, frames = 3, rounds = 5, texels = 64, layers = 4, beyond = 0;
    std::string mesh_name = "sphere";
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--size") {
            if (std::sscanf(argv[i + 1], "%dx%d", &width, &height) != 2) return 2;
        } else if (a == "--frames") {
            frames = std::atoi(argv[i + 1]);
        } else if (a == "--rounds") {
            rounds = std::atoi(argv[i + 1]);
        } else if (a == "--texels") {
            texels = std::atoi(argv[i + 1]);
        } else if (a == "--layers") {
            layers = std::atoi(argv[i + 1]);
        } else if (a == "--beyond") {
            beyond = std::atoi(argv[i + 1]);
        } else if (a == "--mesh") {
            mesh_name = argv[i + 1];
        } else {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (width < 1 || height < 1 || frames < 1 || rounds < 1 || texels < 2 || layers < 1 ||
        layers > kMaxShaderLayers || beyond < 0) {
        std::fprintf(stderr, "bad options\n");
        return 2;
    }
    OffscreenContext context;
    const MeshData mesh = make_named_mesh(mesh_name);
    // Through the counting loader: the per-draw line below reports what the renderer creates.
    const GlApi gl = GlApi::load(counting_loader(OffscreenContext::proc_loader()));
    Framebuffer fb(gl, width, height);
    fb.bind();
    // The mesh fills most of the frame; light from the upper right.
    const Camera cam =
        orbit_camera(bounding_sphere(mesh), 65.f, -90.f, 2.6f, float(width) / float(height));
    Light light;
    light.direction = direction_from_degrees(45.f, 30.f);
    const char* threads = std::getenv("LP_NUM_THREADS");
    const std::string kind = beyond == 0 ? std::string("tileable")
                                         : "capture window, layers up to " +
                                               std::to_string(beyond) + " texels beyond it";
    std::printf(
        "bench_render: %dx%d, %s, median of %d rounds of %d frames, %dx%d texels, %d layers, "
        "%s\n",
        width, height, mesh_name.c_str(), rounds, frames, texels, texels, layers, kind.c_str());
    std::printf("GL: %s, LP_NUM_THREADS=%s\n", gl_description().c_str(),
                threads ? threads : "(default)");
    std::printf("%-10s %-20s %10s %8s\n", "brdf", "draw", "ms/frame", "ratio");
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const Material m = bench_material(texels, layers, brdf, beyond);
        RendererOptions ro;
        ro.format = TextureFormat::Half;
        Renderer r(gl, m, ro);
        r.set_mesh(mesh);
        struct Case {
            const char* name;
            DrawMode mode;
            bool fins;
            bool shadows;
        };
        const Case cases[] = {{"plain diffuse", DrawMode::Diffuse, false, true},
                              {"parallax", DrawMode::Parallax, false, true},
                              {"parallax, no shadow", DrawMode::Parallax, false, false},
                              {"shells", DrawMode::Shells, false, true},
                              {"parallax + fins", DrawMode::Parallax, true, true}};
        constexpr int kCases = sizeof(cases) / sizeof(cases[0]);
        // On a shared machine the load drifts: every measurement of a draw is paired with a
        // measurement of the baseline right before it, and the figures are the medians over
        // the rounds of the times and of the per-pair ratios.
        const auto set = [&](const Case& c) {
            ro.mode = c.mode;
            ro.fins = c.fins;
            ro.shadows = c.shadows;
            r.set_options(ro);
        };
        std::vector<std::vector<double>> ms(kCases), ratio(kCases);
        for (int round = 0; round < rounds; ++round) {
            for (int c = 1; c < kCases; ++c) {
                set(cases[0]);
                const double base = ms_per_frame(r, cam, light, fb, frames);
                set(cases[c]);
                const double t = ms_per_frame(r, cam, light, fb, frames);
                ms[0].push_back(base);
                ms[c].push_back(t);
                ratio[c].push_back(t / base);
            }
        }
        const auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        for (int c = 0; c < kCases; ++c) {
            std::printf("%-10s %-20s %10.2f %8.2f\n", std::string(brdf_model_name(brdf)).c_str(),
                        cases[c].name, median(ms[c]), c == 0 ? 1.0 : median(ratio[c]));
        }
        // Steady state of the last case: draws with nothing changed but the frame.
        reset_gl_call_counts();
        const std::size_t before = g_allocations;
        constexpr int kCounted = 10;
        for (int i = 0; i < kCounted; ++i) r.draw(cam, light);
        const GlCallCounts counts = gl_call_counts();
        std::printf("%-10s per draw: %.1f C++ allocations, %.1f GL objects created, %.1f storage "
                    "(re)specified, %.1f block updates\n",
                    std::string(brdf_model_name(brdf)).c_str(),
                    double(g_allocations - before) / kCounted,
                    double(counts.creations) / kCounted, double(counts.storage) / kCounted,
                    double(counts.updates) / kCounted);
    }
    return 0;
}

#else  // no lvst::runtime_gl

#include <cstdio>

int main() {
    std::printf("bench_render: built without the GL runtime (LVST_BUILD_GL=OFF)\n");
    return 0;
}

#endif
