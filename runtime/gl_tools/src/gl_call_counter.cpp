#include <lvst/gl_tools/gl_call_counter.hpp>

#include <cstring>
#include <utility>

#include <lvst/gl_tools/gl_loader.hpp>

namespace lvst::gl {

namespace {

GlCallCounts g_counts;

// One trampoline per counted function: the real pointer, and a function of the same type that
// counts and forwards.
#define LVST_COUNTED(name, field, ret, params, args)                                    \
    ret(GLAD_API_PTR* g_real_##name) params = nullptr;                                  \
    ret GLAD_API_PTR counted_##name params {                                            \
        ++g_counts.field;                                                               \
        return g_real_##name args;                                                      \
    }

LVST_COUNTED(glGenBuffers, creations, void, (GLsizei n, GLuint* b), (n, b))
LVST_COUNTED(glGenTextures, creations, void, (GLsizei n, GLuint* t), (n, t))
LVST_COUNTED(glGenVertexArrays, creations, void, (GLsizei n, GLuint* v), (n, v))
LVST_COUNTED(glGenFramebuffers, creations, void, (GLsizei n, GLuint* f), (n, f))
LVST_COUNTED(glGenRenderbuffers, creations, void, (GLsizei n, GLuint* r), (n, r))
LVST_COUNTED(glCreateShader, creations, GLuint, (GLenum type), (type))
LVST_COUNTED(glCreateProgram, creations, GLuint, (), ())
LVST_COUNTED(glBufferData, storage, void,
             (GLenum t, GLsizeiptr s, const void* d, GLenum u), (t, s, d, u))
LVST_COUNTED(glTexImage2D, storage, void,
             (GLenum t, GLint l, GLint i, GLsizei w, GLsizei h, GLint b, GLenum f, GLenum ty,
              const void* p),
             (t, l, i, w, h, b, f, ty, p))
LVST_COUNTED(glTexImage3D, storage, void,
             (GLenum t, GLint l, GLint i, GLsizei w, GLsizei h, GLsizei d, GLint b, GLenum f,
              GLenum ty, const void* p),
             (t, l, i, w, h, d, b, f, ty, p))
LVST_COUNTED(glBufferSubData, updates, void,
             (GLenum t, GLintptr o, GLsizeiptr s, const void* d), (t, o, s, d))
#undef LVST_COUNTED

template <class Fn>
GlProc wrap(GlProc real, Fn*& slot, Fn* counted) {
    if (!real) return nullptr;
    slot = reinterpret_cast<Fn*>(real);
    return reinterpret_cast<GlProc>(counted);
}

}  // namespace

GlProcLoader counting_loader(GlProcLoader inner) {
    return [inner = std::move(inner)](const char* name) -> GlProc {
        const GlProc real = inner(name);
#define LVST_WRAP(fn) \
    if (std::strcmp(name, #fn) == 0) return wrap(real, g_real_##fn, &counted_##fn);
        LVST_WRAP(glGenBuffers)
        LVST_WRAP(glGenTextures)
        LVST_WRAP(glGenVertexArrays)
        LVST_WRAP(glGenFramebuffers)
        LVST_WRAP(glGenRenderbuffers)
        LVST_WRAP(glCreateShader)
        LVST_WRAP(glCreateProgram)
        LVST_WRAP(glBufferData)
        LVST_WRAP(glTexImage2D)
        LVST_WRAP(glTexImage3D)
        LVST_WRAP(glBufferSubData)
#undef LVST_WRAP
        return real;
    };
}

GlCallCounts gl_call_counts() { return g_counts; }
void reset_gl_call_counts() { g_counts = {}; }

}  // namespace lvst::gl
