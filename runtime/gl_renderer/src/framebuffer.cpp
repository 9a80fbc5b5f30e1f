#include <lvst/runtime/gl/framebuffer.hpp>

#include <cstring>
#include <stdexcept>
#include <string>

#include "gl_function_table.hpp"

namespace lvst::gl {

Framebuffer::Framebuffer(const GlApi& gl, int width, int height, int samples)
    : api_(gl), width_(width), height_(height), samples_(samples) {
    if (!gl.ok()) throw std::invalid_argument("Framebuffer: the GlApi is not loaded");
    gl_ = &api_.table();
    if (width < 1 || height < 1) throw std::invalid_argument("framebuffer size must be positive");
    if (samples > 0) {
        // Asking for more than the implementation has only shows as an incomplete framebuffer.
        GLint most = 0;
        gl_->GetIntegerv(GL_MAX_SAMPLES, &most);
        if (samples > most)
            throw std::invalid_argument("this OpenGL implementation supports at most " +
                                        std::to_string(most) + " MSAA samples, not " +
                                        std::to_string(samples));
    }
    gl_->GenFramebuffers(1, &fbo_);
    gl_->BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_->GenRenderbuffers(1, &color_);
    gl_->BindRenderbuffer(GL_RENDERBUFFER, color_);
    if (samples > 0) {
        gl_->RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA32F, width, height);
    } else {
        gl_->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
    }
    gl_->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
    gl_->GenRenderbuffers(1, &depth_);
    gl_->BindRenderbuffer(GL_RENDERBUFFER, depth_);
    if (samples > 0) {
        gl_->RenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, width,
                                            height);
    } else {
        gl_->RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    }
    gl_->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
    if (gl_->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        throw std::runtime_error("framebuffer incomplete");
    }
    if (samples > 0) {
        gl_->GenFramebuffers(1, &resolve_fbo_);
        gl_->BindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
        gl_->GenRenderbuffers(1, &resolve_color_);
        gl_->BindRenderbuffer(GL_RENDERBUFFER, resolve_color_);
        gl_->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, width, height);
        gl_->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                                     resolve_color_);
        if (gl_->CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            throw std::runtime_error("resolve framebuffer incomplete");
        }
    }
    check_gl(*gl_, "Framebuffer");
}

Framebuffer::~Framebuffer() {
    const GLuint fbos[] = {fbo_, resolve_fbo_};
    const GLuint rbs[] = {color_, depth_, resolve_color_};
    gl_->DeleteFramebuffers(2, fbos);
    gl_->DeleteRenderbuffers(3, rbs);
}

void Framebuffer::bind() const {
    gl_->BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_->Viewport(0, 0, width_, height_);
}

std::vector<float> Framebuffer::read_rgba(bool top_down) const {
    GLuint source = fbo_;
    if (samples_ > 0) {
        gl_->BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
        gl_->BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
        gl_->BlitFramebuffer(0, 0, width_, height_, 0, 0, width_, height_, GL_COLOR_BUFFER_BIT,
                             GL_NEAREST);
        source = resolve_fbo_;
    }
    std::vector<float> px(static_cast<std::size_t>(width_) * height_ * 4);
    gl_->BindFramebuffer(GL_READ_FRAMEBUFFER, source);
    gl_->PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl_->ReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, px.data());
    gl_->BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    check_gl(*gl_, "Framebuffer::read_rgba");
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
