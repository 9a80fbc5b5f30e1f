#pragma once
// The GL textures of one material, uploaded from texture_layout.hpp's data through the
// application's GL functions (GlApi). Needs a current GL context.
#include <vector>

#include <lvst/runtime/gl/bindings.hpp>
#include <lvst/runtime/gl/fin_slices.hpp>
#include <lvst/runtime/gl/gl_api.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>
#include <lvst/runtime/image.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::gl {

// What the layer array holds: the shaders' LVST_LOD and LVST_COLLAPSE read it.
enum class LayerLevels {
    Base,              // level 0 only (without LVST_LOD)
    Mips,              // the coverage-preserving mip levels of layer_mips.hpp (LVST_LOD)
    MipsAndCollapsed,  // those and the collapsed layer after the last one (LVST_COLLAPSE)
};

// Owns the GL textures of one material. Move-only; deletes its textures on destruction (the
// context must still be current then).
class MaterialTextures {
public:
    MaterialTextures() = default;
    // Uploads the layers, the baseline colour and (when `fins` is non-null) the fin slices.
    // The layer array holds `levels`; with mip levels the fin slices are mipmapped too.
    // Without `layers` the layer array is a 1x1 placeholder: the layers come from the
    // material's planes (plane_textures.hpp, LVST_PLANES).
    MaterialTextures(const GlApi& gl, const Material& m, TextureFormat format,
                     const FinSlices* fins, LayerLevels levels = LayerLevels::Base,
                     bool layers = true);
    ~MaterialTextures();
    MaterialTextures(MaterialTextures&& other) noexcept;
    MaterialTextures& operator=(MaterialTextures&& other) noexcept;
    MaterialTextures(const MaterialTextures&) = delete;
    MaterialTextures& operator=(const MaterialTextures&) = delete;

    unsigned layers() const { return layers_; }          // GL_TEXTURE_2D_ARRAY, unit 0
    unsigned fin_slices() const { return fin_slices_; }  // GL_TEXTURE_2D_ARRAY, unit 1 (or 0)
    unsigned base_color() const { return base_color_; }  // GL_TEXTURE_2D, unit 2
    // texture_extent() of the material: what lvst_layers covers (the shaders' lvst_extent).
    const TexelRect& extent() const { return extent_; }
    // Mip levels of lvst_layers (1 without level of detail) and the bytes its texels take
    // on the GPU, every level counted.
    int layer_levels() const { return layer_levels_; }
    std::size_t layer_bytes() const { return layer_bytes_; }
    // Binds the three textures to the units of `bindings`.
    void bind(const Bindings& bindings = {}) const;

private:
    void release();
    GlApi api_;
    const GlFunctionTable* gl_ = nullptr;
    unsigned layers_ = 0, fin_slices_ = 0, base_color_ = 0;
    TexelRect extent_;
    int layer_levels_ = 0;
    std::size_t layer_bytes_ = 0;
};

}  // namespace lvst::gl
