#include "tool_common.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>

#include <lvst/io/packed_file.hpp>
#include <lvst/runtime/error.hpp>

#if LVST_HAVE_ASSET
#include <lvst/asset/gpu_format.hpp>
#include <lvst/asset/material_gltf_reader.hpp>
#endif

#include "commands.hpp"
#include "interrupt.hpp"

namespace lvst::tool {

namespace {

// StderrProgress that stops the run when a signal came (interrupt.hpp). Only begin() and
// update() throw: end() and note() are also called on the way out of a failed run.
class InterruptibleProgress final : public Progress {
public:
    explicit InterruptibleProgress(bool quiet) : out_(quiet) {}
    void begin(std::string_view stage, double total) override {
        throw_if_interrupted();
        out_.begin(stage, total);
    }
    void update(double done) override {
        throw_if_interrupted();
        out_.update(done);
    }
    void end(std::string_view summary) override { out_.end(summary); }
    void note(std::string_view line) override { out_.note(line); }

private:
    StderrProgress out_;
};

}  // namespace

std::unique_ptr<Progress> make_progress() {
    return std::make_unique<InterruptibleProgress>(global_options().quiet);
}

namespace {
bool parse_float(std::string_view s, float& out) {
    if (s.empty()) return false;
    const auto* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc{} && ptr == end && std::isfinite(out);
}
bool parse_double(std::string_view s, double& out) {
    if (s.empty()) return false;
    const auto* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc{} && ptr == end && std::isfinite(out);
}
std::string shortest(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}
bool parse_int(std::string_view s, int& out) {
    if (s.empty()) return false;
    const auto* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc{} && ptr == end;
}
}  // namespace

glm::ivec2 parse_size(const std::string& text, const std::string& option) {
    const auto x = text.find_first_of("xX");
    int w = 0, h = 0;
    const bool ok = x == std::string::npos
                        ? parse_int(text, w) && (h = w, true)
                        : parse_int(std::string_view(text).substr(0, x), w) &&
                              parse_int(std::string_view(text).substr(x + 1), h);
    if (!ok || w <= 0 || h <= 0 || w > 65536 || h > 65536)
        throw InputError(option + " '" + text + "': expected WxH, each 1..65536, e.g. 512x512");
    return {w, h};
}

glm::vec3 parse_triple(const std::string& text, const std::string& option) {
    const std::size_t a = text.find(','), b = a == std::string::npos ? a : text.find(',', a + 1);
    glm::vec3 v(0.f);
    if (b == std::string::npos || !parse_float(std::string_view(text).substr(0, a), v.x) ||
        !parse_float(std::string_view(text).substr(a + 1, b - a - 1), v.y) ||
        !parse_float(std::string_view(text).substr(b + 1), v.z))
        throw InputError(option + " '" + text + "': expected three finite numbers X,Y,Z");
    return v;
}

glm::vec2 parse_pair(const std::string& text, const std::string& option) {
    const auto c = text.find(',');
    float a = 0, b = 0;
    if (c == std::string::npos || !parse_float(std::string_view(text).substr(0, c), a) ||
        !parse_float(std::string_view(text).substr(c + 1), b))
        throw InputError(option + " '" + text + "': expected two numbers A,B, e.g. 45,90");
    return {a, b};
}

glm::vec3 parse_camera(const std::string& text, const std::string& option) {
    const auto second = text.find(',', text.find(',') + 1);
    glm::vec2 tp;
    float distance = 0.f;
    if (second == std::string::npos) {
        tp = parse_pair(text, option);
    } else {
        tp = parse_pair(text.substr(0, second), option);
        float d = 0.f;
        if (!parse_float(std::string_view(text).substr(second + 1), d) || !(d > 1.f)) {
            throw InputError(option + " '" + text +
                             "': the distance D (in bounding radii) must be a number > 1");
        }
        distance = d;
    }
    if (tp.x < 0.f || tp.x > 180.f) {
        throw InputError(option + " '" + text + "': theta must be in [0, 180] degrees");
    }
    return {tp.x, tp.y, distance};
}

glm::vec2 parse_range(const std::string& text, const std::string& option) {
    const auto c = text.find(':');
    float a = 0, b = 0;
    if (c == std::string::npos || !parse_float(std::string_view(text).substr(0, c), a) ||
        !parse_float(std::string_view(text).substr(c + 1), b) || !(b > a))
        throw InputError(option + " '" + text +
                         "': expected BOTTOM:TOP heights in texels with TOP > BOTTOM, e.g. -2:2");
    return {a, b};
}

CLI::Validator real_in(double lo, double hi, const std::string& unit) {
    const std::string range = "[" + shortest(lo) + ", " + shortest(hi) + "]" +
                              (unit.empty() ? "" : " " + unit);
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            double v = 0;
            if (!parse_double(text, v)) return "'" + text + "' is not a number; expected " + range;
            if (v < lo || v > hi) return "'" + text + "' is outside " + range;
            return {};
        },
        range);
}

CLI::Validator integer_in(long long lo, long long hi, const std::string& unit) {
    const std::string range = std::to_string(lo) + ".." + std::to_string(hi) +
                              (unit.empty() ? "" : " " + unit);
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            long long v = 0;
            const auto* end = text.data() + text.size();
            auto [ptr, ec] = std::from_chars(text.data(), end, v);
            if (text.empty() || ec == std::errc::invalid_argument || ptr != end)
                return "'" + text + "' is not a whole number; expected " + range;
            if (ec == std::errc::result_out_of_range || v < lo || v > hi)
                return "'" + text + "' is outside " + range;
            return {};
        },
        range);
}

std::filesystem::path resolved(const std::filesystem::path& p) { return io::resolved_path(p); }

bool is_within(const std::filesystem::path& inner, const std::filesystem::path& outer) {
    return io::path_is_within(inner, outer);
}

io::OutputInput dataset_input(const std::string& path, const std::string& what) {
    const std::filesystem::path p(path);
    std::error_code ec;
    if (p.filename() == "btf.json" && std::filesystem::is_regular_file(p, ec))
        return {p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path(), what};
    return {p, what};
}

OpenedMaterial open_material(const std::filesystem::path& path, bool planes) {
    OpenedMaterial out;
    // By extension: a .gltf is JSON and has no magic of its own to test (a .glb has, and the
    // reader tells the two apart by it); an .lvst folder may end in anything.
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".gltf" || ext == ".glb") {
#if LVST_HAVE_ASSET
        asset::GltfMaterialInfo info;
        out.material = asset::load_material_gltf(path, &info, planes ? &out.planes : nullptr);
        out.file = MaterialFile::Gltf;
        for (const asset::GltfKindInfo& k : info.kinds)
            out.arrays.push_back({std::string(asset::plane_kind_info(k.stored.kind).name),
                                  std::string(asset::format_info(k.stored.format).name),
                                  k.buffer_view >= 0
                                      ? "bufferView " + std::to_string(k.buffer_view)
                                      : k.uri,
                                  asset::bits_per_texel(k.stored.format), k.level_bytes,
                                  k.file_bytes, k.levels});
        return out;
#else
        throw InputError(path,
                         "a glTF asset needs lvst::asset, which this lvst was built "
                         "without (LVST_BUILD_GL=OFF)");
#endif
    }
    if (planes) throw InputError(path, "--planes: only a .gltf or .glb asset stores planes");
    if (is_packed_material_file(path)) {
        out.material = read_packed_material(path);
        out.file = MaterialFile::Packed;
        return out;
    }
    out.material = read_material(path, &out.encoding);
    return out;
}

}  // namespace lvst::tool
