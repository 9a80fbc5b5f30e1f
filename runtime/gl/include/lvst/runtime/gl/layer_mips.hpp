#pragma once
// Level of detail of the layer textures (no GL): what lvst_layers holds when the GLSL library
// draws a material that is small on screen (LVST_LOD, docs/integration.md, Level of detail).
//
// Two things, both computed once when a material is loaded:
//   - the collapsed layer: the whole stack as one layer, what it looks like from straight
//     above when the parallax and shadow offsets of its layers are below a pixel. It is
//     stored after the last layer, in the same slices per layer.
//   - mip levels of every slice, filtered so that coverage is preserved. Averaging each
//     channel on its own would be wrong twice over: the colour of a layer hidden under opaque
//     texels would bleed through, and the mean of a product of transmittances is not the
//     product of their means. Instead each layer's channels are averaged weighted by how much
//     of that layer is seen from above, T_n = prod_{m<n} a_m. Then, for a footprint, the
//     level's prod_{m<n} a'_m equals the mean of T_n, and T'_n Kd'_n the mean of T_n Kd_n:
//     a stack seen from above composites at the level exactly to the average of what it
//     composites to at the texels below (for the diffuse colour and the coverage; the
//     normals, exponents and lobe axes are averaged, not exact).
#include <span>
#include <vector>

#include <lvst/runtime/material.hpp>

namespace lvst::gl {

// One level of the layer texture array: slices of width x height RGBA floats each, in the
// order and channel layout of pack_layer_slices() (texture_layout.hpp).
struct LayerSliceLevel {
    int width = 0, height = 0;
    std::vector<float> rgba;
    std::size_t texel_count() const { return std::size_t(width) * std::size_t(height); }
    int slice_count() const { return texel_count() ? int(rgba.size() / (texel_count() * 4)) : 0; }
    float* slice(int s) { return rgba.data() + std::size_t(s) * texel_count() * 4; }
    const float* slice(int s) const { return rgba.data() + std::size_t(s) * texel_count() * 4; }
};

// The collapsed layer of the `layers` layers packed in `stack_levels` (their mip chain from
// build_layer_mips(), slices_per_layer slices per layer from slice 0), over level 0's texels:
// with T_n = prod_{m<n} a_m the part of layer n seen from above,
//   Kd = sum_n T_n Kd_n, Ks = sum_n T_n Ks_n;
//   Ld and the normal: averaged over the layers weighted by T_n lum(Kd_n) (what each layer
//   reflects), k and the lobe axis weighted by T_n lum(Ks_n);
//   the light that reaches that reflection through the layers above, as a fraction of it:
//   slice 1 .a for a light from above, sum_n T_n^2 lum(Kd_n) / sum_n T_n lum(Kd_n) (the
//   same texels shadow and hide: exact for ambient light and a light straight above), and
//   slice 0 .a for an oblique light, sum_n T_n Tbar_n lum(Kd_n) / sum_n T_n lum(Kd_n), Tbar_n
//   the mean of T_n over the block of `stack_height` texels or more around (the level of
//   stack_levels of that block size): shadows cast from that far are uncorrelated with what
//   the view sees.
// The collapsed layer is opaque, as the stack is (its bottom layer is): slice 0 .a does not
// hold a transmittance. The result is slices_per_layer slices of level 0's size; the other
// layers' slice 1 .a is unused (0) and is filtered like Ld.
std::vector<float> collapse_layers(const std::vector<LayerSliceLevel>& stack_levels, int layers,
                                   int slices_per_layer, float stack_height);

// Everything lvst_layers holds with LVST_LOD, level by level: the material's layers
// (pack_layer_slices()), then with `collapsed_layer` (LVST_COLLAPSE) its collapsed layer,
// with their mip chains.
std::vector<LayerSliceLevel> layer_lod_levels(const Material& m, bool collapsed_layer);

// The mip chain of `level0` as GL builds it: every next level floor(w / 2) x floor(h / 2) (at
// least 1), down to 1 x 1; each texel filters the box of the texels above it (2 x 2, 3 wide
// where a size was odd). `stacks` lists how the slices split into stacks of layers, top layer
// first (e.g. {N, 1}: the material's N layers, then its collapsed layer); each stack is
// filtered with its own visibility weights, as described at the top of this file.
std::vector<LayerSliceLevel> build_layer_mips(LayerSliceLevel level0, int slices_per_layer,
                                              std::span<const int> stacks);

// What the layers of a stack composite to seen from straight above under a light straight
// above, without shadowing: sum_n T_n Kd_n per texel (RGB, texel_count() * 3). The quantity
// the mip filtering preserves (tests and benches check it).
std::vector<float> top_view_albedo(const LayerSliceLevel& level, int first_layer, int layers,
                                   int slices_per_layer);

}  // namespace lvst::gl
