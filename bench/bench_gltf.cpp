// The glTF asset per compression: for one material (`--material`: an `.lvst` folder or packed
// file, such as a `lvst synth` tile; else a procedural one generated here, so that the figures
// reproduce on any machine without a fit), each `--compress` mode is exported (export_material_ktx2
// and material_gltf, as `lvst export --format gltf` does), written to a temporary folder and loaded
// back (load_material_gltf: the files read, checked and decoded); printed per mode: the bytes
// the GPU holds of the KTX2 arrays (every level) against the runtime's RGBA16F layer array, the
// export and load times, and the error of the loaded material's GL draws (OSMesa, RGBA16F
// layers) against the draws of the material itself. Then the same asset drawn from its KTX2
// arrays as stored (LVST_PLANES, `lvst render --planes`): its error against the material's
// draws, and its frame time as a ratio to the RGBA16F draw of the decoded material, measured
// in pairs (median of --repeat rounds of 4 frames each; llvmpipe decodes the blocks in
// software, a GPU in its samplers).
//
//   lvst_bench_gltf [--material M.lvst | --size 256 --layers 8]
//                   [--modes none,unorm8,bc,astc4x4,astc6x6,astc8x8] [--repeat 3] [--dir DIR]
//                   [--keep]
// (--modes may include auto, which encodes up to five candidates per kind: the slowest.)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <lvst/asset/material_gltf.hpp>
#include <lvst/asset/material_gltf_reader.hpp>
#include <lvst/asset/material_ktx2.hpp>
#include <lvst/gl_tools/gl_loader.hpp>
#include <lvst/gl_tools/offscreen_context.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/packed_file.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/gl/camera.hpp>
#include <lvst/runtime/gl/framebuffer.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/renderer.hpp>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace lvst;

namespace {

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Args {
    int size = 256, layers = 8, repeat = 3;
    std::vector<std::string> modes = {"none", "unorm8", "bc", "astc4x4", "astc6x6", "astc8x8"};
    fs::path dir, material;
    bool keep = false;
};

[[noreturn]] void usage(const std::string& problem) {
    std::fprintf(stderr,
                 "lvst_bench_gltf: %s\nusage: lvst_bench_gltf [--material M.lvst | --size N "
                 "--layers L] [--modes a,b,...] [--repeat R] [--dir DIR] [--keep]\n",
                 problem.c_str());
    std::exit(2);
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) usage(s + " needs a value");
            return argv[++i];
        };
        if (s == "--size")
            a.size = std::atoi(next().c_str());
        else if (s == "--layers")
            a.layers = std::atoi(next().c_str());
        else if (s == "--repeat")
            a.repeat = std::atoi(next().c_str());
        else if (s == "--dir")
            a.dir = next();
        else if (s == "--material")
            a.material = next();
        else if (s == "--keep")
            a.keep = true;
        else if (s == "--modes") {
            a.modes.clear();
            std::stringstream list(next());
            for (std::string m; std::getline(list, m, ',');) a.modes.push_back(m);
        } else
            usage("unknown option " + s);
    }
    if (a.size < 8 || a.size > 4096) usage("--size must lie in [8, 4096]");
    if (a.layers < 2 || a.layers > 16) usage("--layers must lie in [2, 16]");
    if (a.repeat < 1) usage("--repeat must be at least 1");
    for (const std::string& m : a.modes)
        if (!asset::compression_from_name(m)) usage("unknown mode " + m);
    return a;
}

// A tileable stack of `layers` layers whose planes are sums of sinusoids with whole periods
// over the tile (smooth over a few texels, as fitted and synthesized planes mostly are) plus a
// per-texel grain of 0.03 (the texel-to-texel variation of a fibre material), rounded to half
// floats as `.lvst` files store them.
Material make_material(int size, int layers) {
    std::vector<float> heights;
    for (int l = 0; l < layers; ++l) heights.push_back(float(layers - 1 - l));
    Material m = Material::create(size, size, BrdfModel::Diffuse, heights, true);
    constexpr float k2pi = 2.f * std::numbers::pi_v<float>;
    for (int l = 0; l < layers; ++l) {
        Layer& layer = m.layers[std::size_t(l)];
        const float p = float(l);
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const std::size_t t = std::size_t(y) * std::size_t(size) + std::size_t(x);
                const float u = float(x) / float(size), v = float(y) / float(size);
                const float s1 = std::sin(k2pi * (3.f * u + 2.f * v) + p);
                const float s2 = std::sin(k2pi * (5.f * u - 4.f * v) + 2.f * p);
                const float s3 = std::sin(k2pi * (17.f * u + 11.f * v) + 0.5f * p);
                const std::uint32_t h = (std::uint32_t(x) * 73856093u) ^
                                        (std::uint32_t(y) * 19349663u) ^
                                        (std::uint32_t(l) * 83492791u);
                const float grain = 0.03f * (float(h % 1024u) / 1023.f - 0.5f);
                layer.plane(Channel::KdR)[t] = 0.4f + 0.2f * s1 + 0.05f * s3 + grain;
                layer.plane(Channel::KdG)[t] = 0.35f + 0.15f * s2 + grain;
                layer.plane(Channel::KdB)[t] = 0.25f + 0.1f * s1 * s2 + grain;
                if (l + 1 < layers)
                    layer.plane(Channel::A)[t] =
                        std::clamp(0.6f + 0.3f * s2 + 0.08f * s3 + grain, 0.f, 1.f);
                layer.plane(Channel::Ld)[t] = 0.05f + 0.04f * s1 + 0.01f * s3;
                layer.plane(Channel::Nx)[t] = 0.25f * s1 + 0.1f * s3 + grain;
                layer.plane(Channel::Ny)[t] = 0.25f * s2 - 0.05f * s3;
            }
    }
    quantize_to_half(m);
    return m;
}

void write_file(const fs::path& f, const void* data, std::size_t n) {
    std::ofstream out(f, std::ios::binary);
    out.write(static_cast<const char*>(data), std::streamsize(n));
    if (!out) {
        std::fprintf(stderr, "lvst_bench_gltf: cannot write %s\n", f.c_str());
        std::exit(1);
    }
}

// Overhead, and two oblique light and view pairs (parallax and shadows read the planes).
const DirectionPair kViews[] = {
    DirectionPair::from_degrees(0.f, 0.f, 0.f, 0.f),
    DirectionPair::from_degrees(40.f, 30.f, 35.f, 200.f),
    DirectionPair::from_degrees(55.f, 250.f, 50.f, 90.f),
};

// A renderer of `m` with RGBA16F layers, or from `planes` as stored, on a flat quad.
std::unique_ptr<gl::Renderer> renderer(const gl::GlApi& api, const Material& m,
                                       std::vector<gl::PlaneArray> planes = {}) {
    gl::RendererOptions ro;
    ro.format = gl::TextureFormat::Half;
    ro.surface_height = 0.f;
    auto r = planes.empty() ? std::make_unique<gl::Renderer>(api, m, ro)
                            : std::make_unique<gl::Renderer>(api, m, std::move(planes), ro);
    r->set_mesh(gl::make_plane());
    return r;
}

// The draws of kViews, `px` pixels a side, as 8-bit sRGB (`codes` null: drawn and finished,
// not read back).
void draw_views(gl::Renderer& r, gl::Framebuffer& fb, std::vector<int>* codes) {
    for (const DirectionPair& d : kViews) {
        fb.bind();
        glClearColor(0.f, 0.f, 0.f, 1.f);
        glClearDepth(1.0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        gl::Light light;
        light.direction = d.wi;
        r.draw(gl::rectified_camera(d.wo), light);
        if (!codes) {
            glFinish();
            continue;
        }
        const std::vector<float> rgba = fb.read_rgba(false);
        for (std::size_t i = 0; i < rgba.size(); ++i)
            if (i % 4 != 3) codes->push_back(linear_to_srgb8(rgba[i]));
    }
}

std::vector<int> draw(const gl::GlApi& api, gl::Renderer& r, int px) {
    gl::Framebuffer fb(api, px, px);
    std::vector<int> codes;
    draw_views(r, fb, &codes);
    return codes;
}

std::vector<int> draw(const gl::GlApi& api, const Material& m, int px) {
    return draw(api, *renderer(api, m), px);
}

// Milliseconds per frame of kViews' draws, 4 frames.
double frame_ms(const gl::GlApi& api, gl::Renderer& r, int px) {
    gl::Framebuffer fb(api, px, px);
    draw_views(r, fb, nullptr);  // programs compiled, textures resident
    const auto t0 = Clock::now();
    for (int f = 0; f < 4; ++f) draw_views(r, fb, nullptr);
    return 1000.0 * seconds_since(t0) / 4.0;
}

double psnr_of(const std::vector<int>& codes, const std::vector<int>& reference, int& worst) {
    double sum = 0;
    worst = 0;
    for (std::size_t i = 0; i < codes.size(); ++i) {
        const int e = std::abs(codes[i] - reference[i]);
        sum += double(e) * double(e);
        worst = std::max(worst, e);
    }
    return sum > 0 ? 10.0 * std::log10(255.0 * 255.0 / (sum / double(codes.size())))
                   : std::numeric_limits<double>::infinity();
}

std::string psnr_text(double psnr) {
    char text[32] = "identical";
    if (!std::isinf(psnr)) std::snprintf(text, sizeof text, "%.1f dB", psnr);
    return text;
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);
    const fs::path dir = a.dir.empty() ? fs::temp_directory_path() /
                                             ("lvst-bench-gltf-" + std::to_string(::getpid()))
                                       : a.dir;
    fs::create_directories(dir);

    auto t0 = Clock::now();
    Material m;
    if (a.material.empty()) {
        m = make_material(a.size, a.layers);
        std::printf("material: %dx%d, %d layers, diffuse, tileable (procedural, %.1f s)\n", a.size,
                    a.size, a.layers, seconds_since(t0));
    } else {
        try {
            m = fs::is_directory(a.material) ? read_material(a.material)
                                             : read_packed_material(a.material);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "lvst_bench_gltf: %s\n", e.what());
            return 1;
        }
        std::printf("material: %s, %dx%d, %d layers, %s, %s (read in %.1f s)\n", a.material.c_str(),
                    m.width, m.height, m.layer_count(),
                    std::string(brdf_model_name(m.brdf)).c_str(),
                    m.tileable ? "tileable" : "a capture window", seconds_since(t0));
    }
    gl::OffscreenContext context;
    context.make_current();
    const gl::GlApi api = context.gl_api();
    // One pixel per texel up to 512: the draws read every texel without minification.
    const int px = std::min(std::max(m.width, m.height), 512);
    const std::vector<int> reference = draw(api, m, px);

    std::printf(
        "\n| mode | formats (colour, attenuation, normal, radiance) | on GPU, every level "
        "| of RGBA16F | export | load | PSNR | max |\n|---|---|---|---|---|---|---|---|\n");
    std::size_t runtime_bytes = 0;
    struct PlanesRow {
        std::string mode;
        std::size_t bytes;
        double psnr;
        int worst;
        double ratio;
    };
    std::vector<PlanesRow> planes_rows;
    for (const std::string& name : a.modes) {
        const asset::Compression c = *asset::compression_from_name(name);
        t0 = Clock::now();
        const asset::MaterialKtx2 ktx = asset::export_material_ktx2(m, c);
        const std::string json = asset::material_gltf(m, ktx, "baseline.png");
        const double export_s = seconds_since(t0);
        runtime_bytes = ktx.runtime_half_bytes;
        const fs::path folder = dir / name;
        fs::create_directories(folder);
        for (std::size_t i = 0; i < ktx.files.size(); ++i)
            write_file(folder / ktx.names[i], ktx.files[i].data(), ktx.files[i].size());
        write_file(folder / "material.gltf", json.data(), json.size());

        // Best of --repeat: the files are in the page cache after the first.
        double load_s = std::numeric_limits<double>::infinity();
        Material loaded;
        for (int r = 0; r < a.repeat; ++r) {
            t0 = Clock::now();
            loaded = asset::load_material_gltf(folder / "material.gltf");
            load_s = std::min(load_s, seconds_since(t0));
        }
        auto decoded_draw = renderer(api, loaded);
        int worst = 0;
        const double psnr = psnr_of(draw(api, *decoded_draw, px), reference, worst);
        // The same files drawn as stored; frame times in pairs with the decoded draw.
        std::vector<gl::PlaneArray> planes;
        asset::load_material_gltf(folder / "material.gltf", nullptr, &planes);
        auto planes_draw = renderer(api, loaded, std::move(planes));
        PlanesRow row{name, planes_draw->layer_bytes(), 0, 0, 0};
        row.psnr = psnr_of(draw(api, *planes_draw, px), reference, row.worst);
        std::vector<double> ratios;
        for (int r = 0; r < a.repeat; ++r) {
            const double base = frame_ms(api, *decoded_draw, px);
            ratios.push_back(frame_ms(api, *planes_draw, px) / base);
        }
        std::sort(ratios.begin(), ratios.end());
        row.ratio = ratios[ratios.size() / 2];
        planes_rows.push_back(row);
        std::size_t gpu = 0;
        std::string formats;
        for (const asset::KindExport& k : ktx.kinds) {
            gpu += k.level_bytes;
            formats +=
                (formats.empty() ? "" : ", ") + std::string(asset::format_info(k.format).name);
        }
        std::printf("| %s | %s | %.2f MiB | %.3fx | %.1f s | %.2f s | %s | %d |\n", name.c_str(),
                    formats.c_str(), double(gpu) / (1024.0 * 1024.0),
                    double(gpu) / double(ktx.runtime_half_bytes), export_s, load_s,
                    psnr_text(psnr).c_str(), worst);
        std::fflush(stdout);
    }
    std::printf(
        "\nRGBA16F layer array of the runtime, every level: %.2f MiB; draws: %dx%d, %zu "
        "light and view pairs, 8-bit sRGB against the material's own\n",
        double(runtime_bytes) / (1024.0 * 1024.0), px, px, std::size(kViews));
    std::printf(
        "\nThe same assets drawn from their KTX2 arrays as stored (LVST_PLANES):\n\n"
        "| mode | layers on GPU | of RGBA16F | PSNR | max | frame time / RGBA16F draw |\n"
        "|---|---|---|---|---|---|\n");
    for (const PlanesRow& r : planes_rows)
        std::printf("| %s | %.2f MiB | %.3fx | %s | %d | %.2fx |\n", r.mode.c_str(),
                    double(r.bytes) / (1024.0 * 1024.0), double(r.bytes) / double(runtime_bytes),
                    psnr_text(r.psnr).c_str(), r.worst, r.ratio);
    if (!a.keep) fs::remove_all(dir);
    return 0;
}
