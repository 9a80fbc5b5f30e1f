#pragma once
// An offscreen render target: RGBA32F colour (alpha = transmittance of what was drawn, see
// renderer.hpp) and a 24-bit depth buffer, optionally multisampled (resolved on read). Needs a
// current GL context; works under OSMesa and in a window alike.
#include <vector>

#include <lvst/runtime/gl/gl_api.hpp>

namespace lvst::gl {

class Framebuffer {
public:
    // samples = 0: single-sampled; otherwise the MSAA sample count (e.g. 4).
    Framebuffer(const GlApi& gl, int width, int height, int samples = 0);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;

    int width() const { return width_; }
    int height() const { return height_; }
    // Binds it as the draw framebuffer and sets the viewport.
    void bind() const;
    // width*height RGBA floats; rows bottom-up (GL order) unless top_down.
    std::vector<float> read_rgba(bool top_down) const;

private:
    GlApi api_;
    const GlFunctionTable* gl_ = nullptr;
    int width_, height_, samples_;
    unsigned fbo_ = 0, color_ = 0, depth_ = 0;
    unsigned resolve_fbo_ = 0, resolve_color_ = 0;
};

}  // namespace lvst::gl
