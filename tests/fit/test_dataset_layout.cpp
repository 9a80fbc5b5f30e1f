// Data set layouts: UBO2003 names (folder per view and flat), the btf.json manifest, and the
// writers that produce them.
#include <algorithm>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "test_dataset_common.hpp"

using namespace lvst;
using namespace lvst::fit;
using namespace lvst::btf;
using namespace lvst::fit::test;

TEST_CASE("ubo2003_directions are the 81 published directions in six rings", "[dataset]") {
    const auto dirs = ubo2003_directions();
    REQUIRE(dirs.size() == 81);
    std::map<float, int> per_ring;
    std::set<std::pair<float, float>> unique(dirs.begin(), dirs.end());
    for (const auto& [theta, phi] : dirs) {
        ++per_ring[theta];
        CHECK(phi >= 0.f);
        CHECK(phi < 360.f);
    }
    CHECK(unique.size() == 81);
    CHECK(per_ring == std::map<float, int>{
                          {0.f, 1}, {15.f, 6}, {30.f, 12}, {45.f, 18}, {60.f, 20}, {75.f, 24}});
    // phi evenly spaced within a ring: 360/24 = 15 degrees at theta 75
    CHECK(std::count(dirs.begin(), dirs.end(), std::pair<float, float>{75.f, 345.f}) == 1);
    CHECK(std::count(dirs.begin(), dirs.end(), std::pair<float, float>{60.f, 18.f}) == 1);
}

TEST_CASE("ubo2003_file_name uses the database's folder and file pattern", "[dataset]") {
    CHECK(ubo2003_file_name(12, sample(30.f, 60.f, 45.f, 120.f), ".jpg").generic_string() ==
          "tv045_pv120/00012 tl030 pl060 tv045 pv120.jpg");
    // Extension without a dot and angles rounded to integer degrees.
    CHECK(ubo2003_file_name(3, sample(14.6f, 0.4f, 0.f, 0.f), "png").generic_string() ==
          "tv000_pv000/00003 tl015 pl000 tv000 pv000.png");
}

namespace {

// A 2-view x 3-light UBO2003 set of 8x4 PNGs; returns the samples written, in name order.
std::vector<BtfSample> write_ubo_set(const fs::path& root, bool flat) {
    const std::vector<std::pair<float, float>> views = {{0.f, 0.f}, {45.f, 120.f}};
    const std::vector<std::pair<float, float>> lights = {{0.f, 0.f}, {15.f, 60.f}, {75.f, 345.f}};
    std::vector<BtfSample> written;
    std::size_t index = 0;
    for (const auto& v : views)
        for (const auto& l : lights) {
            BtfSample s = sample(l.first, l.second, v.first, v.second);
            fs::path rel = ubo2003_file_name(index, s, ".png");
            if (flat) rel = rel.filename();
            s.file = rel;
            write_code_png(root / rel, 8, 4, static_cast<int>(index));
            written.push_back(s);
            ++index;
        }
    std::sort(written.begin(), written.end(), [](const BtfSample& a, const BtfSample& b) {
        return a.file.generic_string() < b.file.generic_string();
    });
    return written;
}

void check_same_samples(const BtfDataset& set, const std::vector<BtfSample>& expected) {
    REQUIRE(set.samples.size() == expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
        INFO("sample " << i);
        CHECK(set.samples[i].file.generic_string() == expected[i].file.generic_string());
        CHECK(set.samples[i].light_theta == expected[i].light_theta);
        CHECK(set.samples[i].light_phi == expected[i].light_phi);
        CHECK(set.samples[i].view_theta == expected[i].view_theta);
        CHECK(set.samples[i].view_phi == expected[i].view_phi);
        CHECK(set.samples[i].incident_radiance == expected[i].incident_radiance);
    }
}

}  // namespace

TEST_CASE("open_dataset reads angles and paths of the UBO2003 folder-per-view layout",
          "[dataset]") {
    const fs::path root = scratch("ubo_folders");
    const auto written = write_ubo_set(root, false);
    const BtfDataset set = open_dataset(root, {.check_image_sizes = true, .threads = 2});
    CHECK(set.width == 8);
    CHECK(set.height == 4);
    CHECK(set.color_space == ColorSpace::Srgb);
    CHECK_FALSE(set.tileable);
    CHECK(set.root == root);
    check_same_samples(set, written);
}

TEST_CASE("open_dataset reads the same UBO2003 names flat in one folder", "[dataset]") {
    const fs::path root = scratch("ubo_flat");
    const auto written = write_ubo_set(root, true);
    // Unrelated files and a leftover temporary of an interrupted write are not samples.
    std::ofstream(root / "README.txt") << "not an image";
    fs::copy_file(root / written[0].file, root / "00000 tl000 pl000 tv000 pv000.tmp-1234abcd.png");
    const BtfDataset set = open_dataset(root);
    CHECK(set.width == 8);
    CHECK(set.height == 4);
    check_same_samples(set, written);
}

TEST_CASE("write_manifest and open_dataset round-trip a btf.json data set", "[dataset]") {
    const fs::path root = scratch("manifest");
    BtfDataset out;
    out.root = root;
    out.width = 6;
    out.height = 5;
    out.color_space = ColorSpace::Linear;
    out.tileable = true;
    // Arbitrary names (the manifest, not the names, carries the angles) and non-integer angles,
    // some not exact in binary (89.9, 10.1, 0.3): they must read back as the same floats.
    const std::vector<BtfSample> samples = {sample(0.f, 0.f, 0.f, 0.f),
                                            sample(37.5f, 12.25f, 60.f, 359.5f),
                                            sample(89.9f, 360.f, 10.1f, 0.3f)};
    for (std::size_t i = 0; i < samples.size(); ++i) {
        BtfSample s = samples[i];
        s.file = fs::path("imgs") / numbered("s", i, ".png");
        s.incident_radiance = 0.7f * static_cast<float>(i + 1);
        write_code_png(root / s.file, 6, 5, static_cast<int>(i));
        out.samples.push_back(s);
    }
    write_manifest(out);
    REQUIRE(fs::exists(root / "btf.json"));
    // Paths in the manifest are relative to the data set folder.
    nlohmann::json j = nlohmann::json::parse(std::ifstream(root / "btf.json"));
    CHECK(j["samples"][1]["file"] == "imgs/s1.png");

    const BtfDataset in = open_dataset(root);
    CHECK(in.width == 6);
    CHECK(in.height == 5);
    CHECK(in.color_space == ColorSpace::Linear);
    CHECK(in.tileable);
    check_same_samples(in, out.samples);
}

TEST_CASE("btf.json takes precedence over UBO2003 names in the same folder", "[dataset]") {
    const fs::path root = scratch("manifest_precedence");
    write_code_png(root / "00000 tl015 pl000 tv000 pv000.png", 4, 4, 0);
    write_code_png(root / "00001 tl030 pl000 tv000 pv000.png", 4, 4, 1);
    BtfDataset m;
    m.root = root;
    m.width = m.height = 4;
    BtfSample s = sample(45.f, 90.f, 30.f, 180.f);
    s.file = "00000 tl015 pl000 tv000 pv000.png";
    m.samples.push_back(s);
    write_manifest(m);
    const BtfDataset set = open_dataset(root);
    REQUIRE(set.samples.size() == 1);
    CHECK(set.samples[0].light_theta == 45.f);
    CHECK(set.samples[0].view_phi == 180.f);
}

TEST_CASE("open_dataset accepts a manifest file named directly", "[dataset]") {
    const fs::path root = scratch("manifest_direct");
    write_code_png(root / "a.png", 3, 2, 0);
    BtfDataset m;
    m.root = root;
    m.width = 3;
    m.height = 2;
    BtfSample s = sample(10.f, 20.f, 30.f, 40.f);
    s.file = "a.png";
    m.samples.push_back(s);
    write_manifest(m);
    const BtfDataset set = open_dataset(root / "btf.json");
    CHECK(set.root == root);
    REQUIRE(set.samples.size() == 1);
    CHECK(set.samples[0].file == "a.png");
}

TEST_CASE("an EXR UBO2003 set opens as linear", "[dataset]") {
    const fs::path root = scratch("ubo_exr");
    write_sample_image(root / "tv000_pv000/00000 tl000 pl000 tv000 pv000.exr", ramp(4, 3, 0),
                       ColorSpace::Linear);
    write_sample_image(root / "tv000_pv000/00001 tl015 pl060 tv000 pv000.exr", ramp(4, 3, 1),
                       ColorSpace::Linear);
    const BtfDataset set = open_dataset(root);
    CHECK(set.color_space == ColorSpace::Linear);
    CHECK(set.width == 4);
    CHECK(set.height == 3);
    CHECK(set.samples.size() == 2);
}
