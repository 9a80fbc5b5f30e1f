// open_dataset() (lvst/btf/btf_dataset.hpp) on an arbitrary btf.json, then the first samples
// decoded with load_sample_linear(). prepare() writes the images a manifest may name: four
// 4x3 PNGs (one in a subfolder), a JPEG and an OpenEXR; each input replaces only btf.json.
// The contract: InputError for anything bad, never another exception or a crash; an accepted
// set has the images' size, angles in range, and decodes to images of that size.
#include <cmath>

#include <OpenImageIO/imageio.h>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/runtime/error.hpp>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "btf_manifest";

namespace fs = std::filesystem;
using namespace lvst::btf;

namespace {

constexpr int kWidth = 4, kHeight = 3;
// Decoding is the expensive part of an input; the first few samples cover every path.
constexpr std::size_t kSamplesDecoded = 3;

fs::path g_root;  // the data set folder every input is read from

RgbImage test_image(int k) {
    RgbImage im(kWidth, kHeight);
    for (std::size_t i = 0; i < im.rgb.size(); ++i)
        im.rgb[i] = static_cast<float>((i * 7 + static_cast<std::size_t>(k) * 13) % 17) / 16.f;
    return im;
}

void check_angles(const BtfSample& s) {
    for (float theta : {s.light_theta, s.view_theta})
        if (!(theta >= 0.f && theta < 90.f)) finding("an accepted sample has theta out of range");
    for (float phi : {s.light_phi, s.view_phi})
        if (!(phi >= 0.f && phi <= 360.f)) finding("an accepted sample has phi out of range");
    if (!(s.incident_radiance > 0.f) || !std::isfinite(s.incident_radiance))
        finding("an accepted sample has a radiance that is not positive and finite");
}

BtfDataset manifest_of(const std::vector<std::string>& files, ColorSpace space) {
    BtfDataset set;
    set.root = g_root;
    set.width = kWidth;
    set.height = kHeight;
    set.color_space = space;
    for (std::size_t i = 0; i < files.size(); ++i) {
        BtfSample s;
        s.file = files[i];
        s.light_theta = 15.f * static_cast<float>(i);
        s.light_phi = 360.f - 30.f * static_cast<float>(i);
        s.view_theta = 0.f;
        s.view_phi = 0.f;
        s.incident_radiance = 1.f + 0.5f * static_cast<float>(i);
        set.samples.push_back(s);
    }
    return set;
}

std::vector<std::uint8_t> manifest_bytes(const BtfDataset& set) {
    write_manifest(set);
    return read_file(g_root / "btf.json");
}

}  // namespace

void prepare(const fs::path& scratch) {
    OIIO::attribute("threads", 1);
    g_root = scratch / "set";
    write_sample_image(g_root / "a.png", test_image(0), ColorSpace::Srgb);
    write_sample_image(g_root / "b.png", test_image(1), ColorSpace::Srgb);
    write_sample_image(g_root / "c.png", test_image(2), ColorSpace::Linear);
    write_sample_image(g_root / "view" / "d.png", test_image(3), ColorSpace::Srgb);
    write_sample_image(g_root / "e.jpg", test_image(4), ColorSpace::Srgb);
    write_sample_image(g_root / "f.exr", test_image(5), ColorSpace::Linear);
}

bool run_one(std::span<const std::uint8_t> input) {
    write_file(g_root / "btf.json", input);
    OpenOptions options;
    options.threads = 1;
    try {
        const BtfDataset set = open_dataset(g_root, options);
        if (set.width != kWidth || set.height != kHeight)
            finding("an accepted set's size is not its images' size");
        if (set.samples.empty()) finding("an accepted set has no samples");
        for (const BtfSample& s : set.samples) check_angles(s);
        for (std::size_t k = 0; k < set.samples.size() && k < kSamplesDecoded; ++k) {
            const RgbImage im = load_sample_linear(set, k);
            if (im.width != kWidth || im.height != kHeight ||
                im.rgb.size() != static_cast<std::size_t>(kWidth) * kHeight * 3)
                finding("a decoded sample does not have the set's size");
        }
    } catch (const InputError&) {
        return false;
    }
    return true;
}

std::vector<Seed> seeds() {
    std::vector<Seed> out;
    out.push_back({"srgb.json", manifest_bytes(manifest_of({"a.png", "b.png", "view/d.png",
                                                            "e.jpg"},
                                                           ColorSpace::Srgb))});
    out.push_back({"linear.json", manifest_bytes(manifest_of({"c.png", "a.png"},
                                                             ColorSpace::Linear))});
    out.push_back({"exr.json", manifest_bytes(manifest_of({"f.exr"}, ColorSpace::Linear))});
    return out;
}

}  // namespace lvst::fuzz
