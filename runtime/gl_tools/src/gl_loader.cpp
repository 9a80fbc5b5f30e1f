#include <lvst/gl_tools/gl_loader.hpp>

#include <cstdio>
#include <stdexcept>

namespace lvst::gl {

bool load_gl_functions(GLADloadfunc get_proc) {
    const int version = gladLoadGL(get_proc);
    return version != 0 && GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) >= 33;
}

void check_gl(const char* where) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(e));
        throw std::runtime_error(std::string("GL error ") + buf + " in " + where);
    }
}

std::string gl_description() {
    const auto str = [](GLenum name) {
        const auto* s = reinterpret_cast<const char*>(glGetString(name));
        return std::string(s ? s : "?");
    };
    return str(GL_VERSION) + " / " + str(GL_RENDERER);
}

}  // namespace lvst::gl
