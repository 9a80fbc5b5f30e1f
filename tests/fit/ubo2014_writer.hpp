#pragma once
// A writer for the UBO2014 DFMF `.btf` container, written from the format description (not from
// the reader) so that the tests check the reader against an independent encoding. It can also
// write deliberately inconsistent files (overridden sizes, unknown scalar size).
#include <Imath/half.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace lvst::test {

struct Ubo2014Spec {
    int width = 6, height = 5;
    std::vector<std::pair<float, float>> views;   // (theta, phi) radians
    std::vector<std::pair<float, float>> lights;  // (theta, phi) radians, the same for each view
    bool rotations = false;
    std::uint32_t meta_version = 4;
    std::uint32_t meta_padding = 0;  // extra bytes inside the meta block (readers must skip)
    bool cosine = false;
    std::int32_t color_model = 0;
    int scalar_size = 4;              // 2, 4 or 8 (anything else for the rejection tests)
    std::array<int, 3> ranks{2, 3, 2};
    std::array<std::vector<float>, 3> u, sxv;  // rows x rank, texels x rank (row-major)
    // For inconsistent files: values written instead of the true ones when >= 0.
    std::int64_t rows_override = -1, cols_override = -1;
    std::int64_t second_view_lights_override = -1;

    std::size_t rows() const { return views.size() * lights.size(); }
    std::size_t cols() const { return static_cast<std::size_t>(width) * height; }
};

// The value a factor has once stored with `scalar_size` bytes.
inline float stored(float v, int scalar_size) {
    if (scalar_size == 2) return static_cast<float>(Imath::half(v));
    return v;
}

// Fills u and sxv with reproducible random factors: rgb (model 0) in a positive range, or
// log-luminance and chroma ratios of plausible size (model 11).
inline void fill_random_factors(Ubo2014Spec& s, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> pos(0.1f, 0.6f), sym(-0.3f, 0.3f);
    for (int c = 0; c < 3; ++c) {
        const auto k = static_cast<std::size_t>(s.ranks[c]);
        s.u[c].resize(s.rows() * k);
        s.sxv[c].resize(s.cols() * k);
        const bool positive = s.color_model == 0;
        for (float& x : s.u[c]) x = positive ? pos(rng) : sym(rng);
        for (float& x : s.sxv[c]) x = positive ? pos(rng) : sym(rng);
        if (s.color_model == 11 && c == 0)  // Y' = log(Y + eps) around log(0.3)
            for (std::size_t i = 0; i < s.cols(); ++i) s.sxv[c][i * k] = -1.2f + sym(rng);
        if (s.color_model == 11 && c == 0)
            for (std::size_t r = 0; r < s.rows(); ++r) s.u[c][r * k] = 1.f;
    }
}

class ByteWriter {
public:
    std::vector<unsigned char> bytes;
    template <class T>
    void put(T v) {
        unsigned char b[sizeof v];
        std::memcpy(b, &v, sizeof v);
        bytes.insert(bytes.end(), b, b + sizeof v);
    }
    void put_chars(const std::string& s, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) bytes.push_back(i < s.size() ? s[i] : '\0');
    }
    void put_scalar(float v, int size) {
        if (size == 2) {
            put(Imath::half(v).bits());
        } else if (size == 8) {
            put(static_cast<double>(v));
        } else if (size == 4) {
            put(v);
        } else {  // an unknown size: write that many bytes so only the size field is wrong
            for (int i = 0; i < size; ++i) bytes.push_back(0);
        }
    }
};

inline std::vector<unsigned char> ubo2014_bytes(const Ubo2014Spec& s) {
    ByteWriter w;
    w.put_chars(s.rotations ? "!DFMF08FCR" : "!DFMF08FC", s.rotations ? 10 : 9);
    // Meta block; its size counts from the size field itself.
    const std::size_t meta_start = w.bytes.size();
    w.put<std::uint32_t>(0);
    w.put<std::uint32_t>(s.meta_version);
    w.put_chars("test setup", 80);
    w.put_chars("test sensor", 80);
    w.put_chars("test light", 80);
    w.put<float>(10.f);
    for (int i = 0; i < 3; ++i) w.put<float>(1.f);
    if (s.meta_version > 1) w.put<std::uint32_t>(s.cosine ? 1 : 0);
    if (s.meta_version > 2) {
        const std::string xml = "<btf/>";
        w.put<std::uint32_t>(static_cast<std::uint32_t>(xml.size()));
        w.put_chars(xml, xml.size());
    }
    if (s.meta_version > 3) {
        w.put<std::uint32_t>(3);
        for (const char* name : {"Y", "U", "V"}) {
            w.put<std::uint32_t>(1);
            w.put_chars(name, 1);
        }
    }
    for (std::uint32_t i = 0; i < s.meta_padding; ++i) w.bytes.push_back(0xAB);
    const auto meta_size = static_cast<std::uint32_t>(w.bytes.size() - meta_start);
    std::memcpy(w.bytes.data() + meta_start, &meta_size, 4);
    // Sampling.
    w.put<std::uint32_t>(static_cast<std::uint32_t>(s.views.size()));
    for (std::size_t v = 0; v < s.views.size(); ++v) {
        w.put<float>(s.views[v].first);
        w.put<float>(s.views[v].second);
        std::size_t nl = s.lights.size();
        if (v == 1 && s.second_view_lights_override >= 0)
            nl = static_cast<std::size_t>(s.second_view_lights_override);
        w.put<std::uint32_t>(static_cast<std::uint32_t>(nl));
        for (std::size_t l = 0; l < nl; ++l) {
            const auto& d = s.lights[l % s.lights.size()];
            w.put<float>(d.first);
            w.put<float>(d.second);
        }
    }
    w.put<std::uint32_t>(static_cast<std::uint32_t>(s.width));
    w.put<std::uint32_t>(static_cast<std::uint32_t>(s.height));
    if (s.rotations) {
        w.put<std::uint32_t>(2);
        for (int i = 0; i < 18; ++i) w.put<float>(i % 4 == 0 ? 1.f : 0.f);
    }
    // DFMF header.
    const int k_max = std::max({s.ranks[0], s.ranks[1], s.ranks[2]});
    w.put<std::uint32_t>(static_cast<std::uint32_t>(k_max));
    w.put<std::int32_t>(s.color_model);
    for (int i = 0; i < 3; ++i) w.put<float>(0.f);
    for (int i = 0; i < 9; ++i) w.put<float>(i % 4 == 0 ? 1.f : 0.f);
    for (int c = 0; c < 3; ++c) {
        const auto k = static_cast<std::size_t>(s.ranks[c]);
        w.put<std::uint8_t>(static_cast<std::uint8_t>(s.scalar_size));
        w.put<std::uint32_t>(static_cast<std::uint32_t>(k));
        w.put<std::uint32_t>(static_cast<std::uint32_t>(s.rows_override >= 0 ? s.rows_override
                                                                               : s.rows()));
        w.put<std::uint32_t>(static_cast<std::uint32_t>(s.cols_override >= 0 ? s.cols_override
                                                                               : s.cols()));
        for (std::size_t i = 0; i < k; ++i) w.put_scalar(1.f, s.scalar_size);  // S: unused
        for (float x : s.u[c]) w.put_scalar(x, s.scalar_size);
        for (float x : s.sxv[c]) w.put_scalar(x, s.scalar_size);
    }
    return w.bytes;
}

inline void write_bytes(const std::filesystem::path& file, const std::vector<unsigned char>& b) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

inline void write_ubo2014(const std::filesystem::path& file, const Ubo2014Spec& s) {
    write_bytes(file, ubo2014_bytes(s));
}

}  // namespace lvst::test
