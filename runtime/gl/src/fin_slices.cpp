#include <lvst/runtime/gl/fin_slices.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lvst::gl {

namespace {

// Slab [lo, hi] that layer n stands for: between the midpoints to its neighbours, clipped to
// the material's height range [h_N, h_1]. The opaque bottom layer is the floor at h_N, not a
// slab: the layer above it reaches down to h_N.
void slab_of(const Material& m, int n, float& lo, float& hi) {
    const int last = m.layer_count() - 1;
    if (n == last) {
        lo = hi = m.layers[last].height;
        return;
    }
    hi = n == 0 ? m.layers[0].height : 0.5f * (m.layers[n - 1].height + m.layers[n].height);
    lo = n == last - 1 ? m.layers[last].height
                       : 0.5f * (m.layers[n].height + m.layers[n + 1].height);
}

}  // namespace

FinSlices compute_fin_slices(const Material& m, const FinSliceOptions& options) {
    if (options.slices_per_axis < 1 || options.depth < 1) {
        throw std::invalid_argument("fin slices: slices_per_axis and depth must be positive");
    }
    if (m.width < 1 || m.height < 1 || m.layers.empty()) {
        throw std::invalid_argument("fin slices: material has no texels");
    }
    FinSlices s;
    s.width = std::max(m.width, m.height);
    s.depth = options.depth;
    s.slices_per_axis = std::min({options.slices_per_axis, m.width, m.height});
    const int k = s.slices_per_axis;
    s.rgba.assign(static_cast<std::size_t>(2 * k) * s.depth * s.width * 4, 0.f);
    const int layers = m.layer_count();
    if (layers < 2) return s;  // no height range: nothing stands above the surface

    const float bottom = m.layers[layers - 1].height, top = m.layers[0].height;
    // For each height sample: the layer whose slab holds it and that slab's thickness.
    std::vector<int> layer_at(s.depth);
    std::vector<float> inv_thickness(s.depth);
    for (int j = 0; j < s.depth; ++j) {
        const float z = bottom + (float(j) + 0.5f) / float(s.depth) * (top - bottom);
        int found = layers - 2;
        for (int n = 0; n < layers - 1; ++n) {
            float lo, hi;
            slab_of(m, n, lo, hi);
            if (z >= lo && z <= hi) {
                found = n;
                break;
            }
        }
        float lo, hi;
        slab_of(m, found, lo, hi);
        layer_at[j] = found;
        inv_thickness[j] = hi > lo ? 1.f / (hi - lo) : 1.f;
    }

    for (int axis = 0; axis < 2; ++axis) {
        // axis 0: slices across rows (the fin runs along columns x); axis 1: across columns.
        const int along = axis == 0 ? m.width : m.height;   // texels along the fin
        const int across = axis == 0 ? m.height : m.width;  // texels the bands divide
        for (int slice = 0; slice < k; ++slice) {
            const int b0 = slice * across / k, b1 = (slice + 1) * across / k;
            for (int j = 0; j < s.depth; ++j) {
                const Layer& layer = m.layers[layer_at[j]];
                const auto kd_r = layer.plane(Channel::KdR), kd_g = layer.plane(Channel::KdG),
                           kd_b = layer.plane(Channel::KdB), a = layer.plane(Channel::A);
                for (int c = 0; c < s.width; ++c) {
                    // Nearest texel along the fin when the slice is wider than this axis.
                    const int x = c * along / s.width;
                    float r = 0.f, g = 0.f, b = 0.f, transmittance = 1.f;
                    for (int y = b0; y < b1; ++y) {
                        // Window texel (x, y) or (y, x); the planes hold the layer's extent,
                        // which may start before the window and be wider than it.
                        const std::size_t t =
                            axis == 0 ? layer.extent.index(x, y) : layer.extent.index(y, x);
                        const float av = std::clamp(a[t], 0.f, 1.f);
                        const float opacity =
                            av <= 0.f ? 1.f : 1.f - std::pow(av, inv_thickness[j]);
                        r += transmittance * opacity * kd_r[t];
                        g += transmittance * opacity * kd_g[t];
                        b += transmittance * opacity * kd_b[t];
                        transmittance *= 1.f - opacity;
                    }
                    float* out =
                        s.rgba.data() +
                        ((static_cast<std::size_t>(axis * k + slice) * s.depth + j) * s.width + c) *
                            4;
                    out[0] = r;
                    out[1] = g;
                    out[2] = b;
                    out[3] = 1.f - transmittance;
                }
            }
        }
    }
    return s;
}

}  // namespace lvst::gl
