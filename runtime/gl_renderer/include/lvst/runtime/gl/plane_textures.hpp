#pragma once
// The GL textures of a material's planes (plane_arrays.hpp): one GL_TEXTURE_2D_ARRAY per kind,
// uploaded as stored (compressed blocks with glCompressedTexImage3D), for the shaders'
// LVST_PLANES. Needs a current GL context that samples the planes' formats (BC: S3TC and RGTC;
// ASTC: GL_KHR_texture_compression_astc_ldr).
#include <array>
#include <cstddef>
#include <span>

#include <lvst/runtime/gl/bindings.hpp>
#include <lvst/runtime/gl/gl_api.hpp>
#include <lvst/runtime/gl/plane_arrays.hpp>

namespace lvst::gl {

// Owns the textures; move-only, deletes them on destruction (the context must be current).
class PlaneTextures {
public:
    PlaneTextures() = default;
    // Uploads every plane: with `mip_levels` all their levels, sampled LINEAR_MIPMAP_LINEAR
    // (the asset's levels keep coverage, as LVST_LOD reads them), else the base level, LINEAR.
    // REPEAT when `tileable`, else CLAMP_TO_EDGE. Throws std::invalid_argument for an unloaded
    // GlApi, std::runtime_error naming the plane and its format when GL refuses an upload (a
    // format this GL does not sample).
    PlaneTextures(const GlApi& gl, std::span<const PlaneArray> planes, bool tileable,
                  bool mip_levels);
    ~PlaneTextures();
    PlaneTextures(PlaneTextures&& other) noexcept;
    PlaneTextures& operator=(PlaneTextures&& other) noexcept;
    PlaneTextures(const PlaneTextures&) = delete;
    PlaneTextures& operator=(const PlaneTextures&) = delete;

    // GL texture of kind k (0 where the material has none).
    unsigned texture(PlaneArray::Kind k) const { return textures_[static_cast<std::size_t>(k)]; }
    // Bytes of the texels uploaded, every level.
    std::size_t bytes() const { return bytes_; }
    // Binds each kind's texture to unit bindings.planes_unit + kind.
    void bind(const Bindings& bindings = {}) const;

private:
    void release();
    GlApi api_;
    const GlFunctionTable* gl_ = nullptr;
    std::array<unsigned, kPlaneKinds> textures_{};
    std::size_t bytes_ = 0;
};

}  // namespace lvst::gl
