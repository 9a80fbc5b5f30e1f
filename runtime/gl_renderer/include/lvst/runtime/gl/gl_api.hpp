#pragma once
// The GL functions the optional renderer calls, resolved through the application's own
// function loader (glfwGetProcAddress, SDL_GL_GetProcAddress, eglGetProcAddress,
// OSMesaGetProcAddress, wglGetProcAddress with its fallback, ...) into a private table.
// The library defines no GL symbols and no loader globals and includes no GL header in its
// public headers, so it links next to any engine's loader (glad, GLEW, epoxy) without clashes.
#include <functional>
#include <memory>
#include <string>

namespace lvst::gl {

using GlProc = void (*)();
// Returns the address of the named GL function for the current context, or null.
using GlProcLoader = std::function<GlProc(const char* name)>;

struct GlFunctionTable;  // defined privately, one pointer per function used

class GlApi {
public:
    GlApi() = default;
    // Resolves every function for the context current on this thread (GL 3.3 core or later).
    // On failure ok() is false and missing() names the first function the loader lacked.
    static GlApi load(const GlProcLoader& loader);

    bool ok() const { return table_ != nullptr; }
    const std::string& missing() const { return missing_; }
    // The table; only meaningful when ok().
    const GlFunctionTable& table() const { return *table_; }

private:
    std::shared_ptr<const GlFunctionTable> table_;
    std::string missing_;
};

}  // namespace lvst::gl
