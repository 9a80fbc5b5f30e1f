// Ubo2014File::open() (lvst/btf/ubo2014.hpp) on an arbitrary file, then the first and last
// samples decoded. The reader only takes a path, so each input is written to a file first. The
// contract: InputError for anything bad, never another exception, a crash or an allocation the
// file's size does not back; an accepted file has directions in the toolkit's ranges and
// decodes to images of its size.
#include <numbers>

#include <lvst/btf/ubo2014.hpp>
#include <lvst/runtime/error.hpp>

#include "fit/ubo2014_writer.hpp"
#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "ubo2014";

namespace fs = std::filesystem;

namespace {

fs::path g_file;  // every input is written here

void check_directions(const std::vector<std::pair<float, float>>& dirs) {
    for (const auto& [theta, phi] : dirs)
        if (!(theta >= 0.f && theta < 90.f && phi >= 0.f && phi < 360.f))
            finding("an accepted file has a direction outside theta [0, 90), phi [0, 360)");
}

void check_decode(const btf::Ubo2014File& f, std::size_t k) {
    const RgbImage im = f.decode(k);
    if (im.width != f.width() || im.height != f.height() ||
        im.rgb.size() != static_cast<std::size_t>(f.width()) * f.height() * 3)
        finding("a decoded sample does not have the file's size");
}

test::Ubo2014Spec seed_spec() {
    test::Ubo2014Spec s;
    s.width = 3;
    s.height = 2;
    constexpr float kDeg = std::numbers::pi_v<float> / 180.f;
    s.views = {{0.f, 0.f}, {30.f * kDeg, 90.f * kDeg}};
    s.lights = {{10.f * kDeg, 0.f}, {45.f * kDeg, 300.f * kDeg}};
    s.ranks = {1, 2, 1};
    return s;
}

}  // namespace

void prepare(const fs::path& scratch) { g_file = scratch / "input.btf"; }

bool run_one(std::span<const std::uint8_t> input) {
    write_file(g_file, input);
    try {
        const btf::Ubo2014File f = btf::Ubo2014File::open(g_file);
        if (f.sample_count() == 0) finding("an accepted file has no samples");
        if (f.channels().size() != 3) finding("an accepted file does not have 3 channels");
        check_directions(f.view_directions_deg());
        check_directions(f.light_directions_deg());
        check_decode(f, 0);
        check_decode(f, f.sample_count() - 1);
    } catch (const InputError&) {
        return false;
    }
    return true;
}

std::vector<Seed> seeds() {
    // Every branch of the header: meta versions, rotations, the cosine flag, both colour
    // models and the three scalar sizes.
    struct Variant {
        const char* name;
        std::uint32_t meta_version;
        bool rotations, cosine;
        std::int32_t color_model;
        int scalar_size;
    };
    const Variant variants[] = {
        {"rgb-float-meta4.btf", 4, false, false, 0, 4},
        {"rgb-half-meta1-rotations.btf", 1, true, false, 0, 2},
        {"yuv-double-meta3-cosine.btf", 3, false, true, 11, 8},
        {"rgb-float-meta2-cosine-padded.btf", 2, false, true, 0, 4},
    };
    std::vector<Seed> out;
    std::uint64_t seed = 1;
    for (const Variant& v : variants) {
        test::Ubo2014Spec s = seed_spec();
        s.meta_version = v.meta_version;
        s.rotations = v.rotations;
        s.cosine = v.cosine;
        s.color_model = v.color_model;
        s.scalar_size = v.scalar_size;
        if (v.meta_version == 2) s.meta_padding = 5;
        test::fill_random_factors(s, seed++);
        const std::vector<unsigned char> bytes = test::ubo2014_bytes(s);
        out.push_back({v.name, {bytes.begin(), bytes.end()}});
    }
    return out;
}

}  // namespace lvst::fuzz
