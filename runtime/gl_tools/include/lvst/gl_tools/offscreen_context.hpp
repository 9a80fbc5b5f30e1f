#pragma once
// A headless OpenGL 4.5 core context through OSMesa (llvmpipe), current on the creating thread
// with the project's glad loader filled in (gl_loader.hpp), and its functions as a GlApi. Render
// into a Framebuffer: the context's own buffer is tiny.
#include <memory>

#include <lvst/runtime/gl/gl_api.hpp>

namespace lvst::gl {

class OffscreenContext {
public:
    // Throws std::runtime_error when OSMesa cannot create a 3.3+ core context.
    OffscreenContext();
    ~OffscreenContext();
    OffscreenContext(const OffscreenContext&) = delete;
    OffscreenContext& operator=(const OffscreenContext&) = delete;

    void make_current();
    // OSMesaGetProcAddress, as a loader (to wrap, e.g. with counting_loader()).
    static GlProcLoader proc_loader();
    // The context's functions for lvst::gl_renderer: GlApi::load(proc_loader()).
    GlApi gl_api() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace lvst::gl
