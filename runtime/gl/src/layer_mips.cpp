#include <lvst/runtime/gl/layer_mips.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <lvst/runtime/gl/texture_layout.hpp>

namespace lvst::gl {

namespace {

// Weights below this fall back to a plain average, so a footprint hidden entirely under
// opaque texels (T_n = 0) still gets the mean of its parameters instead of 0/0.
constexpr float kWeightFloor = 1e-6f;

float luminance(const float* rgb) { return 0.2126f * rgb[0] + 0.7152f * rgb[1] + 0.0722f * rgb[2]; }

// Unit normal from its stored x, y (z >= 0, docs/format.md).
void normal_of(float x, float y, float out[3]) {
    out[0] = x;
    out[1] = y;
    out[2] = std::sqrt(std::max(0.f, 1.f - x * x - y * y));
}

void check_stack(const LayerSliceLevel& level, int first_layer, int layers, int spl) {
    if (spl != 2 && spl != 4) throw std::invalid_argument("slices per layer must be 2 or 4");
    if (first_layer < 0 || layers < 1 || (first_layer + layers) * spl > level.slice_count()) {
        throw std::invalid_argument("layer range outside the packed slices");
    }
}

// Per-texel weighted sums for one layer's channels; finish() turns them into the values.
struct LayerAccumulator {
    float kd[3] = {}, a = 0.f, ld = 0.f, lit = 0.f, n[3] = {}, ks[3] = {}, k = 0.f, c[3] = {};
    float w_linear = 0.f, w_diffuse = 0.f, w_lobe = 0.f;

    // Adds texel `t` of the layer whose spl slices start at `first_slice`, seen from above
    // with visibility `vis` (T_n): Kd, Ks and a weighted by T_n, the shape of the diffuse
    // reflection (Ld, normal) by what it reflects, T_n lum(Kd), the lobe's by T_n lum(Ks).
    void add(const LayerSliceLevel& level, int first_slice, int spl, std::size_t t, float vis) {
        const float* s0 = level.slice(first_slice) + t * 4;
        const float* s1 = level.slice(first_slice + 1) + t * 4;
        const float wl = vis + kWeightFloor;
        const float wd = vis * luminance(s0) + kWeightFloor;
        for (int i = 0; i < 3; ++i) kd[i] += wl * s0[i];
        a += wl * s0[3];
        w_linear += wl;
        ld += wd * s1[0];
        lit += wd * s1[3];
        float nn[3];
        normal_of(s1[1], s1[2], nn);
        for (int i = 0; i < 3; ++i) n[i] += wd * nn[i];
        w_diffuse += wd;
        if (spl == 4) {
            const float* s2 = level.slice(first_slice + 2) + t * 4;
            const float* s3 = level.slice(first_slice + 3) + t * 4;
            const float wk = vis * luminance(s2) + kWeightFloor;
            for (int i = 0; i < 3; ++i) ks[i] += wl * s2[i];
            k += wk * s2[3];
            for (int i = 0; i < 3; ++i) c[i] += wk * s3[i];
            w_lobe += wk;
        }
    }

    // Writes the averages into texel `t` of the spl slices from `first_slice` of `out`.
    void store(LayerSliceLevel& out, int first_slice, int spl, std::size_t t) const {
        float* s0 = out.slice(first_slice) + t * 4;
        float* s1 = out.slice(first_slice + 1) + t * 4;
        for (int i = 0; i < 3; ++i) s0[i] = kd[i] / w_linear;
        s0[3] = a / w_linear;
        s1[0] = ld / w_diffuse;
        store_normal(s1 + 1);
        s1[3] = lit / w_diffuse;
        if (spl == 4) {
            float* s2 = out.slice(first_slice + 2) + t * 4;
            float* s3 = out.slice(first_slice + 3) + t * 4;
            for (int i = 0; i < 3; ++i) s2[i] = ks[i] / w_linear;
            s2[3] = k / w_lobe;
            for (int i = 0; i < 3; ++i) s3[i] = c[i] / w_lobe;
            s3[3] = 0.f;
        }
    }

    // The mean normal, renormalised (its shortening, a rougher surface, is not kept).
    void store_normal(float* xy) const {
        const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        xy[0] = len > 0.f ? n[0] / len : 0.f;
        xy[1] = len > 0.f ? n[1] / len : 0.f;
    }
};

}  // namespace

std::vector<float> collapse_layers(const std::vector<LayerSliceLevel>& stack_levels, int layers,
                                   int slices_per_layer, float stack_height) {
    if (stack_levels.empty()) throw std::invalid_argument("collapse_layers: no levels");
    const LayerSliceLevel& packed = stack_levels.front();
    check_stack(packed, 0, layers, slices_per_layer);
    const int spl = slices_per_layer;
    // The level whose blocks span the stack's height: 2^level >= stack_height texels.
    int level = 0;
    while (level + 1 < int(stack_levels.size()) && float(1 << level) < stack_height) ++level;
    const LayerSliceLevel& coarse = stack_levels[std::size_t(level)];
    LayerSliceLevel out{packed.width, packed.height, {}};
    out.rgba.assign(packed.texel_count() * 4 * std::size_t(spl), 0.f);
    std::vector<float> mean_seen(static_cast<std::size_t>(layers));  // Tbar_n
    for (int y = 0; y < packed.height; ++y) {
        for (int x = 0; x < packed.width; ++x) {
            const std::size_t t = std::size_t(y) * std::size_t(packed.width) + std::size_t(x);
            const int cx = std::min(coarse.width - 1, x * coarse.width / packed.width);
            const int cy = std::min(coarse.height - 1, y * coarse.height / packed.height);
            const std::size_t ct = std::size_t(cy) * std::size_t(coarse.width) + std::size_t(cx);
            float coarse_seen = 1.f;
            for (int n = 0; n < layers; ++n) {
                mean_seen[std::size_t(n)] = coarse_seen;
                coarse_seen *= coarse.slice(n * spl)[ct * 4 + 3];
            }
            LayerAccumulator acc;
            float seen = 1.f;  // T_n
            float kd[3] = {}, ks[3] = {};
            float reflected = kWeightFloor, lit_above = 0.f, lit_oblique = 0.f;
            for (int n = 0; n < layers; ++n) {
                const float* s0 = packed.slice(n * spl) + t * 4;
                for (int i = 0; i < 3; ++i) kd[i] += seen * s0[i];
                if (spl == 4) {
                    const float* s2 = packed.slice(n * spl + 2) + t * 4;
                    for (int i = 0; i < 3; ++i) ks[i] += seen * s2[i];
                }
                const float r = seen * luminance(s0);
                reflected += r;
                lit_above += r * seen;
                lit_oblique += r * mean_seen[std::size_t(n)];
                acc.add(packed, n * spl, spl, t, seen);
                seen *= s0[3];
            }
            acc.store(out, 0, spl, t);
            // The colour is the sum, not the average; the fourth channels hold the light.
            float* s0 = out.slice(0) + t * 4;
            for (int i = 0; i < 3; ++i) s0[i] = kd[i];
            s0[3] = (lit_oblique + kWeightFloor) / reflected;
            out.slice(1)[t * 4 + 3] = (lit_above + kWeightFloor) / reflected;
            if (spl == 4) {
                float* s2 = out.slice(2) + t * 4;
                for (int i = 0; i < 3; ++i) s2[i] = ks[i];
            }
        }
    }
    return std::move(out.rgba);
}

std::vector<LayerSliceLevel> layer_lod_levels(const Material& m, bool collapsed_layer) {
    const int spl = slices_per_layer(m.brdf);
    const TexelRect extent = texture_extent(m);
    const int layers = m.layer_count();
    const int stack[] = {layers};
    std::vector<LayerSliceLevel> levels =
        build_layer_mips({extent.width, extent.height, pack_layer_slices(m)}, spl, stack);
    if (!collapsed_layer) return levels;
    const float height = std::abs(m.layers.front().height - m.layers.back().height);
    const int single[] = {1};
    const std::vector<LayerSliceLevel> collapsed = build_layer_mips(
        {extent.width, extent.height, collapse_layers(levels, layers, spl, height)}, spl, single);
    for (std::size_t l = 0; l < levels.size(); ++l) {
        const std::vector<float>& c = collapsed[l].rgba;
        levels[l].rgba.insert(levels[l].rgba.end(), c.begin(), c.end());
    }
    return levels;
}

std::vector<LayerSliceLevel> build_layer_mips(LayerSliceLevel level0, int slices_per_layer,
                                              std::span<const int> stacks) {
    const int spl = slices_per_layer;
    int total = 0;
    for (const int layers : stacks) total += layers;
    check_stack(level0, 0, std::max(total, 1), spl);
    if (total * spl != level0.slice_count())
        throw std::invalid_argument("the stacks do not cover the packed slices");
    std::vector<LayerSliceLevel> levels;
    levels.push_back(std::move(level0));
    while (levels.back().width > 1 || levels.back().height > 1) {
        const LayerSliceLevel& up = levels.back();
        LayerSliceLevel down{std::max(1, up.width / 2), std::max(1, up.height / 2), {}};
        down.rgba.assign(down.texel_count() * 4 * std::size_t(total * spl), 0.f);
        for (int y = 0; y < down.height; ++y) {
            const int y0 = y * up.height / down.height, y1 = (y + 1) * up.height / down.height;
            for (int x = 0; x < down.width; ++x) {
                const int x0 = x * up.width / down.width, x1 = (x + 1) * up.width / down.width;
                const std::size_t t = std::size_t(y) * std::size_t(down.width) + std::size_t(x);
                int first = 0;
                for (const int layers : stacks) {
                    std::vector<LayerAccumulator> acc(static_cast<std::size_t>(layers));
                    for (int py = y0; py < y1; ++py) {
                        for (int px = x0; px < x1; ++px) {
                            const std::size_t pt =
                                std::size_t(py) * std::size_t(up.width) + std::size_t(px);
                            float seen = 1.f;
                            for (int n = 0; n < layers; ++n) {
                                acc[std::size_t(n)].add(up, (first + n) * spl, spl, pt, seen);
                                seen *= up.slice((first + n) * spl)[pt * 4 + 3];
                            }
                        }
                    }
                    for (int n = 0; n < layers; ++n)
                        acc[std::size_t(n)].store(down, (first + n) * spl, spl, t);
                    first += layers;
                }
            }
        }
        levels.push_back(std::move(down));
    }
    return levels;
}

std::vector<float> top_view_albedo(const LayerSliceLevel& level, int first_layer, int layers,
                                   int slices_per_layer) {
    check_stack(level, first_layer, layers, slices_per_layer);
    std::vector<float> out(level.texel_count() * 3, 0.f);
    for (std::size_t t = 0; t < level.texel_count(); ++t) {
        float seen = 1.f;
        for (int n = 0; n < layers; ++n) {
            const float* s0 = level.slice((first_layer + n) * slices_per_layer) + t * 4;
            for (int i = 0; i < 3; ++i) out[t * 3 + i] += seen * s0[i];
            seen *= s0[3];
        }
    }
    return out;
}

}  // namespace lvst::gl
