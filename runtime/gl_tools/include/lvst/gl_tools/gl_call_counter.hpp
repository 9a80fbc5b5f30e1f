#pragma once
// Counts the GL calls that create objects or (re)specify their storage, made by code that
// resolves its functions through a loader: wrap the loader, hand the wrapped one to
// GlApi::load(), and read the counts around a draw. What the benchmark and the tests use to
// show that Renderer::draw creates and re-uploads nothing. One counter per process (the
// trampolines are plain functions); not thread-safe.
#include <cstddef>

#include <lvst/runtime/gl/gl_api.hpp>

namespace lvst::gl {

struct GlCallCounts {
    std::size_t creations = 0;      // glGen{Buffers,Textures,VertexArrays,Framebuffers,
                                    // Renderbuffers}, glCreateShader, glCreateProgram
    std::size_t storage = 0;        // glBufferData, glTexImage2D, glTexImage3D
    std::size_t updates = 0;        // glBufferSubData
};

// A loader that forwards to `inner` but counts the calls above.
GlProcLoader counting_loader(GlProcLoader inner);
// Counts since the process started (or the last reset).
GlCallCounts gl_call_counts();
void reset_gl_call_counts();

}  // namespace lvst::gl
