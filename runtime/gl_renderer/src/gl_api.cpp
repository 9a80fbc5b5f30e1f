#include <lvst/runtime/gl/gl_api.hpp>

#include <cstdio>
#include <stdexcept>

#include "gl_function_table.hpp"

namespace lvst::gl {

GlApi GlApi::load(const GlProcLoader& loader) {
    GlApi api;
    auto table = std::make_shared<GlFunctionTable>();
#define LVST_GL_FUNCTION(type, name)                                             \
    table->name = reinterpret_cast<type>(loader ? loader("gl" #name) : nullptr); \
    if (!table->name) {                                                          \
        api.missing_ = "gl" #name;                                               \
        return api;                                                              \
    }
#include "gl_function_list.inl"
#undef LVST_GL_FUNCTION
    api.table_ = std::move(table);
    return api;
}

void check_gl(const GlFunctionTable& gl, const char* where) {
    const GLenum e = gl.GetError();
    if (e != GL_NO_ERROR) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(e));
        throw std::runtime_error(std::string("GL error ") + buf + " in " + where);
    }
}

}  // namespace lvst::gl
