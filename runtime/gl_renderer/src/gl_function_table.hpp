#pragma once
// Private: the function table behind GlApi, typed by the Khronos core profile header (types
// and PFN typedefs only: GL_GLEXT_PROTOTYPES is not defined, so it declares no functions).
#include <string>

#include <GL/glcorearb.h>

#include <lvst/runtime/gl/gl_api.hpp>

namespace lvst::gl {

struct GlFunctionTable {
#define LVST_GL_FUNCTION(type, name) type name = nullptr;
#include "gl_function_list.inl"
#undef LVST_GL_FUNCTION
};

// Throws std::runtime_error("GL error 0x.. in <where>") if glGetError() reports one.
void check_gl(const GlFunctionTable& gl, const char* where);

}  // namespace lvst::gl
