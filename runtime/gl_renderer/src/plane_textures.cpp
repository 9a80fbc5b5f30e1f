#include <lvst/runtime/gl/plane_textures.hpp>

#include <algorithm>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "gl_function_table.hpp"

namespace lvst::gl {

PlaneTextures::PlaneTextures(const GlApi& gl, std::span<const PlaneArray> planes, bool tileable,
                             bool mip_levels)
    : api_(gl) {
    if (!gl.ok()) throw std::invalid_argument("PlaneTextures: the GlApi is not loaded");
    gl_ = &api_.table();
    while (gl_->GetError() != GL_NO_ERROR) {
    }
    std::set<std::string> extensions;
    GLint count = 0;
    gl_->GetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint i = 0; i < count; ++i)
        if (const GLubyte* e = gl_->GetStringi(GL_EXTENSIONS, static_cast<GLuint>(i)))
            extensions.insert(reinterpret_cast<const char*>(e));
    for (const PlaneArray& p : planes)
        if (!p.gl_extension.empty() && !extensions.count(p.gl_extension))
            throw std::runtime_error("PlaneTextures: this GL lacks " + p.gl_extension +
                                     ", which samples the " +
                                     (p.format_name.empty() ? "plane" : p.format_name) + " plane");
    const GLint wrap = tileable ? GL_REPEAT : GL_CLAMP_TO_EDGE;
    // Rows are tightly packed (an R8 row of odd width is not a multiple of 4 bytes).
    gl_->PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (const PlaneArray& p : planes) {
        GLuint& t = textures_[static_cast<std::size_t>(p.kind)];
        gl_->GenTextures(1, &t);
        gl_->BindTexture(GL_TEXTURE_2D_ARRAY, t);
        const int levels = mip_levels ? static_cast<int>(p.levels.size()) : 1;
        for (int l = 0; l < levels; ++l) {
            const auto& bytes = p.levels[static_cast<std::size_t>(l)];
            const GLsizei w = std::max(1, p.width >> l), h = std::max(1, p.height >> l);
            if (p.compressed) {
                gl_->CompressedTexImage3D(GL_TEXTURE_2D_ARRAY, l, p.internal_format, w, h, p.layers,
                                          0, static_cast<GLsizei>(bytes.size()), bytes.data());
            } else {
                gl_->TexImage3D(GL_TEXTURE_2D_ARRAY, l, static_cast<GLint>(p.internal_format), w, h,
                                p.layers, 0, p.format, p.type, bytes.data());
            }
            bytes_ += bytes.size();
        }
        if (const GLenum e = gl_->GetError(); e != GL_NO_ERROR) {
            gl_->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
            release();
            std::ostringstream msg;
            msg << "PlaneTextures: GL error 0x" << std::hex << e << " uploading a "
                << (p.format_name.empty() ? "plane" : p.format_name) << " plane (internal format 0x"
                << p.internal_format << "): does this GL sample the format?";
            throw std::runtime_error(msg.str());
        }
        gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, levels - 1);
        gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER,
                           mip_levels ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
        gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, wrap);
        gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, wrap);
    }
    gl_->PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, 0);
    check_gl(*gl_, "PlaneTextures");
}

PlaneTextures::~PlaneTextures() { release(); }

PlaneTextures::PlaneTextures(PlaneTextures&& o) noexcept
    : api_(std::move(o.api_)),
      gl_(std::exchange(o.gl_, nullptr)),
      textures_(std::exchange(o.textures_, {})),
      bytes_(std::exchange(o.bytes_, 0)) {}

PlaneTextures& PlaneTextures::operator=(PlaneTextures&& o) noexcept {
    if (this != &o) {
        release();
        api_ = std::move(o.api_);
        gl_ = std::exchange(o.gl_, nullptr);
        textures_ = std::exchange(o.textures_, {});
        bytes_ = std::exchange(o.bytes_, 0);
    }
    return *this;
}

void PlaneTextures::release() {
    if (gl_)
        for (GLuint& t : textures_)
            if (t) gl_->DeleteTextures(1, &t);
    textures_ = {};
    bytes_ = 0;
}

void PlaneTextures::bind(const Bindings& b) const {
    for (int k = 0; k < kPlaneKinds; ++k) {
        const GLuint t = textures_[static_cast<std::size_t>(k)];
        if (!t) continue;
        gl_->ActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + b.planes_unit + k));
        gl_->BindTexture(GL_TEXTURE_2D_ARRAY, t);
    }
    gl_->ActiveTexture(GL_TEXTURE0);
}

}  // namespace lvst::gl
