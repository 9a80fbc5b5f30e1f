// A material as KTX2 arrays (material_ktx2.hpp), read back from the files' bytes: the errors the
// export reports are those of what the files hold, the chosen formats meet each kind's
// tolerance, and the mip levels are the runtime's coverage-keeping ones.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include <lvst/asset/block_codec.hpp>
#include <lvst/asset/material_ktx2.hpp>
#include <lvst/runtime/gl/layer_mips.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>
#include <lvst/runtime/half_float.hpp>

#include "asset/asset_test_support.hpp"

using namespace lvst;
using namespace lvst::asset;

namespace {

GpuFormat format_of(std::uint32_t vk) {
    for (int f = 0; f <= int(GpuFormat::Astc8x8); ++f)
        if (format_info(GpuFormat(f)).vk_format == vk) return GpuFormat(f);
    FAIL("unknown vkFormat " << vk);
    return GpuFormat::RGBA16F;
}

// Layer `layer` of `level` of a file, decoded and mapped to parameter units with the file's own
// offset and scale.
std::vector<float> decoded(const test_asset::Ktx2View& k, int level, int layer, int comps) {
    const GpuFormat f = format_of(k.vk_format);
    const int w = std::max(1, int(k.width) >> level), h = std::max(1, int(k.height) >> level);
    const std::size_t bytes = image_bytes(f, w, h);
    const auto image = k.levels[std::size_t(level)].subspan(std::size_t(layer) * bytes, bytes);
    std::vector<float> v = decode_image(f, w, h, comps, image);
    // One number for every component, or one per component (the Lafortune kinds).
    const auto component = [&](const char* key, std::size_t c) {
        const nlohmann::json& j = k.material[key];
        return j.is_array() ? j.at(c).get<float>() : j.get<float>();
    };
    for (std::size_t i = 0; i < v.size(); ++i) {
        const std::size_t c = i % std::size_t(comps);
        v[i] = component("offset", c) + component("scale", c) * v[i];
    }
    return v;
}

}  // namespace

// The property: every number `lvst export` prints for a kind is measured on the bytes the file
// holds (a decoder reading the file gets the same RMSE and largest error; agreement 1e-6, float
// sums in a different order), and auto takes the fewest bits whose renders keep
// kKindRenderPsnr: the chosen format keeps it (or is the last candidate) and every format with
// fewer bits it measured did not.
TEST_CASE(
    "ktx2 export: reported errors are the files' and auto takes the fewest bits that render "
    "within its bound") {
    for (const BrdfModel brdf : {BrdfModel::Diffuse, BrdfModel::Lafortune}) {
        const Material m = test_asset::smooth_material(30, 22, brdf);
        const MaterialKtx2 out = export_material_ktx2(m, Compression::Auto);
        REQUIRE(out.files.size() == plane_kinds(brdf).size());
        REQUIRE(out.levels == 5);  // 30x22: 30, 15, 7, 3, 1
        const std::vector<float> slices = gl::pack_layer_slices(m);
        const int spl = gl::slices_per_layer(brdf);
        std::size_t gpu = 0;
        for (std::size_t i = 0; i < out.files.size(); ++i) {
            const KindExport& kind = out.kinds[i];
            const PlaneKindInfo& info = plane_kind_info(kind.kind);
            INFO(info.name << " in " << format_info(kind.format).name);
            const test_asset::Ktx2View k = test_asset::view_ktx2(out.files[i]);
            REQUIRE(out.names[i] == info.file);
            REQUIRE(k.layers == std::uint32_t(m.layer_count()));
            REQUIRE(k.level_count == 5);
            CHECK(k.material["kind"] == std::string(info.name));
            CHECK(k.material["format"] == std::string(format_info(kind.format).name));
            double sum = 0, worst = 0;
            std::size_t count = 0;
            for (int l = 0; l < m.layer_count(); ++l) {
                const std::vector<float> want =
                    kind_texels(kind.kind, slices.data(), m.texel_count(), spl, l);
                const std::vector<float> got = decoded(k, 0, l, info.components);
                REQUIRE(got.size() == want.size());
                for (std::size_t t = 0; t < got.size(); ++t) {
                    const double e = double(got[t]) - double(want[t]);
                    sum += e * e;
                    worst = std::max(worst, std::abs(e));
                }
                count += got.size();
            }
            const double rmse = std::sqrt(sum / double(count));
            CHECK(std::abs(rmse - kind.chosen.rmse) <= 1e-6);
            CHECK(std::abs(worst - kind.chosen.max_error) <= 1e-6);
            const std::span<const GpuFormat> candidates =
                candidate_formats(kind.kind, Compression::Auto);
            const bool last = kind.format == candidates.back();
            CHECK((kind.chosen.render_psnr >= kKindRenderPsnr || last));
            for (const FormatMeasurement& f : kind.measured) {
                INFO("measured " << format_info(f.format).name << ": " << f.render_psnr << " dB");
                CHECK(f.within == (f.render_psnr >= kKindRenderPsnr));
                if (bits_per_texel(f.format) < bits_per_texel(kind.format)) CHECK_FALSE(f.within);
            }
            gpu += kind.level_bytes;
        }
        // Fewer bytes than the runtime's RGBA16F layer array of the same levels.
        CHECK(gpu < out.runtime_half_bytes);
    }
}

// The property: the levels are the runtime's own (build_layer_mips: each layer averaged
// weighted by what is seen of it from above), not plain averages. Checked with half floats,
// whose only difference from the runtime's RGBA16F upload is rounding to half (2^-11 relative).
TEST_CASE("ktx2 export: mip levels are the runtime's coverage-keeping levels") {
    const Material m = test_asset::smooth_material(20, 12, BrdfModel::Diffuse);
    const MaterialKtx2 out = export_material_ktx2(m, Compression::None);
    const int spl = gl::slices_per_layer(m.brdf);
    const int stack[] = {m.layer_count()};
    const std::vector<gl::LayerSliceLevel> levels =
        gl::build_layer_mips({m.width, m.height, gl::pack_layer_slices(m)}, spl, stack);
    REQUIRE(out.levels == int(levels.size()));
    for (std::size_t i = 0; i < out.files.size(); ++i) {
        const PlaneKindInfo& info = plane_kind_info(out.kinds[i].kind);
        const test_asset::Ktx2View k = test_asset::view_ktx2(out.files[i]);
        CHECK(format_info(format_of(k.vk_format)).is_float);
        for (int level = 1; level < out.levels; ++level)
            for (int l = 0; l < m.layer_count(); ++l) {
                const gl::LayerSliceLevel& lv = levels[std::size_t(level)];
                const std::vector<float> want =
                    kind_texels(out.kinds[i].kind, lv.rgba.data(), lv.texel_count(), spl, l);
                const std::vector<float> got = decoded(k, level, l, info.components);
                for (std::size_t t = 0; t < want.size(); ++t)
                    REQUIRE(got[t] == round_to_half(want[t]));
            }
    }
    // Plain 2x2 averages of a layer under a partly transparent one differ from those levels,
    // so the check above tells the two apart.
    const gl::LayerSliceLevel& l0 = levels[0];
    const gl::LayerSliceLevel& l1 = levels[1];
    const std::vector<float> kd0 =
        kind_texels(PlaneKind::Colour, l0.rgba.data(), l0.texel_count(), spl, 1);
    const std::vector<float> kd1 =
        kind_texels(PlaneKind::Colour, l1.rgba.data(), l1.texel_count(), spl, 1);
    double largest = 0;
    for (int y = 0; y < l1.height; ++y)
        for (int x = 0; x < l1.width; ++x) {
            const auto at = [&](int xx, int yy) {
                return kd0[std::size_t(yy * l0.width + xx) * 3];
            };
            const float plain = 0.25f * (at(2 * x, 2 * y) + at(2 * x + 1, 2 * y) +
                                         at(2 * x, 2 * y + 1) + at(2 * x + 1, 2 * y + 1));
            largest =
                std::max(largest, double(std::abs(plain - kd1[std::size_t(y * l1.width + x) * 3])));
        }
    CHECK(largest > 1e-3);
}

TEST_CASE("ktx2 export: forced compressions write their formats") {
    const Material m = test_asset::smooth_material(13, 9, BrdfModel::Diffuse, 3);
    const auto formats = [&](Compression c) {
        std::vector<std::string> names;
        for (const KindExport& k : export_material_ktx2(m, c).kinds)
            names.emplace_back(format_info(k.format).name);
        return names;
    };
    using V = std::vector<std::string>;
    CHECK(formats(Compression::Bc) == V{"bc1", "bc4", "bc5", "bc4"});
    CHECK(formats(Compression::Unorm8) == V{"rgba8", "r8", "rg8", "r8"});
    CHECK(formats(Compression::None) == V{"rgba16f", "r16f", "rg16f", "r16f"});
    CHECK(formats(Compression::Astc6x6) == V{"astc6x6", "astc6x6", "astc6x6", "astc6x6"});
    CHECK(compression_from_name("astc8x8") == Compression::Astc8x8);
    CHECK_FALSE(compression_from_name("bc7"));
}

// The property: decoded_material() (what `lvst export` renders and evaluates on the data set)
// reads each layer's texels from where its extent lies in the arrays. Checked on a capture
// window whose layers reach beyond it by different amounts: with half floats every value comes
// back as its half-float rounding, exactly (and every file lists the extents); with BC the
// material stays valid.
TEST_CASE("ktx2 export: the decoded material is what the files hold, layer extents included") {
    const float heights[] = {2.f, 1.f, 0.f};
    const TexelRect extents[] = {{-3, -2, 15, 12}, {-1, -1, 11, 10}, {0, 0, 9, 8}};
    Material m = Material::create(9, 8, BrdfModel::Diffuse, heights, false, extents);
    for (std::size_t l = 0; l < m.layers.size(); ++l) {
        Layer& layer = m.layers[l];
        const TexelRect& e = layer.extent;
        for (int y = 0; y < e.height; ++y)
            for (int x = 0; x < e.width; ++x) {
                const std::size_t t = std::size_t(y * e.width + x);
                const float wx = float(x + e.x), wy = float(y + e.y);  // window coordinates
                layer.plane(Channel::KdR)[t] = 0.3f + 0.02f * wx + 0.1f * float(l);
                layer.plane(Channel::KdG)[t] = 0.3f + 0.03f * wy;
                layer.plane(Channel::Ld)[t] = 0.01f * (wx + 4.f) * (wy + 3.f);
                layer.plane(Channel::Nx)[t] = 0.02f * wx;
                if (l + 1 < m.layers.size()) layer.plane(Channel::A)[t] = 0.5f + 0.03f * wy;
            }
    }
    REQUIRE(material_problem(m).empty());
    const MaterialKtx2 none = export_material_ktx2(m, Compression::None);
    CHECK(none.width == 15);
    CHECK(none.height == 12);
    // Every file names each layer's own extent, so that any one of them describes the stack.
    for (const std::vector<std::uint8_t>& file : none.files)
        CHECK(test_asset::view_ktx2(file).material["layer_extents"] ==
              nlohmann::json::parse("[[-3,-2,15,12],[-1,-1,11,10],[0,0,9,8]]"));
    const Material back = decoded_material(m, none);
    for (std::size_t l = 0; l < m.layers.size(); ++l)
        for (int c = 0; c < m.channels(); ++c) {
            const auto want = m.layers[l].plane(Channel(c));
            const auto got = back.layers[l].plane(Channel(c));
            REQUIRE(got.size() == want.size());
            for (std::size_t t = 0; t < want.size(); ++t) REQUIRE(got[t] == round_to_half(want[t]));
        }
    const Material bc = decoded_material(m, export_material_ktx2(m, Compression::Bc));
    CHECK(material_problem(bc).empty());
}
