#pragma once
// Materials, a minimal KTX2 level reader and a GLB chunk splitter for the lvst::asset tests.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/runtime/material.hpp>

namespace lvst::test_asset {

// A material with smoothly varying planes (what fitted and synthesized planes mostly are,
// within a few texels) and a little texel-to-texel variation; width and height not multiples
// of any block size. Top layers partly transparent, the bottom opaque.
inline Material smooth_material(int width, int height, BrdfModel brdf, int layers = 4) {
    std::vector<float> heights;
    for (int l = 0; l < layers; ++l) heights.push_back(float(layers - 1 - l));
    Material m = Material::create(width, height, brdf, heights, false);
    for (int l = 0; l < layers; ++l) {
        Layer& layer = m.layers[std::size_t(l)];
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const std::size_t t = std::size_t(y) * std::size_t(width) + std::size_t(x);
                const float u = float(x) / float(width), v = float(y) / float(height);
                const float wiggle = 0.02f * float((x * 7 + y * 13 + l * 5) % 5 - 2);
                layer.plane(Channel::KdR)[t] = 0.5f + 0.35f * std::sin(6.f * u + float(l)) + wiggle;
                layer.plane(Channel::KdG)[t] = 0.4f + 0.3f * std::cos(5.f * v + float(l));
                layer.plane(Channel::KdB)[t] = 0.3f + 0.2f * std::sin(4.f * (u + v));
                layer.plane(Channel::A)[t] =
                    l + 1 == layers ? 0.f : 0.55f + 0.4f * std::sin(3.f * u - 2.f * v + float(l));
                layer.plane(Channel::Ld)[t] = 0.15f + 0.1f * std::cos(4.f * u * v + float(l));
                layer.plane(Channel::Nx)[t] = 0.3f * std::sin(5.f * v + float(l)) + wiggle;
                layer.plane(Channel::Ny)[t] = 0.25f * std::cos(4.f * u);
                if (brdf == BrdfModel::Lafortune) {
                    layer.plane(Channel::KsR)[t] = 0.2f + 0.1f * u;
                    layer.plane(Channel::KsG)[t] = 0.2f + 0.1f * v;
                    layer.plane(Channel::KsB)[t] = 0.2f;
                    layer.plane(Channel::Cx)[t] = -0.8f - 0.1f * u;
                    layer.plane(Channel::Cy)[t] = -0.8f;
                    layer.plane(Channel::Cz)[t] = 0.9f;
                    layer.plane(Channel::K)[t] = 10.f + 200.f * u * v;
                }
            }
    }
    return m;
}

// What a KTX2 file holds, read from the byte offsets of the KTX 2.0 specification (header,
// level index, key/value data); no check beyond bounds: the tests compare what they read.
struct Ktx2View {
    std::uint32_t vk_format = 0, type_size = 0, width = 0, height = 0, depth = 0, layers = 0,
                  faces = 0, level_count = 0, supercompression = 0;
    std::vector<std::span<const std::uint8_t>> levels;
    std::vector<std::uint64_t> level_offsets;
    std::vector<std::string> keys;  // in file order
    nlohmann::json material;        // LVSTmaterial
};

inline std::uint64_t read_le(std::span<const std::uint8_t> b, std::size_t at, int bytes) {
    if (at + std::size_t(bytes) > b.size()) throw std::runtime_error("KTX2 read past the end");
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= std::uint64_t(b[at + std::size_t(i)]) << (8 * i);
    return v;
}

inline Ktx2View view_ktx2(std::span<const std::uint8_t> b) {
    Ktx2View k;
    const auto u32 = [&](std::size_t at) { return std::uint32_t(read_le(b, at, 4)); };
    k.vk_format = u32(12);
    k.type_size = u32(16);
    k.width = u32(20);
    k.height = u32(24);
    k.depth = u32(28);
    k.layers = u32(32);
    k.faces = u32(36);
    k.level_count = u32(40);
    k.supercompression = u32(44);
    for (std::uint32_t l = 0; l < k.level_count; ++l) {
        const std::uint64_t offset = read_le(b, 80 + 24 * l, 8),
                            length = read_le(b, 88 + 24 * l, 8);
        if (offset + length > b.size()) throw std::runtime_error("KTX2 level past the end");
        k.level_offsets.push_back(offset);
        k.levels.push_back(b.subspan(std::size_t(offset), std::size_t(length)));
    }
    const std::size_t kvd = u32(56), kvd_end = kvd + u32(60);
    for (std::size_t at = kvd; at < kvd_end;) {
        const std::uint32_t length = u32(at);
        const auto* p = reinterpret_cast<const char*>(b.data() + at + 4);
        const std::string key(p);
        k.keys.push_back(key);
        if (key == "LVSTmaterial")
            k.material = nlohmann::json::parse(std::string(p + key.size() + 1));
        at += 4 + (length + 3) / 4 * 4;
    }
    return k;
}

// A binary glTF split into its JSON chunk and its binary chunk (glTF 2.0, 4.4: a 12-byte
// header, then chunks of length, type and data), and joined again with the lengths recomputed:
// the tests edit the JSON of an asset and read its buffer views.
struct GlbParts {
    nlohmann::json json;
    std::vector<std::uint8_t> bin;  // the BIN chunk's data, padding included
};

inline GlbParts split_glb(std::span<const std::uint8_t> b) {
    if (read_le(b, 0, 4) != 0x46546C67u) throw std::runtime_error("no GLB magic");
    const std::size_t json_length = std::size_t(read_le(b, 12, 4));
    if (20 + json_length > b.size()) throw std::runtime_error("GLB JSON chunk past the end");
    GlbParts p;
    p.json = nlohmann::json::parse(std::string(b.begin() + 20, b.begin() + 20 + json_length));
    const std::size_t at = 20 + json_length;
    if (at < b.size()) {
        const std::size_t bin_length = std::size_t(read_le(b, at, 4));
        if (at + 8 + bin_length > b.size()) throw std::runtime_error("GLB BIN chunk past the end");
        p.bin.assign(b.begin() + std::ptrdiff_t(at + 8),
                     b.begin() + std::ptrdiff_t(at + 8 + bin_length));
    }
    return p;
}

inline std::vector<std::uint8_t> join_glb(const GlbParts& p) {
    std::string json = p.json.dump();
    while (json.size() % 4) json.push_back(' ');
    std::vector<std::uint8_t> out;
    const auto u32 = [&](std::size_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(v >> (8 * i)));
    };
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2);
    u32(12 + 8 + json.size() + (p.bin.empty() ? 0 : 8 + p.bin.size()));
    u32(json.size());
    out.insert(out.end(), {'J', 'S', 'O', 'N'});
    out.insert(out.end(), json.begin(), json.end());
    if (!p.bin.empty()) {
        u32(p.bin.size());
        out.insert(out.end(), {'B', 'I', 'N', 0});
        out.insert(out.end(), p.bin.begin(), p.bin.end());
    }
    return out;
}

// The floats of accessor `index` of a GLB's JSON (FLOAT components, tightly packed).
inline std::vector<float> accessor_floats(const GlbParts& p, int index) {
    const nlohmann::json& a = p.json["accessors"][std::size_t(index)];
    const nlohmann::json& v = p.json["bufferViews"][std::size_t(int(a["bufferView"]))];
    if (a["componentType"] != 5126) throw std::runtime_error("not a float accessor");
    const std::map<std::string, std::size_t> sizes{
        {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}};
    const std::size_t n = std::size_t(a["count"]) * sizes.at(std::string(a["type"]));
    const std::size_t at =
        v.value("byteOffset", std::size_t(0)) + a.value("byteOffset", std::size_t(0));
    if (at + 4 * n > p.bin.size()) throw std::runtime_error("accessor past the BIN chunk");
    std::vector<float> out(n);
    std::memcpy(out.data(), p.bin.data() + at, 4 * n);
    return out;
}

}  // namespace lvst::test_asset
