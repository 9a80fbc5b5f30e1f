#pragma once
// How a material goes into the textures the GLSL library reads (layout documented in
// runtime/shaders/lvst_common.glsl and docs/format.md): the texel data, ready for any upload
// path (glTexImage3D, a Vulkan staging buffer, an engine's texture cache). No GL.
#include <vector>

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

}  // namespace lvst::gl
