#include "osmesa_context.hpp"

#include <vector>

#include <GL/osmesa.h>

namespace {
OSMesaContext g_context = nullptr;
std::vector<unsigned char> g_buffer(16 * 16 * 4);  // drawing goes into framebuffer objects
}  // namespace

bool create_osmesa_context() {
    const int attribs[] = {OSMESA_FORMAT,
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
    g_context = OSMesaCreateContextAttribs(attribs, nullptr);
    return g_context && OSMesaMakeCurrent(g_context, g_buffer.data(), GL_UNSIGNED_BYTE, 16, 16);
}

GlProc osmesa_proc_address(const char* name) {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
}

void destroy_osmesa_context() {
    if (g_context) OSMesaDestroyContext(g_context);
    g_context = nullptr;
}
