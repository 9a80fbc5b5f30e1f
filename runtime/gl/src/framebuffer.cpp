#include <lvst/runtime/gl/framebuffer.hpp>

#include <cstring>
#include <stdexcept>

namespace lvst::gl {

Framebuffer::Framebuffer(int width, int height, int samples)
    : width_(width), height_(height), samples_(samples) {
    if (width < 1 || height < 1) throw std::invalid_argument("framebuffer size must be positive");
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glGenRenderbuffers(1, &color_);
    glBindRenderbuffer(GL_RENDERBUFFER, color_);
    if (samples > 0) {
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA32F, width, height);
    } else {
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
    }
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
    glGenRenderbuffers(1, &depth_);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_);
    if (samples > 0) {
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width,
                                         height);
    } else {
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    }
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("framebuffer incomplete");
    }
    if (samples > 0) {
        glGenFramebuffers(1, &resolve_fbo_);
        glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
        glGenRenderbuffers(1, &resolve_color_);
        glBindRenderbuffer(GL_RENDERBUFFER, resolve_color_);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                  resolve_color_);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            throw std::runtime_error("resolve framebuffer incomplete");
        }
    }
    check_gl("Framebuffer");
}

Framebuffer::~Framebuffer() {
    const GLuint fbos[] = {fbo_, resolve_fbo_};
    const GLuint rbs[] = {color_, depth_, resolve_color_};
    glDeleteFramebuffers(2, fbos);
    glDeleteRenderbuffers(3, rbs);
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width_, height_);
}

std::vector<float> Framebuffer::read_rgba(bool top_down) const {
    GLuint source = fbo_;
    if (samples_ > 0) {
        glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
        glBlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                          GL_NEAREST);
        source = resolve_fbo_;
    }
    std::vector<float> px(static_cast<std::size_t>(width_) * height_ * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, source);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, px.data());
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    check_gl("Framebuffer::read_rgba");
    if (top_down) {
        const std::size_t row = static_cast<std::size_t>(width_) * 4;
        std::vector<float> tmp(row);
        for (int y = 0; y < height_ / 2; ++y) {
            float* a = px.data() + row * y;
            float* b = px.data() + row * (height_ - 1 - y);
            std::memcpy(tmp.data(), a, row * sizeof(float));
            std::memcpy(a, b, row * sizeof(float));
            std::memcpy(b, tmp.data(), row * sizeof(float));
        }
    }
    return px;
}

}  // namespace lvst::gl
