// Bad data sets are rejected with one InputError that names the file and the problem.
#include <fstream>
#include <string>
#include <utility>

#include <sys/stat.h>

#include "test_dataset_common.hpp"

using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;
using namespace lvst::fit::test;

namespace {

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// Cuts a file to `keep` of its length.
void truncate_file(const fs::path& file, double keep) {
    const auto size = fs::file_size(file);
    fs::resize_file(file, static_cast<std::uintmax_t>(static_cast<double>(size) * keep));
}

// Writes a manifest with the given text.
void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

}  // namespace

TEST_CASE("a truncated JPEG is rejected naming the file, never decoded as grey",
          "[dataset][validation]") {
    const fs::path root = scratch("bad_jpeg");
    write_sample_image(root / "tv000_pv000/00000 tl000 pl000 tv000 pv000.jpg", ramp(32, 32, 0),
                       ColorSpace::Srgb);
    const fs::path bad = root / "tv000_pv000/00001 tl015 pl000 tv000 pv000.jpg";
    write_sample_image(bad, ramp(32, 32, 1), ColorSpace::Srgb);
    truncate_file(bad, 0.6);
    // The header is intact, so opening succeeds; decoding must fail.
    const BtfDataset set = open_dataset(root);
    REQUIRE(set.samples.size() == 2);
    CHECK_NOTHROW(load_sample_linear(set, 0));
    const std::string m1 = input_error_of([&] { load_sample_linear(set, 1); });
    CHECK(contains(m1, bad.string()));
    CHECK(contains(m1, "truncated"));
    const std::string m2 = input_error_of([&] { SampleStore::load(set, 2); });
    CHECK(contains(m2, bad.string()));
}

TEST_CASE("a JPEG with data after its end-of-image marker is rejected like such a PNG",
          "[dataset][validation]") {
    const fs::path root = scratch("jpeg_trailing_junk");
    write_sample_image(root / "tv000_pv000/00000 tl000 pl000 tv000 pv000.jpg", ramp(32, 32, 0),
                       ColorSpace::Srgb);
    const fs::path bad = root / "tv000_pv000/00001 tl015 pl000 tv000 pv000.jpg";
    write_sample_image(bad, ramp(32, 32, 1), ColorSpace::Srgb);
    {
        std::ofstream out(bad, std::ios::binary | std::ios::app);
        out << std::string(1000, 'j');  // decoded before as if it were not there
    }
    const BtfDataset set = open_dataset(root);
    CHECK_NOTHROW(load_sample_linear(set, 0));
    const std::string m = input_error_of([&] { load_sample_linear(set, 1); });
    CHECK(contains(m, bad.string()));
    CHECK(contains(m, "end-of-image"));
    // A few bytes of padding are tolerated, as after a PNG's IEND.
    const fs::path padded = root / "tv000_pv000/00002 tl030 pl000 tv000 pv000.jpg";
    write_sample_image(padded, ramp(32, 32, 2), ColorSpace::Srgb);
    {
        std::ofstream out(padded, std::ios::binary | std::ios::app);
        out << std::string(8, '\0');
    }
    CHECK_NOTHROW(load_sample_linear(open_dataset(root), 2));
}

TEST_CASE("a truncated PNG is rejected naming the file", "[dataset][validation]") {
    const fs::path root = scratch("bad_png");
    write_code_png(root / "00000 tl000 pl000 tv000 pv000.png", 16, 16, 0);
    const fs::path bad = root / "00001 tl015 pl000 tv000 pv000.png";
    write_code_png(bad, 16, 16, 1);
    truncate_file(bad, 0.7);
    const std::string m = input_error_of([&] {
        const BtfDataset set = open_dataset(root);
        SampleStore::load(set, 1);
    });
    CHECK(contains(m, bad.string()));
}

TEST_CASE("a file that is not an image is rejected naming the file", "[dataset][validation]") {
    const fs::path root = scratch("not_image");
    write_code_png(root / "00000 tl000 pl000 tv000 pv000.png", 4, 4, 0);
    const fs::path bad = root / "00001 tl015 pl000 tv000 pv000.png";
    write_text(bad, "this is not a PNG at all");
    const std::string m = input_error_of([&] { open_dataset(root); });
    CHECK(contains(m, bad.string()));
}

TEST_CASE("images of different sizes are rejected naming the file and both sizes",
          "[dataset][validation]") {
    const fs::path root = scratch("mixed_sizes");
    write_code_png(root / "00000 tl000 pl000 tv000 pv000.png", 8, 8, 0);
    write_code_png(root / "00001 tl015 pl000 tv000 pv000.png", 8, 8, 1);
    const fs::path bad = root / "00002 tl030 pl000 tv000 pv000.png";
    write_code_png(bad, 8, 6, 2);
    const std::string m =
        input_error_of([&] { open_dataset(root, {.check_image_sizes = true, .threads = 2}); });
    CHECK(contains(m, bad.string()));
    CHECK(contains(m, "8x6"));
    CHECK(contains(m, "8x8"));
}

TEST_CASE("a manifest whose size disagrees with the images is rejected", "[dataset][validation]") {
    const fs::path root = scratch("manifest_size");
    write_code_png(root / "a.png", 8, 8, 0);
    write_text(
        root / "btf.json",
        R"({"width": 16, "height": 8, "samples": [{"file": "a.png", "light": [0, 0], "view": [0, 0]}]})");
    const std::string m = input_error_of([&] { open_dataset(root); });
    CHECK(contains(m, (root / "a.png").string()));
    CHECK(contains(m, "16x8"));
}

TEST_CASE("unparsable UBO2003 names are rejected naming the file", "[dataset][validation]") {
    const fs::path root = scratch("bad_name");
    write_code_png(root / "00000 tl000 pl000 tv000 pv000.png", 4, 4, 0);
    const fs::path bad = root / "00001 tl015 pl000 tv000.png";  // no pv
    write_code_png(bad, 4, 4, 1);
    const std::string m = input_error_of([&] { open_dataset(root); });
    CHECK(contains(m, bad.string()));
    CHECK(contains(m, "parse"));
}

TEST_CASE("duplicate direction pairs are rejected naming both files", "[dataset][validation]") {
    SECTION("same angles in two names") {
        const fs::path root = scratch("dup_names");
        const fs::path a = root / "tv030_pv060/00000 tl015 pl090 tv030 pv060.png";
        const fs::path b = root / "tv030_pv060/00007 tl015 pl090 tv030 pv060.png";
        write_code_png(a, 4, 4, 0);
        write_code_png(b, 4, 4, 1);
        const std::string m = input_error_of([&] { open_dataset(root); });
        CHECK(contains(m, a.string()));
        CHECK(contains(m, b.string()));
    }
    SECTION("the same direction spelled differently (phi 360 = phi 0, any phi at the pole)") {
        const fs::path root = scratch("dup_manifest");
        write_code_png(root / "a.png", 4, 4, 0);
        write_code_png(root / "b.png", 4, 4, 1);
        write_text(root / "btf.json", R"({"width": 4, "height": 4, "samples": [
            {"file": "a.png", "light": [0, 0], "view": [30, 0]},
            {"file": "b.png", "light": [0, 90], "view": [30, 360]}]})");
        const std::string m = input_error_of([&] { open_dataset(root); });
        CHECK(contains(m, (root / "a.png").string()));
        CHECK(contains(m, (root / "b.png").string()));
    }
}

TEST_CASE("angles out of range are rejected naming the file", "[dataset][validation]") {
    SECTION("theta 90 in a name") {
        const fs::path root = scratch("angle_name");
        const fs::path bad = root / "00000 tl090 pl000 tv000 pv000.png";
        write_code_png(bad, 4, 4, 0);
        const std::string m = input_error_of([&] { open_dataset(root); });
        CHECK(contains(m, bad.string()));
        CHECK(contains(m, "light theta 90"));
    }
    SECTION("phi beyond 360 in a manifest") {
        const fs::path root = scratch("angle_manifest");
        write_code_png(root / "a.png", 4, 4, 0);
        write_text(
            root / "btf.json",
            R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [10, 0], "view": [20, 400]}]})");
        const std::string m = input_error_of([&] { open_dataset(root); });
        CHECK(contains(m, (root / "a.png").string()));
        CHECK(contains(m, "view phi 400"));
    }
    SECTION("negative theta in a manifest") {
        const fs::path root = scratch("angle_negative");
        write_code_png(root / "a.png", 4, 4, 0);
        write_text(
            root / "btf.json",
            R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [-5, 0], "view": [20, 0]}]})");
        const std::string m = input_error_of([&] { open_dataset(root); });
        CHECK(contains(m, "light theta -5"));
    }
}

TEST_CASE("a malformed manifest is rejected naming the field", "[dataset][validation]") {
    const fs::path root = scratch("bad_manifest");
    write_code_png(root / "a.png", 4, 4, 0);
    const fs::path manifest = root / "btf.json";
    struct Case {
        const char* text;
        const char* expected;
    };
    const Case cases[] = {
        {R"({"width": 4, "height": 4, "samples": [)", "malformed JSON"},
        {R"([1, 2, 3])", "not a JSON object"},
        {R"({"height": 4, "samples": []})", "'width' is missing"},
        {R"({"width": "4", "height": 4, "samples": []})", "'width' must be a positive integer"},
        {R"({"width": 4, "height": 0, "samples": []})", "'height' must be a positive integer"},
        {R"({"width": 4, "height": 4})", "'samples' is missing"},
        {R"({"width": 4, "height": 4, "samples": []})", "'samples' is empty"},
        {R"({"width": 4, "height": 4, "color_space": "rgb", "samples": [{"file": "a.png", "light": [0, 0], "view": [0, 0]}]})",
         "'color_space'"},
        {R"({"width": 4, "height": 4, "tileable": 1, "samples": [{"file": "a.png", "light": [0, 0], "view": [0, 0]}]})",
         "'tileable'"},
        {R"({"width": 4, "height": 4, "samples": [{"light": [0, 0], "view": [0, 0]}]})",
         "'samples[0].file' is missing"},
        {R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [0], "view": [0, 0]}]})",
         "'samples[0].light' must be [theta, phi]"},
        {R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [0, 0]}]})",
         "'samples[0].view' is missing"},
        {R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [0, 0], "view": [0, 0], "Li": 0}]})",
         "'samples[0].Li' must be a positive finite number"},
        {R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [0, 0], "view": [0, 0], "Li": 1e-45}]})",
         "'samples[0].Li' must be a positive finite number"},
        {R"({"width": 4, "height": 4, "samples": [{"file": "a.png", "light": [0, 0], "view": [0, 0], "Li": 1e60}]})",
         "'samples[0].Li' must be a positive finite number"},
        {R"({"width": 4, "height": 4, "samples": [{"file": "a.txt", "light": [0, 0], "view": [0, 0]}]})",
         "'samples[0].file' must name"},
    };
    for (const Case& c : cases) {
        INFO(c.text);
        write_text(manifest, c.text);
        const std::string m = input_error_of([&] { open_dataset(root); });
        CHECK(contains(m, manifest.string()));
        CHECK(contains(m, c.expected));
    }
}

TEST_CASE("a file listed in the manifest but missing is rejected naming it",
          "[dataset][validation]") {
    const fs::path root = scratch("missing_file");
    write_code_png(root / "a.png", 4, 4, 0);
    write_text(root / "btf.json", R"({"width": 4, "height": 4, "samples": [
        {"file": "a.png", "light": [0, 0], "view": [0, 0]},
        {"file": "gone.png", "light": [15, 0], "view": [0, 0]}]})");
    const std::string m = input_error_of([&] { open_dataset(root); });
    CHECK(contains(m, (root / "gone.png").string()));
    CHECK(contains(m, "missing"));
}

TEST_CASE("a folder or a FIFO in place of an image is named as such, not as missing",
          "[dataset][validation]") {
    const fs::path root = scratch("not_a_file");
    write_code_png(root / "a.png", 4, 4, 0);
    fs::create_directories(root / "folder.png");
    REQUIRE(::mkfifo((root / "fifo.png").c_str(), 0600) == 0);
    for (const auto& [name, expected] :
         {std::pair{"folder.png", "is a folder, not an image file"},
          std::pair{"fifo.png", "is not a regular file (a FIFO"}}) {
        write_text(root / "btf.json", std::string(R"({"width": 4, "height": 4, "samples": [
            {"file": "a.png", "light": [0, 0], "view": [0, 0]},
            {"file": ")") + name + R"(", "light": [15, 0], "view": [0, 0]}]})");
        const std::string m = input_error_of([&] { open_dataset(root); });
        INFO(m);
        CHECK(contains(m, (root / name).string()));
        CHECK(contains(m, expected));
        CHECK_FALSE(contains(m, "missing"));
    }
}

TEST_CASE("an empty folder or a missing folder is rejected", "[dataset][validation]") {
    const fs::path root = scratch("empty");
    std::ofstream(root / "notes.txt") << "no images here";
    CHECK(contains(input_error_of([&] { open_dataset(root); }), "empty data set"));
    CHECK(
        contains(input_error_of([&] { open_dataset(root / "nope"); }), "no such data set folder"));
}

TEST_CASE("mixing EXR and 8-bit images in one data set is rejected", "[dataset][validation]") {
    const fs::path root = scratch("mixed_formats");
    write_code_png(root / "00000 tl000 pl000 tv000 pv000.png", 4, 4, 0);
    write_sample_image(root / "00001 tl015 pl000 tv000 pv000.exr", ramp(4, 4, 0),
                       ColorSpace::Linear);
    const std::string m = input_error_of([&] { open_dataset(root); });
    CHECK(contains(m, "00001 tl015 pl000 tv000 pv000.exr"));
}

TEST_CASE("a view folder that disagrees with the names inside it is rejected",
          "[dataset][validation]") {
    const fs::path root = scratch("folder_mismatch");
    const fs::path bad = root / "tv030_pv000/00000 tl000 pl000 tv045 pv000.png";
    write_code_png(bad, 4, 4, 0);
    const std::string m = input_error_of([&] { open_dataset(root); });
    CHECK(contains(m, bad.string()));
}

TEST_CASE("an EXR with NaN values is rejected naming the file", "[dataset][validation]") {
    const fs::path root = scratch("nan_exr");
    RgbImage img = ramp(4, 4, 0);
    img.pixel(2, 1)[1] = std::numeric_limits<float>::quiet_NaN();
    const fs::path bad = root / "00000 tl000 pl000 tv000 pv000.exr";
    write_sample_image(bad, img, ColorSpace::Linear);
    const BtfDataset set = open_dataset(root);
    const std::string m = input_error_of([&] { SampleStore::load(set, 1); });
    CHECK(contains(m, bad.string()));
    CHECK(contains(m, "NaN"));
}
