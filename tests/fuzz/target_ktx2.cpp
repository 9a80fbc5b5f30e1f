// decode_ktx2() (lvst/asset/ktx2_file.hpp) on arbitrary bytes, and the block decoders
// (block_codec.hpp) on the base level of what it accepts, as the glTF reader runs them on a
// KTX2 file it is given. The contract: Ktx2Error for anything refused, never another exception
// or a crash; an accepted texture has levels of the lengths its format and size give, encodes
// again (encode_ktx2) to a file that decodes to the same texture, and its base level decodes
// to width * height texels of every layer.
#include <algorithm>

#include <lvst/asset/block_codec.hpp>
#include <lvst/asset/ktx2_file.hpp>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "ktx2";

namespace {

bool same(const asset::Ktx2Texture& a, const asset::Ktx2Texture& b) {
    auto ka = a.key_values, kb = b.key_values;
    std::sort(ka.begin(), ka.end());  // the writer sorts; a file need not have
    std::sort(kb.begin(), kb.end());
    return a.format == b.format && a.width == b.width && a.height == b.height &&
           a.layers == b.layers && a.colour == b.colour && a.levels == b.levels && ka == kb;
}

asset::Ktx2Texture seed_texture(asset::GpuFormat f, int width, int height, int layers,
                                int levels) {
    asset::Ktx2Texture t;
    t.format = f;
    t.width = width;
    t.height = height;
    t.layers = layers;
    t.colour = f == asset::GpuFormat::BC1;
    std::uint8_t next = 1;
    for (int l = 0; l < levels; ++l) {
        std::vector<std::uint8_t> bytes(asset::image_bytes(f, std::max(1, width >> l),
                                                           std::max(1, height >> l)) *
                                        std::size_t(layers));
        for (auto& b : bytes) b = next = std::uint8_t(next * 73 + 41);
        // Half floats: keep the values finite and small (exponent bits clear in every second
        // byte), as a plane's are.
        if (!asset::format_info(f).is_compressed && asset::format_info(f).is_float)
            for (std::size_t i = 1; i < bytes.size(); i += 2) bytes[i] &= 0x3B;
        t.levels.push_back(std::move(bytes));
    }
    t.key_values = {{"KTXorientation", "rd"}, {"LVSTmaterial", "{\"kind\":\"colour\"}"}};
    return t;
}

}  // namespace

void prepare(const std::filesystem::path& /*scratch*/) {}

bool run_one(std::span<const std::uint8_t> input) {
    asset::Ktx2Texture t;
    try {
        t = asset::decode_ktx2(input);
    } catch (const asset::Ktx2Error&) {
        return false;
    }
    const asset::GpuFormatInfo& info = asset::format_info(t.format);
    for (std::size_t l = 0; l < t.levels.size(); ++l) {
        const int w = std::max(1, t.width >> l), h = std::max(1, t.height >> l);
        if (t.levels[l].size() != asset::image_bytes(t.format, w, h) * std::size_t(t.layers))
            finding("an accepted level has the wrong length");
    }
    // A value may hold NUL bytes (the specification allows binary values; the writer does not
    // write them): re-encoding is checked where it can be.
    const bool text_values = std::none_of(t.key_values.begin(), t.key_values.end(), [](auto& kv) {
        return kv.second.find('\0') != std::string::npos;
    });
    if (text_values && !same(asset::decode_ktx2(asset::encode_ktx2(t)), t))
        finding("an accepted texture does not survive encode_ktx2 and decode_ktx2");
    const std::size_t layer_bytes = asset::image_bytes(t.format, t.width, t.height);
    const std::vector<float> texels = asset::decode_image(
        t.format, t.width, t.height, info.components,
        std::span<const std::uint8_t>(t.levels.front()).first(layer_bytes));
    if (texels.size() != std::size_t(t.width) * std::size_t(t.height) * std::size_t(info.components))
        finding("the base level decodes to the wrong number of texels");
    return true;
}

std::vector<Seed> seeds() {
    using asset::GpuFormat;
    std::vector<Seed> out;
    for (const GpuFormat f : {GpuFormat::RGBA16F, GpuFormat::R8, GpuFormat::BC1, GpuFormat::BC5,
                              GpuFormat::Astc6x6}) {
        // 7 x 5: partial blocks; 3 levels of the chain, 2 layers.
        out.push_back({std::string(asset::format_info(f).name) + ".ktx2",
                       asset::encode_ktx2(seed_texture(f, 7, 5, 2, 3))});
    }
    return out;
}

}  // namespace lvst::fuzz
