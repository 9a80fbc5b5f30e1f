#pragma once
// The OpenGL 4.5 core API as loaded by the build-generated glad loader, for the project's own
// tools and tests that call GL directly (the renderer itself goes through GlApi). Include this
// instead of any system GL header. Functions exist only after load_gl_functions() succeeded in the
// current context (OffscreenContext does it for OSMesa; a GLFW program passes
// glfwGetProcAddress).
#include <string>

#include <glad/gl.h>

namespace lvst::gl {

// Loads every GL 4.5 core entry point through `get_proc` (OSMesaGetProcAddress,
// glfwGetProcAddress, ...) for the context current on this thread. Returns false when the
// context offers less than GL 3.3 core.
bool load_gl_functions(GLADloadfunc get_proc);

// Throws std::runtime_error("GL error 0x.. in <where>") if glGetError() reports one.
void check_gl(const char* where);

// "4.5 (Core Profile) Mesa 22.3.6 / llvmpipe ..." for logs.
std::string gl_description();

}  // namespace lvst::gl
