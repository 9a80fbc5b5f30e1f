// Decoding: exact sRGB/linear values, division by Li, SampleStore agreeing with
// load_sample_linear, its memory bound, and the image writers' round trips.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <string_view>

#include <Imath/half.h>

#include <lvst/io/progress.hpp>
#include <lvst/runtime/color.hpp>

#include "test_dataset_common.hpp"

using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;
using namespace lvst::fit::test;

namespace {

// A data set of the single image `file` (w x h) in `root`, for decoding one written file.
BtfDataset single_file_set(const fs::path& root, const std::string& file, int w, int h,
                           ColorSpace space) {
    BtfDataset set;
    set.root = root;
    set.width = w;
    set.height = h;
    set.color_space = space;
    BtfSample s;
    s.file = file;
    set.samples.push_back(s);
    return set;
}

// A manifest set of `n` code PNGs of w x h with the given colour space and Li = 1, 2, 3, ...
BtfDataset write_code_set(const fs::path& root, int w, int h, int n, ColorSpace space) {
    BtfDataset set;
    set.root = root;
    set.width = w;
    set.height = h;
    set.color_space = space;
    for (int k = 0; k < n; ++k) {
        BtfSample s = sample(15.f + static_cast<float>(k % 5) * 15.f, static_cast<float>(k) * 7.f,
                             30.f, 90.f);
        s.file = numbered("s", static_cast<std::size_t>(k), ".png");
        s.incident_radiance = static_cast<float>(k + 1);
        write_code_png(root / s.file, w, h, k);
        set.samples.push_back(s);
    }
    write_manifest(set);
    return open_dataset(root);
}

}  // namespace

TEST_CASE("sRGB 8-bit samples decode exactly through the sRGB table", "[dataset][decode]") {
    const fs::path root = scratch("decode_srgb");
    // 16x16 pixels x 3 channels of distinct-ish codes spread over 0..255.
    const BtfDataset set = write_code_set(root, 16, 16, 1, ColorSpace::Srgb);
    const RgbImage img = load_sample_linear(set, 0);
    REQUIRE(img.width == 16);
    REQUIRE(img.height == 16);
    const float* table = srgb8_to_linear_table();
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 3; ++c) {
                // Li = 1: exactly the table entry (1/1 = 1 exactly).
                REQUIRE(img.pixel(x, y)[c] == table[code(0, x, y, c)]);
            }
    // And the table is the IEC 61966-2-1 decode: tolerance 1e-6 for float pow rounding.
    CHECK(table[0] == 0.f);
    CHECK(table[255] == Approx(1.f).margin(1e-6));
    CHECK(table[10] == Approx(10.f / 255.f / 12.92f).margin(1e-6));
    CHECK(table[128] == Approx(std::pow((128.f / 255.f + 0.055f) / 1.055f, 2.4f)).margin(1e-6));
}

TEST_CASE("linear 8-bit samples decode as code / 255", "[dataset][decode]") {
    const fs::path root = scratch("decode_linear8");
    const BtfDataset set = write_code_set(root, 5, 3, 1, ColorSpace::Linear);
    const RgbImage img = load_sample_linear(set, 0);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
            for (int c = 0; c < 3; ++c)
                REQUIRE(img.pixel(x, y)[c] == static_cast<float>(code(0, x, y, c)) / 255.f);
}

TEST_CASE("decoded samples are divided by their incident radiance Li", "[dataset][decode]") {
    const fs::path root = scratch("decode_li");
    const BtfDataset set = write_code_set(root, 4, 4, 4, ColorSpace::Srgb);
    const float* table = srgb8_to_linear_table();
    for (std::size_t k = 0; k < 4; ++k) {
        const RgbImage img = load_sample_linear(set, k);
        const float li = static_cast<float>(k + 1);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x)
                for (int c = 0; c < 3; ++c) {
                    // Multiplying by 1/Li differs from dividing by Li by at most one rounding
                    // of 1/Li plus one of the product: 2 ulp relative, so 3e-7 relative.
                    const float expected = table[code(static_cast<int>(k), x, y, c)] / li;
                    REQUIRE(img.pixel(x, y)[c] == Approx(expected).epsilon(3e-7).margin(1e-12));
                }
    }
    // Li a power of two: exact.
    const RgbImage two = load_sample_linear(set, 1);
    CHECK(two.pixel(1, 2)[0] == table[code(1, 1, 2, 0)] * 0.5f);
}

TEST_CASE("SampleStore decodes exactly what load_sample_linear returns", "[dataset][store]") {
    SECTION("8-bit sRGB PNG") {
        const fs::path root = scratch("store_png");
        const BtfDataset set = write_code_set(root, 12, 7, 10, ColorSpace::Srgb);
        const SampleStore store = SampleStore::load(set, 2);
        REQUIRE(store.size() == 10);
        REQUIRE(store.width() == 12);
        REQUIRE(store.height() == 7);
        std::vector<float> buf(12 * 7 * 3);
        for (std::size_t k = 0; k < store.size(); ++k) {
            store.decode_linear(k, buf);
            const RgbImage ref = load_sample_linear(set, k);
            REQUIRE(buf == ref.rgb);
            float px[3];
            store.pixel_linear(k, 11, 6, px);
            CHECK(px[0] == ref.pixel(11, 6)[0]);
            CHECK(px[1] == ref.pixel(11, 6)[1]);
            CHECK(px[2] == ref.pixel(11, 6)[2]);
        }
    }
    SECTION("JPEG UBO2003 set") {
        const fs::path root = scratch("store_jpg");
        for (int k = 0; k < 3; ++k)
            write_sample_image(root / ubo2003_file_name(static_cast<std::size_t>(k),
                                                        sample(15.f * k, 0.f, 30.f, 60.f), ".jpg"),
                               ramp(16, 8, k), ColorSpace::Srgb);
        const BtfDataset set = open_dataset(root);
        const SampleStore store = SampleStore::load(set, 1);
        std::vector<float> buf(16 * 8 * 3);
        for (std::size_t k = 0; k < store.size(); ++k) {
            store.decode_linear(k, buf);
            REQUIRE(buf == load_sample_linear(set, k).rgb);
        }
    }
    SECTION("half EXR") {
        const fs::path root = scratch("store_exr");
        BtfDataset set;
        set.root = root;
        set.width = 5;
        set.height = 4;
        set.color_space = ColorSpace::Linear;
        for (int k = 0; k < 3; ++k) {
            BtfSample s = sample(15.f * k, 0.f, 0.f, 0.f);
            s.file = numbered("e", static_cast<std::size_t>(k), ".exr");
            s.incident_radiance = 0.25f * static_cast<float>(k + 1);
            write_sample_image(root / s.file, ramp(5, 4, k), ColorSpace::Linear);
            set.samples.push_back(s);
        }
        write_manifest(set);
        const BtfDataset in = open_dataset(root);
        const SampleStore store = SampleStore::load(in, 2);
        std::vector<float> buf(5 * 4 * 3);
        for (std::size_t k = 0; k < store.size(); ++k) {
            store.decode_linear(k, buf);
            const RgbImage ref = load_sample_linear(in, k);
            REQUIRE(buf == ref.rgb);
            // The values are the written ones rounded to half, divided by Li; tolerance: one
            // half rounding (2^-11 relative) plus the float rounding of the division.
            const RgbImage written = ramp(5, 4, static_cast<int>(k));
            for (std::size_t i = 0; i < buf.size(); ++i)
                REQUIRE(buf[i] ==
                        Approx(written.rgb[i] / in.samples[k].incident_radiance).epsilon(5e-4));
        }
    }
}

TEST_CASE("SampleStore contents do not depend on the thread count", "[dataset][store]") {
    const fs::path root = scratch("store_threads");
    const BtfDataset set = write_code_set(root, 8, 8, 24, ColorSpace::Srgb);
    const SampleStore one = SampleStore::load(set, 1);
    const SampleStore two = SampleStore::load(set, 2);
    std::vector<float> a(8 * 8 * 3), b(8 * 8 * 3);
    for (std::size_t k = 0; k < set.samples.size(); ++k) {
        one.decode_linear(k, a);
        two.decode_linear(k, b);
        REQUIRE(a == b);
    }
}

TEST_CASE("SampleStore keeps 8-bit data at one byte per channel", "[dataset][store]") {
    const fs::path root = scratch("store_bytes");
    const int w = 16, h = 16, n = 20;
    const BtfDataset set = write_code_set(root, w, h, n, ColorSpace::Srgb);
    const SampleStore store = SampleStore::load(set, 2);
    const std::size_t pixels = static_cast<std::size_t>(w) * h * 3 * n;
    // The pixel data itself, plus at most 4 bytes per sample (1/Li) and a fixed 1 KiB.
    CHECK(store.bytes() >= pixels);
    CHECK(store.bytes() <= pixels + 4 * static_cast<std::size_t>(n) + 1024);
}

TEST_CASE("the first corrupt image is the one reported, whatever the thread count",
          "[dataset][store]") {
    const fs::path root = scratch("store_first_bad");
    BtfDataset set = write_code_set(root, 8, 8, 30, ColorSpace::Srgb);
    for (int k : {7, 19, 26}) {
        const fs::path f = root / set.samples[static_cast<std::size_t>(k)].file;
        fs::resize_file(f, fs::file_size(f) / 2);
    }
    for (int threads : {1, 2}) {
        const std::string m = input_error_of([&] { SampleStore::load(set, threads); });
        CHECK(m.find((root / "s7.png").string()) != std::string::npos);
    }
}

TEST_CASE("write_sample_image round-trips PNG, JPEG and EXR", "[dataset][write]") {
    const fs::path root = scratch("write_roundtrip");
    const RgbImage img = ramp(9, 5, 3);
    const float* table = srgb8_to_linear_table();

    SECTION("PNG sRGB: the decoded value is the sRGB code of the written value") {
        write_sample_image(root / "a.png", img, ColorSpace::Srgb);
        const BtfDataset set = single_file_set(root, "a.png", 9, 5, ColorSpace::Srgb);
        const RgbImage back = load_sample_linear(set, 0);
        for (std::size_t i = 0; i < img.rgb.size(); ++i)
            REQUIRE(back.rgb[i] == table[linear_to_srgb8(img.rgb[i])]);
    }
    SECTION("PNG linear: the code is round(v * 255)") {
        write_sample_image(root / "b.png", img, ColorSpace::Linear);
        const BtfDataset set = single_file_set(root, "b.png", 9, 5, ColorSpace::Linear);
        const RgbImage back = load_sample_linear(set, 0);
        for (std::size_t i = 0; i < img.rgb.size(); ++i)
            REQUIRE(back.rgb[i] == static_cast<float>(std::lround(img.rgb[i] * 255.f)) / 255.f);
    }
    SECTION("EXR: half floats, linear") {
        write_sample_image(root / "c.exr", img, ColorSpace::Linear);
        const BtfDataset set = single_file_set(root, "c.exr", 9, 5, ColorSpace::Linear);
        const RgbImage back = load_sample_linear(set, 0);
        for (std::size_t i = 0; i < img.rgb.size(); ++i)
            REQUIRE(back.rgb[i] == static_cast<float>(Imath::half(img.rgb[i])));
    }
    SECTION("JPEG: close to the written colours, channels in RGB order") {
        // A smooth image with very different channels: a swap of R and B would be an error
        // of ~0.7, JPEG's loss on a smooth image stays far below.
        RgbImage smooth(9, 5);
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 9; ++x) {
                smooth.pixel(x, y)[0] = 0.8f;
                smooth.pixel(x, y)[1] = 0.3f + 0.01f * static_cast<float>(x);
                smooth.pixel(x, y)[2] = 0.05f;
            }
        write_sample_image(root / "d.jpg", smooth, ColorSpace::Srgb);
        const BtfDataset set = single_file_set(root, "d.jpg", 9, 5, ColorSpace::Srgb);
        const RgbImage back = load_sample_linear(set, 0);
        // Quality 95 on a smooth image: within 0.03 linear (a few 8-bit codes near 0.8).
        for (std::size_t i = 0; i < smooth.rgb.size(); ++i)
            REQUIRE(back.rgb[i] == Approx(smooth.rgb[i]).margin(0.03));
    }
    // Atomic writes leave no temporary behind.
    for (const auto& e : fs::directory_iterator(root))
        CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
}

TEST_CASE("write_sample_image replaces an existing file and creates view folders",
          "[dataset][write]") {
    const fs::path root = scratch("write_replace");
    const fs::path file = root / "tv030_pv060" / "00001 tl000 pl000 tv030 pv060.png";
    write_sample_image(file, ramp(4, 4, 0), ColorSpace::Srgb);
    write_sample_image(file, ramp(4, 4, 5), ColorSpace::Srgb);
    const BtfDataset set = open_dataset(root);
    const RgbImage back = load_sample_linear(set, 0);
    CHECK(back.pixel(0, 0)[0] ==
          srgb8_to_linear_table()[linear_to_srgb8(ramp(4, 4, 5).pixel(0, 0)[0])]);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(file.parent_path())) ++files;
    CHECK(files == 1);
}

namespace {

// Records what a loader reports.
class RecordingProgress final : public Progress {
public:
    void begin(std::string_view stage, double total) override {
        stages.emplace_back(stage);
        totals.push_back(total);
    }
    void update(double done) override { last_done = std::max(last_done, done); }
    void end(std::string_view) override { ++ends; }
    void note(std::string_view) override {}
    std::vector<std::string> stages;
    std::vector<double> totals;
    double last_done = 0;
    int ends = 0;
};

}  // namespace

TEST_CASE("opening and loading report progress over all images", "[dataset][store]") {
    const fs::path root = scratch("store_progress");
    write_code_set(root, 4, 4, 9, ColorSpace::Srgb);
    RecordingProgress p;
    const BtfDataset set = open_dataset(root, {}, &p);
    const SampleStore store = SampleStore::load(set, 2, &p);
    REQUIRE(p.stages.size() == 2);
    CHECK(p.totals == std::vector<double>{9.0, 9.0});
    CHECK(p.last_done == 9.0);
    CHECK(p.ends == 2);
}

TEST_CASE("without the header pass a wrong-sized image is still caught when decoded",
          "[dataset][store]") {
    const fs::path root = scratch("store_no_header_check");
    write_code_png(root / "00000 tl000 pl000 tv000 pv000.png", 8, 8, 0);
    const fs::path bad = root / "00001 tl015 pl000 tv000 pv000.png";
    write_code_png(bad, 7, 8, 1);
    const BtfDataset set = open_dataset(root, {.check_image_sizes = false, .threads = 1});
    CHECK(set.width == 8);
    const std::string m = input_error_of([&] { SampleStore::load(set, 2); });
    CHECK(m.find(bad.string()) != std::string::npos);
    CHECK(m.find("7x8") != std::string::npos);
}
