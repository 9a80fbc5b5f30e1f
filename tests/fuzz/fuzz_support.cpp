#include "fuzz_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iterator>
#include <system_error>

#include <unistd.h>

#include "fuzz_target.hpp"

namespace lvst::fuzz {

namespace fs = std::filesystem;

void finding(const std::string& what) {
    std::fprintf(stderr, "lvst fuzz %s: finding: %s\n", kTargetName, what.c_str());
    std::fflush(stderr);
    std::abort();
}

namespace {

fs::path& scratch_to_remove() {
    static fs::path path;
    return path;
}

void remove_scratch() {
    std::error_code ec;
    if (!scratch_to_remove().empty()) fs::remove_all(scratch_to_remove(), ec);
}

}  // namespace

fs::path make_scratch() {
    const char* base = std::getenv("LVST_FUZZ_SCRATCH");
    const fs::path root = base && *base ? fs::path(base) : fs::temp_directory_path();
    std::string name = "lvst-fuzz-";
    name += kTargetName;
    name += "-";
    name += std::to_string(::getpid());
    const fs::path dir = root / name;
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir, ec);
    if (ec) finding("cannot create the scratch folder " + dir.string() + ": " + ec.message());
    scratch_to_remove() = dir;
    std::atexit(remove_scratch);
    return dir;
}

bool run_guarded(std::span<const std::uint8_t> input) {
    try {
        return run_one(input);
    } catch (const std::exception& e) {
        std::string what = "an exception escaped the reader: ";
        what += e.what();
        finding(what);
    } catch (...) {
        finding("an exception of unknown type escaped the reader");
    }
}

void write_file(const fs::path& file, std::span<const std::uint8_t> bytes) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) finding("cannot write the scratch file " + file.string());
}

std::vector<std::uint8_t> read_file(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) finding("cannot read " + file.string());
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> to_bytes(const std::string& text) {
    return {text.begin(), text.end()};
}

std::string material_difference(const Material& a, const Material& b) {
    if (a.width != b.width || a.height != b.height) return "size";
    if (a.tileable != b.tileable) return "tileable";
    if (a.brdf != b.brdf) return "brdf";
    if (a.transmittance != b.transmittance) return "transmittance";
    if (a.shadow_correlation != b.shadow_correlation) return "shadow correlation";
    if (a.phase_weight != b.phase_weight) return "phase weight";
    if (a.slope_variance != b.slope_variance) return "slope variance";
    if (a.surface_height != b.surface_height) return "surface height";
    if (a.layers.size() != b.layers.size()) return "layer count";
    for (std::size_t l = 0; l < a.layers.size(); ++l) {
        const Layer& la = a.layers[l];
        const Layer& lb = b.layers[l];
        std::string where = "layer ";
        where += std::to_string(l);
        if (la.height != lb.height) return where + " height";
        if (la.extent != lb.extent) return where + " extent";
        for (int c = 0; c < kChannelCount; ++c) {
            const auto& pa = la.planes[static_cast<std::size_t>(c)];
            const auto& pb = lb.planes[static_cast<std::size_t>(c)];
            std::string channel = where;
            channel += " channel ";
            channel += channel_name(static_cast<Channel>(c));
            if (pa.size() != pb.size()) return channel + " size";
            for (std::size_t t = 0; t < pa.size(); ++t)
                if (pa[t] != pb[t]) return channel + " texel " + std::to_string(t);
        }
    }
    return {};
}

}  // namespace lvst::fuzz
