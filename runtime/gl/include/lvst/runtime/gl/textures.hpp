#pragma once
// Uploading a material into the texture arrays the GLSL library reads (layout documented in
// runtime/shaders/lvst_common.glsl). Needs a current GL context.
#include <vector>

#include <lvst/runtime/gl/fin_slices.hpp>
#include <lvst/runtime/gl/gl.hpp>
#include <lvst/runtime/image.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::gl {

enum class TextureFormat {
    Half,   // RGBA16F: what .lvst files store; filterable everywhere (WebGL2 included)
    Float,  // RGBA32F: exact for in-memory materials; filtering needs desktop GL or
            // OES_texture_float_linear
};

// Slices per layer in lvst_layers: 2 (diffuse) or 4 (Lafortune).
int slices_per_layer(BrdfModel model);

// The texels every slice of lvst_layers covers, in window coordinates: the bounding union of
// the layers' extents (Layer::extent). A texture array has one size for all its slices, so a
// layer whose extent is smaller than the union fills the rest of its slices by edge replication.
// The window itself for a tileable material (and for any material held only over its window).
TexelRect texture_extent(const Material& m);

// The lvst_layers texel data: layer_count * slices_per_layer slices of
// texture_extent(m).count() RGBA floats (row-major from the extent's first texel), in the order
// of lvst_common.glsl (no GL). Layer n's texel (x, y) lies at slice position
// (x - extent.x, y - extent.y); a slice position outside layer n's own extent holds the
// layer's nearest edge texel, so that GL_CLAMP_TO_EDGE bilinear filtering of the union
// reproduces the CPU's clamp to each layer's extent (sampling.hpp) exactly.
std::vector<float> pack_layer_slices(const Material& m);

// The colour of the plain baseline texture: the material rendered by the CPU model at normal
// view and light (what a conventional diffuse texture of it would hold), linear RGB, over the
// window (width x height): those lookups never leave it, so texels beyond it play no part.
RgbImage baseline_color(const Material& m);

// Owns the GL textures of one material. Move-only; deletes its textures on destruction (the
// context must still be current then).
class MaterialTextures {
public:
    MaterialTextures() = default;
    // Uploads the layers, the baseline colour and (when `fins` is non-null) the fin slices.
    MaterialTextures(const Material& m, TextureFormat format, const FinSlices* fins);
    ~MaterialTextures();
    MaterialTextures(MaterialTextures&& other) noexcept;
    MaterialTextures& operator=(MaterialTextures&& other) noexcept;
    MaterialTextures(const MaterialTextures&) = delete;
    MaterialTextures& operator=(const MaterialTextures&) = delete;

    GLuint layers() const { return layers_; }          // GL_TEXTURE_2D_ARRAY, unit 0
    GLuint fin_slices() const { return fin_slices_; }  // GL_TEXTURE_2D_ARRAY, unit 1 (or 0)
    GLuint base_color() const { return base_color_; }  // GL_TEXTURE_2D, unit 2
    // texture_extent() of the material: what lvst_layers covers (the shaders' lvst_extent).
    const TexelRect& extent() const { return extent_; }
    // Binds the three textures to units 0, 1, 2.
    void bind() const;

private:
    void release();
    GLuint layers_ = 0, fin_slices_ = 0, base_color_ = 0;
    TexelRect extent_;
};

}  // namespace lvst::gl
