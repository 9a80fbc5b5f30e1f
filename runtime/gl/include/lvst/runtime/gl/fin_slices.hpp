#pragma once
// Fins (the third way to draw): the layered volume resampled into vertical slices, computed
// once from the material when it is loaded. No GL needed.
//
// The layers are thin sheets, but each stands for the material of its slab: layer n fills the
// heights between the midpoints to its neighbours (clipped to [h_N, h_1]), and its vertical
// transmittance a_n over the slab thickness d_n gives an extinction -ln(a_n) / d_n. Seen
// edge-on, a horizontal ray crossing one texel of that slab keeps a_n^(1/d_n). Slice k across
// rows (k < K) covers the band of rows [k H/K, (k+1) H/K): for every column x and height sample
// j the texels of the band are composited front to back along the rows. Slices across columns
// (K <= k < 2K) do the same with the roles of rows and columns swapped. The opaque bottom
// layer is the floor of the volume at h_N and adds nothing to the slices. The slices cover the
// window only (texels a layer holds beyond it are never read): they tile with the surface.
#include <vector>

#include <lvst/runtime/material.hpp>

namespace lvst::gl {

struct FinSliceOptions {
    int slices_per_axis = 16;  // K; clamped to the material's width/height
    int depth = 16;            // height samples per slice, bottom (row 0) to top
};

struct FinSlices {
    int width = 0;            // max(material width, height): columns along the slice
    int depth = 0;            // rows: height samples from h_N (row 0) to h_1
    int slices_per_axis = 0;  // K; the array holds 2K slices
    // RGBA per texel, premultiplied (albedo * opacity, opacity), slice-major then row-major.
    std::vector<float> rgba;

    const float* texel(int slice, int x, int j) const {
        return rgba.data() + ((static_cast<std::size_t>(slice) * depth + j) * width + x) * 4;
    }
};

// Throws std::invalid_argument for non-positive options or a material without texels.
// A one-layer material has no height range: every slice is then empty (opacity 0).
FinSlices compute_fin_slices(const Material& m, const FinSliceOptions& options = {});

}  // namespace lvst::gl
