#pragma once
// Helpers for the data set tests: scratch folders under LVST_TEST_TMP and tiny images written
// with known 8-bit codes, so that decoded values can be checked exactly.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <catch2/catch.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/image.hpp>

namespace lvst::fit::test {
using namespace lvst::btf;

namespace fs = std::filesystem;

// A fresh, empty folder LVST_TEST_TMP/dataset/<name>.
inline fs::path scratch(const std::string& name) {
    const fs::path dir = fs::path(LVST_TEST_TMP) / "dataset" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// The 8-bit code of channel c of pixel (x, y) in sample `k`: distinct across pixels, channels
// and samples, and covering the whole 0..255 range on a few images.
inline std::uint8_t code(int k, int x, int y, int c) {
    return static_cast<std::uint8_t>((k * 37 + x * 11 + y * 23 + c * 85) & 0xFF);
}

// Writes an 8-bit RGB PNG with the codes above, straight through OpenImageIO (no colour
// conversion), so the test knows the exact stored codes.
inline void write_code_png(const fs::path& file, int w, int h, int k) {
    fs::create_directories(file.parent_path());
    std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                px[(static_cast<std::size_t>(y) * w + x) * 3 + c] = code(k, x, y, c);
    auto out = OIIO::ImageOutput::create(file.string());
    REQUIRE(out);
    REQUIRE(out->open(file.string(), OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::UINT8)));
    REQUIRE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
    REQUIRE(out->close());
}

// "<prefix><k><ext>", built by appending: GCC 12 warns falsely (-Wrestrict, bug 105329) about
// `"literal" + std::to_string(k)`.
inline std::string numbered(const char* prefix, std::size_t k, const char* ext) {
    std::string name = prefix;
    name += std::to_string(k);
    name += ext;
    return name;
}

// A sample with the given integer angles.
inline BtfSample sample(float lt, float lp, float vt, float vp) {
    BtfSample s;
    s.light_theta = lt;
    s.light_phi = lp;
    s.view_theta = vt;
    s.view_phi = vp;
    return s;
}

// A smooth linear test image (values in (0, 1)).
inline RgbImage ramp(int w, int h, int k) {
    RgbImage img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                img.pixel(x, y)[c] =
                    0.02f + 0.96f * static_cast<float>((x + 2 * y + 3 * c + k) % 17) / 16.f;
    return img;
}

// Runs `f`, requires an InputError, and returns its message.
template <class F>
std::string input_error_of(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    FAIL("expected an InputError");
    return {};
}

}  // namespace lvst::fit::test
