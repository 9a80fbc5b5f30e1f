// An engine's GPU side: the application owns the context and its GL loader (glad here; its
// globals live in this program), and lvst::gl_renderer resolves the functions it calls
// through the same loader function into a private table, so nothing clashes. The material
// arrives as bytes; the draw goes into the application's own framebuffer and is checked
// against the runtime's CPU model.
//   consumer_gl M.lvstpack
#include <glad/gl.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <vector>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/gl/camera.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/renderer.hpp>
#include <lvst/runtime/material_pack.hpp>

#include "osmesa_context.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: consumer_gl M.lvstpack\n");
        return 2;
    }
    std::ifstream in(argv[1], std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    lvst::Material material;
    if (lvst::unpack_material(bytes, material) != lvst::PackStatus::Ok) {
        std::fprintf(stderr, "consumer_gl: %s: not a valid packed material\n", argv[1]);
        return 1;
    }

    // 1. The application's context and its own loader.
    if (!create_osmesa_context() ||
        !gladLoadGL(reinterpret_cast<GLADloadfunc>(&osmesa_proc_address))) {
        std::fprintf(stderr, "consumer_gl: no GL 3.3 core context\n");
        return 1;
    }
    // 2. lvst's functions, through the same loader function.
    const lvst::gl::GlApi api = lvst::gl::GlApi::load(&osmesa_proc_address);
    if (!api.ok()) {
        std::fprintf(stderr, "consumer_gl: the context lacks %s\n", api.missing().c_str());
        return 1;
    }

    double within = 0.0;
    {  // Every lvst GL object is released here, while the context is still current.
        // 3. The application's render target: RGBA32F colour, depth.
        const int w = material.width, h = material.height;
        GLuint fbo = 0, rb[2] = {0, 0};
        glGenFramebuffers(1, &fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glGenRenderbuffers(2, rb);
        glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
        glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return 1;

        // 4. The renderer on a flat quad, seen through the shear-warp camera, so that pixel (x, y)
        //    is the ray the CPU model's rectified image has at (x, y). The CPU model measures
        //    heights from the capture's reference plane: the quad is put there.
        lvst::gl::RendererOptions options;
        options.surface_height = 0.f;
        lvst::gl::Renderer renderer(api, material, options);
        renderer.set_mesh(lvst::gl::make_plane());
        const lvst::DirectionPair dirs{lvst::direction_from_degrees(40.f, 20.f),
                                       lvst::direction_from_degrees(35.f, 200.f)};
        lvst::gl::Light light;
        light.direction = dirs.wi;
        std::vector<float> gpu(static_cast<std::size_t>(w) * h * 4);
        for (int frame = 0; frame < 3; ++frame) {  // draws reuse every GL object
            glBindFramebuffer(GL_FRAMEBUFFER, fbo);
            glViewport(0, 0, w, h);
            glClearColor(0.f, 0.f, 0.f, 1.f);
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            renderer.draw(lvst::gl::rectified_camera(dirs.wo), light);
            glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, gpu.data());
        }

        // 5. Against the CPU model: 8-bit sRGB within 2 codes on 99% of the pixels.
        const lvst::RgbImage cpu = lvst::render_rectified(material, dirs, {});
        std::size_t good = 0;
        int worst = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float* g = gpu.data() + (static_cast<std::size_t>(y) * w + x) * 4;
                int e = 0;
                for (int c = 0; c < 3; ++c)
                    e = std::max(e, std::abs(int(lvst::linear_to_srgb8(g[c])) -
                                             int(lvst::linear_to_srgb8(cpu.pixel(x, y)[c]))));
                good += e <= 2;
                worst = std::max(worst, e);
            }
        within = double(good) / double(w * h);
        std::printf(
            "consumer_gl: %d x %d, %d layers: %.2f%% of pixels within 2/255 of the CPU model "
            "(worst %d)\n",
            w, h, material.layer_count(), 100.0 * within, worst);
        glDeleteRenderbuffers(2, rb);
        glDeleteFramebuffers(1, &fbo);
    }
    destroy_osmesa_context();
    return within >= 0.99 ? 0 : 1;
}
