#include <lvst/runtime/gl/material_textures.hpp>

#include <algorithm>
#include <utility>

#include <lvst/runtime/color.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/gl/layer_mips.hpp>

#include "gl_function_table.hpp"

namespace lvst::gl {

MaterialTextures::MaterialTextures(const GlApi& gl, const Material& m, TextureFormat format,
                                   const FinSlices* fins, LayerLevels layer_levels, bool layers)
    : api_(gl) {
    if (!gl.ok()) throw std::invalid_argument("MaterialTextures: the GlApi is not loaded");
    gl_ = &api_.table();
    const GLenum internal = format == TextureFormat::Half ? GL_RGBA16F : GL_RGBA32F;
    const GLint wrap = m.tileable ? GL_REPEAT : GL_CLAMP_TO_EDGE;
    const auto params = [this](GLenum target, GLint wrap_s, GLint wrap_t, GLint min_filter) {
        gl_->TexParameteri(target, GL_TEXTURE_MIN_FILTER, min_filter);
        gl_->TexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        gl_->TexParameteri(target, GL_TEXTURE_WRAP_S, wrap_s);
        gl_->TexParameteri(target, GL_TEXTURE_WRAP_T, wrap_t);
    };
    gl_->PixelStorei(GL_UNPACK_ALIGNMENT, 4);

    // The layers cover the union of their extents; for a tileable material that is the window,
    // so GL_REPEAT wraps at the tile exactly as the CPU does.
    extent_ = texture_extent(m);
    // With level of detail, mips that keep coverage (and the collapsed layer after the
    // material's): plain averages (glGenerateMipmap) would let hidden colours bleed through and
    // lose the correlation of the layers' transmittances (layer_mips.hpp).
    const bool level_of_detail = layer_levels != LayerLevels::Base;
    std::vector<LayerSliceLevel> levels;
    if (!layers) {
        levels.push_back({1, 1, std::vector<float>(4, 0.f)});
    } else if (level_of_detail) {
        levels = layer_lod_levels(m, layer_levels == LayerLevels::MipsAndCollapsed);
    } else {
        levels.push_back({extent_.width, extent_.height, pack_layer_slices(m)});
    }
    const int bytes_per_texel = format == TextureFormat::Half ? 8 : 16;
    gl_->GenTextures(1, &layers_);
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, layers_);
    layer_levels_ = static_cast<int>(levels.size());
    layer_bytes_ = 0;
    for (int level = 0; level < layer_levels_; ++level) {
        const LayerSliceLevel& l = levels[static_cast<std::size_t>(level)];
        gl_->TexImage3D(GL_TEXTURE_2D_ARRAY, level, static_cast<GLint>(internal), l.width, l.height,
                        l.slice_count(), 0, GL_RGBA, GL_FLOAT, l.rgba.data());
        layer_bytes_ += l.rgba.size() / 4 * static_cast<std::size_t>(bytes_per_texel);
    }
    // Without level of detail, one level: the model is not linear in its parameters, so
    // plainly averaged mip levels would be a different material.
    gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, layer_levels_ - 1);
    params(GL_TEXTURE_2D_ARRAY, wrap, wrap,
           level_of_detail && layers ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
    if (!layers) layer_bytes_ = 0;

    gl_->GenTextures(1, &fin_slices_);
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, fin_slices_);
    if (fins && !fins->rgba.empty()) {
        gl_->TexImage3D(GL_TEXTURE_2D_ARRAY, 0, static_cast<GLint>(internal), fins->width,
                        fins->depth, 2 * fins->slices_per_axis, 0, GL_RGBA, GL_FLOAT,
                        fins->rgba.data());
    } else {
        const float empty[4] = {0.f, 0.f, 0.f, 0.f};
        gl_->TexImage3D(GL_TEXTURE_2D_ARRAY, 0, static_cast<GLint>(internal), 1, 1, 1, 0, GL_RGBA,
                        GL_FLOAT, empty);
    }
    // The fin slices are premultiplied colour and opacity, linear in both: plain averages
    // are their correct mip levels.
    const bool fin_mips = level_of_detail && fins && !fins->rgba.empty();
    if (fin_mips) {
        gl_->GenerateMipmap(GL_TEXTURE_2D_ARRAY);
    } else {
        gl_->TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAX_LEVEL, 0);
    }
    // Along the fin the material wraps like the surface; across the height it clamps.
    params(GL_TEXTURE_2D_ARRAY, wrap, GL_CLAMP_TO_EDGE,
           fin_mips ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);

    // The baseline is an ordinary colour texture: 8-bit sRGB with mipmaps.
    const RgbImage color = baseline_color(m);
    std::vector<unsigned char> rgba8(color.pixel_count() * 4);
    for (std::size_t i = 0; i < color.pixel_count(); ++i) {
        for (int c = 0; c < 3; ++c) rgba8[i * 4 + c] = linear_to_srgb8(color.rgb[i * 3 + c]);
        rgba8[i * 4 + 3] = 255;
    }
    gl_->GenTextures(1, &base_color_);
    gl_->BindTexture(GL_TEXTURE_2D, base_color_);
    gl_->TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, m.width, m.height, 0, GL_RGBA,
                    GL_UNSIGNED_BYTE, rgba8.data());
    gl_->GenerateMipmap(GL_TEXTURE_2D);
    params(GL_TEXTURE_2D, wrap, wrap, GL_LINEAR_MIPMAP_LINEAR);
    check_gl(*gl_, "MaterialTextures");
}

MaterialTextures::~MaterialTextures() { release(); }

MaterialTextures::MaterialTextures(MaterialTextures&& o) noexcept
    : api_(std::move(o.api_)),
      gl_(std::exchange(o.gl_, nullptr)),
      layers_(std::exchange(o.layers_, 0)),
      fin_slices_(std::exchange(o.fin_slices_, 0)),
      base_color_(std::exchange(o.base_color_, 0)),
      extent_(std::exchange(o.extent_, TexelRect{})),
      layer_levels_(std::exchange(o.layer_levels_, 0)),
      layer_bytes_(std::exchange(o.layer_bytes_, 0)) {}

MaterialTextures& MaterialTextures::operator=(MaterialTextures&& o) noexcept {
    if (this != &o) {
        release();
        api_ = std::move(o.api_);
        gl_ = std::exchange(o.gl_, nullptr);
        layers_ = std::exchange(o.layers_, 0);
        fin_slices_ = std::exchange(o.fin_slices_, 0);
        base_color_ = std::exchange(o.base_color_, 0);
        extent_ = std::exchange(o.extent_, TexelRect{});
        layer_levels_ = std::exchange(o.layer_levels_, 0);
        layer_bytes_ = std::exchange(o.layer_bytes_, 0);
    }
    return *this;
}

void MaterialTextures::release() {
    const GLuint t[] = {layers_, fin_slices_, base_color_};
    if (gl_ && (layers_ || fin_slices_ || base_color_)) gl_->DeleteTextures(3, t);
    layers_ = fin_slices_ = base_color_ = 0;
    extent_ = TexelRect{};
}

void MaterialTextures::bind(const Bindings& b) const {
    gl_->ActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + b.layers_unit));
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, layers_);
    gl_->ActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + b.fin_slices_unit));
    gl_->BindTexture(GL_TEXTURE_2D_ARRAY, fin_slices_);
    gl_->ActiveTexture(static_cast<GLenum>(GL_TEXTURE0 + b.base_color_unit));
    gl_->BindTexture(GL_TEXTURE_2D, base_color_);
    gl_->ActiveTexture(GL_TEXTURE0);
}

}  // namespace lvst::gl
