#include <lvst/runtime/gl/textures.hpp>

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
    return render_rectified(m, DirectionPair{}, options, 1);
}

MaterialTextures::MaterialTextures(const Material& m, TextureFormat format, const FinSlices* fins) {
    const GLenum internal = format == TextureFormat::Half ? GL_RGBA16F : GL_RGBA32F;
    const GLint wrap = m.tileable ? GL_REPEAT : GL_CLAMP_TO_EDGE;
    const auto params = [](GLenum target, GLint wrap_s, GLint wrap_t, GLint min_filter) {
        glTexParameteri(target, GL_TEXTURE_MIN_FILTER, min_filter);
        glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(target, GL_TEXTURE_WRAP_S, wrap_s);
        glTexParameteri(target, GL_TEXTURE_WRAP_T, wrap_t);
    };
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);

    // The layers cover the union of their extents; for a tileable material that is the window,
    // so GL_REPEAT wraps at the tile exactly as the CPU does.
    extent_ = texture_extent(m);
    const std::vector<float> slices = pack_layer_slices(m);
    const int depth = m.layer_count() * slices_per_layer(m.brdf);
    glGenTextures(1, &layers_);
    glBindTexture(GL_TEXTURE_2D_ARRAY, layers_);
    glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, static_cast<GLint>(internal), extent_.width,
                 extent_.height, depth, 0, GL_RGBA, GL_FLOAT, slices.data());
    // One level only: the model is not linear in its parameters, so averaged mip levels
    // would be a different material.
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 0);
    params(GL_TEXTURE_2D_ARRAY, wrap, wrap, GL_LINEAR);

    glGenTextures(1, &fin_slices_);
    glBindTexture(GL_TEXTURE_2D_ARRAY, fin_slices_);
    if (fins && !fins->rgba.empty()) {
        glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, static_cast<GLint>(internal), fins->width, fins->depth,
                     2 * fins->slices_per_axis, 0, GL_RGBA, GL_FLOAT, fins->rgba.data());
    } else {
        const float empty[4] = {0.f, 0.f, 0.f, 0.f};
        glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, static_cast<GLint>(internal), 1, 1, 1, 0, GL_RGBA,
                     GL_FLOAT, empty);
    }
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 0);
    // Along the fin the material wraps like the surface; across the height it clamps.
    params(GL_TEXTURE_2D_ARRAY, wrap, GL_CLAMP_TO_EDGE, GL_LINEAR);

    // The baseline is an ordinary colour texture: 8-bit sRGB with mipmaps.
    const RgbImage color = baseline_color(m);
    std::vector<unsigned char> rgba8(color.pixel_count() * 4);
    for (std::size_t i = 0; i < color.pixel_count(); ++i) {
        for (int c = 0; c < 3; ++c) rgba8[i * 4 + c] = linear_to_srgb8(color.rgb[i * 3 + c]);
        rgba8[i * 4 + 3] = 255;
    }
    glGenTextures(1, &base_color_);
    glBindTexture(GL_TEXTURE_2D, base_color_);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, m.width, m.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 rgba8.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    params(GL_TEXTURE_2D, wrap, wrap, GL_LINEAR_MIPMAP_LINEAR);
    check_gl("MaterialTextures");
}

MaterialTextures::~MaterialTextures() { release(); }

MaterialTextures::MaterialTextures(MaterialTextures&& o) noexcept
    : layers_(std::exchange(o.layers_, 0)),
      fin_slices_(std::exchange(o.fin_slices_, 0)),
      base_color_(std::exchange(o.base_color_, 0)),
      extent_(std::exchange(o.extent_, TexelRect{})) {}

MaterialTextures& MaterialTextures::operator=(MaterialTextures&& o) noexcept {
    if (this != &o) {
        release();
        layers_ = std::exchange(o.layers_, 0);
        fin_slices_ = std::exchange(o.fin_slices_, 0);
        base_color_ = std::exchange(o.base_color_, 0);
        extent_ = std::exchange(o.extent_, TexelRect{});
    }
    return *this;
}

void MaterialTextures::release() {
    const GLuint t[] = {layers_, fin_slices_, base_color_};
    if (layers_ || fin_slices_ || base_color_) glDeleteTextures(3, t);
    layers_ = fin_slices_ = base_color_ = 0;
    extent_ = TexelRect{};
}

void MaterialTextures::bind() const {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D_ARRAY, layers_);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D_ARRAY, fin_slices_);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, base_color_);
    glActiveTexture(GL_TEXTURE0);
}

}  // namespace lvst::gl
