// OSMesa lives in this file alone: its header drags in the system <GL/gl.h>, which must not
// meet the glad loader's declarations.
#include <GL/osmesa.h>

#include <lvst/gl_tools/offscreen_context.hpp>

#include <stdexcept>
#include <vector>

namespace lvst::gl {

// Declared in gl_loader.hpp; repeated here so that this file need not include glad next to GL/gl.h.
using LoadFunc = void (*(*)(const char*))();
bool load_gl_functions(LoadFunc get_proc);

struct OffscreenContext::Impl {
    OSMesaContext context = nullptr;
    // The context's own buffer is only a place holder: drawing goes into framebuffer objects.
    static constexpr int kSize = 16;
    std::vector<unsigned char> buffer = std::vector<unsigned char>(kSize * kSize * 4);
};

OffscreenContext::OffscreenContext() : impl_(std::make_unique<Impl>()) {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           4,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           5,
                           0};
    impl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!impl_->context) {
        // Some drivers (softpipe) stop at 3.3 core; the library needs no more.
        const int attribs33[] = {OSMESA_FORMAT,
                                 OSMESA_RGBA,
                                 OSMESA_DEPTH_BITS,
                                 24,
                                 OSMESA_PROFILE,
                                 OSMESA_CORE_PROFILE,
                                 OSMESA_CONTEXT_MAJOR_VERSION,
                                 3,
                                 OSMESA_CONTEXT_MINOR_VERSION,
                                 3,
                                 0};
        impl_->context = OSMesaCreateContextAttribs(attribs33, nullptr);
    }
    if (!impl_->context) throw std::runtime_error("OSMesa: cannot create a GL 3.3+ core context");
    make_current();
    if (!load_gl_functions(reinterpret_cast<LoadFunc>(&OSMesaGetProcAddress))) {
        OSMesaDestroyContext(impl_->context);
        throw std::runtime_error("OSMesa: cannot load the GL functions of the context");
    }
}

OffscreenContext::~OffscreenContext() {
    if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}

void OffscreenContext::make_current() {
    if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, Impl::kSize,
                           Impl::kSize)) {
        throw std::runtime_error("OSMesa: cannot make the context current");
    }
}

GlProcLoader OffscreenContext::proc_loader() {
    return [](const char* name) { return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name)); };
}

GlApi OffscreenContext::gl_api() const { return GlApi::load(proc_loader()); }

}  // namespace lvst::gl
