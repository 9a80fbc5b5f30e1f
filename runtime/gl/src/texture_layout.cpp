#include <lvst/runtime/gl/texture_layout.hpp>

#include <algorithm>
#include <utility>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/evaluate.hpp>

namespace lvst::gl {

int slices_per_layer(BrdfModel model) { return model == BrdfModel::Lafortune ? 4 : 2; }

TexelRect texture_extent(const Material& m) {
    TexelRect u = m.window();
    for (const Layer& layer : m.layers) u = bounding_union(u, layer.extent);
    return u;
}

std::vector<float> pack_layer_slices(const Material& m) {
    const int spl = slices_per_layer(m.brdf);
    const TexelRect u = texture_extent(m);
    const std::size_t texels = u.count();
    std::vector<float> out(static_cast<std::size_t>(m.layer_count()) * spl * texels * 4, 0.f);
    // The four channels of each slice, in the order of lvst_common.glsl; -1 = unused (0).
    constexpr int kSlices[4][4] = {
        {int(Channel::KdR), int(Channel::KdG), int(Channel::KdB), int(Channel::A)},
        {int(Channel::Ld), int(Channel::Nx), int(Channel::Ny), -1},
        {int(Channel::KsR), int(Channel::KsG), int(Channel::KsB), int(Channel::K)},
        {int(Channel::Cx), int(Channel::Cy), int(Channel::Cz), -1},
    };
    std::vector<std::size_t> source(texels);  // per slice texel: the layer texel it holds
    for (int n = 0; n < m.layer_count(); ++n) {
        const Layer& layer = m.layers[n];
        const TexelRect& e = layer.extent;
        // Edge replication: a union texel outside this layer's extent takes the extent's
        // nearest texel, the one the CPU's clamped footprint reads there.
        for (int y = u.y; y < u.y_end(); ++y) {
            const int sy = std::clamp(y, e.y, e.y_end() - 1);
            for (int x = u.x; x < u.x_end(); ++x) {
                source[u.index(x, y)] = e.index(std::clamp(x, e.x, e.x_end() - 1), sy);
            }
        }
        for (int j = 0; j < spl; ++j) {
            float* slice = out.data() + (static_cast<std::size_t>(n) * spl + j) * texels * 4;
            for (int c = 0; c < 4; ++c) {
                const int ch = kSlices[j][c];
                if (ch < 0) continue;
                const auto plane = layer.plane(static_cast<Channel>(ch));
                const float fallback = channel_default(static_cast<Channel>(ch));
                for (std::size_t t = 0; t < texels; ++t) {
                    slice[t * 4 + c] = plane.empty() ? fallback : plane[source[t]];
                }
            }
        }
    }
    return out;
}

RgbImage baseline_color(const Material& m) {
    // At normal view and light t(w) = 0, so every lookup is at a window texel: the image is the
    // window, and render_rectified reads each layer through its own extent.
    EvalOptions options;
    options.shadows = true;
    return render_rectified(m, DirectionPair{}, options);
}

}  // namespace lvst::gl
