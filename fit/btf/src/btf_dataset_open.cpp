// Opening a BTF data set: the btf.json manifest when present, else a scan for UBO2003 names.
// Everything is validated here, before any pixel is decoded, so that a fit that would fail on
// sample 9,000 fails in the first second instead, with one line naming the file.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/io/text_format.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/error.hpp>

#include "btf_dataset_detail.hpp"

namespace lvst::btf {

namespace fs = std::filesystem;

namespace {

std::string num(float v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// ----- UBO2003 names -----

// "00012 tl030 pl060 tv045 pv120.jpg": the four angles, each exactly once, in any order.
bool parse_ubo2003_name(const std::string& stem, BtfSample& s) {
    static const std::regex angle(R"((tl|pl|tv|pv)(\d+))");
    bool seen[4] = {false, false, false, false};
    float* target[4] = {&s.light_theta, &s.light_phi, &s.view_theta, &s.view_phi};
    static const char* keys[4] = {"tl", "pl", "tv", "pv"};
    for (auto it = std::sregex_iterator(stem.begin(), stem.end(), angle);
         it != std::sregex_iterator(); ++it) {
        const std::string key = (*it)[1].str();
        const std::string digits = (*it)[2].str();
        if (digits.size() > 6) return false;
        for (int k = 0; k < 4; ++k) {
            if (key != keys[k]) continue;
            if (seen[k]) return false;  // "tl030 tl045": ambiguous
            seen[k] = true;
            *target[k] = static_cast<float>(std::stoi(digits));
        }
    }
    return seen[0] && seen[1] && seen[2] && seen[3];
}

// A view folder "tv045_pv120" must agree with the view angles in the names inside it.
void check_view_folder(const fs::path& file, const BtfSample& s) {
    static const std::regex folder(R"(tv(\d+)_pv(\d+))");
    std::smatch m;
    const std::string name = file.parent_path().filename().string();
    if (!std::regex_match(name, m, folder)) return;
    const float tv = static_cast<float>(std::stoi(m[1].str()));
    const float pv = static_cast<float>(std::stoi(m[2].str()));
    if (tv != s.view_theta || pv != s.view_phi)
        throw InputError(file, "view angles in the name (tv " + num(s.view_theta) + ", pv " +
                                   num(s.view_phi) + ") disagree with its folder " + name);
}

// Whether a folder entry that cannot be read may hold data: a dangling link or an unreadable
// entry named like an image or like a folder (no extension) is part of the data set that the
// fit would silently go without; "notes.txt" is not. Hidden names are never data.
bool may_be_data(const fs::path& name) {
    return !name.filename().string().starts_with(".") &&
           (!name.has_extension() || detail::is_image_extension(name));
}

// The entries of `folder`, every failure an error naming the folder: a half-listed view folder
// would fit on part of the data with no word said.
std::vector<fs::directory_entry> list_folder(const fs::path& folder, const char* what) {
    std::vector<fs::directory_entry> entries;
    std::error_code ec;
    fs::directory_iterator it(folder, ec);
    for (; !ec && it != fs::directory_iterator(); it.increment(ec)) entries.push_back(*it);
    if (ec) throw InputError(folder, std::string("cannot list ") + what + " (" + ec.message() + ")");
    return entries;
}

BtfDataset scan_ubo2003(const fs::path& root) {
    BtfDataset set;
    set.root = root;
    std::vector<fs::path> files;
    // The root and its direct subfolders (one folder per view), nothing deeper.
    for (const auto& entry : list_folder(root, "folder")) {
        // Hidden entries (a concurrent writer's temporary folder, an editor's lock link) are
        // not data, so they are skipped before anything can fail on them.
        if (entry.path().filename().string().starts_with(".")) continue;
        std::error_code ec;
        const fs::file_status st = entry.status(ec);  // follows links
        if (ec && may_be_data(entry.path()))
            throw InputError(entry.path(), "cannot read view folder or image (" + ec.message() +
                                               "); refusing to fit on part of the data set");
        if (fs::is_directory(st)) {
            for (const auto& sub : list_folder(entry.path(), "view folder")) {
                std::error_code ec2;
                const fs::file_status sst = sub.status(ec2);
                if (fs::is_regular_file(sst)) {
                    files.push_back(sub.path().lexically_relative(root));
                } else if (detail::is_image_extension(sub.path()) && may_be_data(sub.path())) {
                    throw InputError(sub.path(),
                                     ec2 ? "cannot read image (" + ec2.message() + ")"
                                         : std::string("is named like an image but is not a file"));
                }
            }
        } else if (fs::is_regular_file(st)) {
            files.push_back(entry.path().lexically_relative(root));
        }
    }
    std::erase_if(files, [](const fs::path& f) {
        return !detail::is_image_extension(f) || detail::is_temporary_name(f) ||
               f.filename().string().starts_with(".");
    });
    if (files.empty())
        throw InputError(root,
                         "no btf.json and no .jpg/.png/.exr images in the folder or its "
                         "subfolders (empty data set)");
    // Sorted by name: a deterministic order that follows the UBO2003 numbering.
    std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
        return a.generic_string() < b.generic_string();
    });
    set.samples.reserve(files.size());
    for (const fs::path& f : files) {
        BtfSample s;
        s.file = f;
        if (!parse_ubo2003_name(f.stem().string(), s))
            throw InputError(root / f,
                             "cannot parse the name: expected the four angles "
                             "tlTTT plPPP tvTTT pvPPP (UBO2003 layout)");
        check_view_folder(root / f, s);
        set.samples.push_back(s);
    }
    set.color_space = detail::storage_of(set.samples.front().file) == detail::Storage::Half
                          ? ColorSpace::Linear
                          : ColorSpace::Srgb;
    return set;
}

// ----- btf.json -----

[[noreturn]] void bad_field(const fs::path& manifest, const std::string& field,
                            const std::string& problem) {
    throw InputError(manifest, "field '" + field + "' " + problem);
}

int positive_int(const nlohmann::json& j, const fs::path& manifest, const char* field) {
    if (!j.contains(field)) bad_field(manifest, field, "is missing");
    const auto& v = j[field];
    if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 1 << 20)
        bad_field(manifest, field, "must be a positive integer");
    return v.get<int>();
}

void angle_pair(const nlohmann::json& e, const fs::path& manifest, const std::string& where,
                const char* field, float& theta, float& phi) {
    const std::string name = where + "." + field;
    if (!e.contains(field)) bad_field(manifest, name, "is missing");
    const auto& v = e[field];
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
        bad_field(manifest, name, "must be [theta, phi] in degrees");
    theta = v[0].get<float>();
    phi = v[1].get<float>();
}

BtfDataset read_manifest(const fs::path& root, const fs::path& manifest) {
    nlohmann::json j;
    {
        std::ifstream in(manifest, std::ios::binary);
        if (!in) throw InputError(manifest, std::string("cannot open manifest: ") + std::strerror(errno));
        try {
            j = nlohmann::json::parse(in);
        } catch (const nlohmann::json::exception& e) {
            throw InputError(manifest, "malformed JSON (" + io::without_library_tag(e.what()) + ")");
        }
    }
    if (!j.is_object()) throw InputError(manifest, "malformed manifest: not a JSON object");
    // Only the keys below are read; any other key is ignored, on purpose: `lvst gen` records
    // the scene's "truth" (true visible heights, capture, preset) for tests, and the fitter
    // must never see it.
    BtfDataset set;
    set.root = root;
    set.width = positive_int(j, manifest, "width");
    set.height = positive_int(j, manifest, "height");
    if (j.contains("color_space")) {
        const auto& c = j["color_space"];
        if (!c.is_string() || (c != "srgb" && c != "linear"))
            bad_field(manifest, "color_space", "must be \"srgb\" or \"linear\"");
        set.color_space = c == "srgb" ? ColorSpace::Srgb : ColorSpace::Linear;
    }
    if (j.contains("tileable")) {
        if (!j["tileable"].is_boolean()) bad_field(manifest, "tileable", "must be true or false");
        set.tileable = j["tileable"].get<bool>();
    }
    if (!j.contains("samples")) bad_field(manifest, "samples", "is missing");
    const auto& samples = j["samples"];
    if (!samples.is_array()) bad_field(manifest, "samples", "must be an array");
    if (samples.empty()) bad_field(manifest, "samples", "is empty (empty data set)");
    set.samples.reserve(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const auto& e = samples[i];
        const std::string where = "samples[" + std::to_string(i) + "]";
        if (!e.is_object()) bad_field(manifest, where, "must be an object");
        BtfSample s;
        if (!e.contains("file")) bad_field(manifest, where + ".file", "is missing");
        if (!e["file"].is_string() || e["file"].get<std::string>().empty())
            bad_field(manifest, where + ".file", "must be a non-empty file name");
        const fs::path raw(e["file"].get<std::string>());
        // Names are joined onto the data set folder by every reader, and onto an output
        // folder by render-btf: an absolute name or a '..' would reach outside either.
        const bool escapes =
            raw.is_absolute() || raw.has_root_name() || raw.has_root_directory() ||
            std::any_of(raw.begin(), raw.end(), [](const fs::path& c) { return c == ".."; });
        if (escapes)
            bad_field(manifest, where + ".file",
                      "'" + raw.string() +
                          "' must be a relative name inside the data set folder (no absolute "
                          "path, no '..')");
        s.file = raw.lexically_normal();
        angle_pair(e, manifest, where, "light", s.light_theta, s.light_phi);
        angle_pair(e, manifest, where, "view", s.view_theta, s.view_phi);
        if (e.contains("Li")) {
            const auto& li = e["Li"];
            // Images are multiplied by 1/Li in float: both Li and 1/Li must be finite floats.
            if (!li.is_number() || !(li.get<double>() > 0.0) || !std::isfinite(li.get<float>()) ||
                !std::isfinite(detail::inverse_radiance(li.get<float>())))
                bad_field(manifest, where + ".Li", "must be a positive finite number");
            s.incident_radiance = li.get<float>();
        }
        if (!detail::is_image_extension(s.file))
            bad_field(manifest, where + ".file", "must name a .jpg, .png or .exr image");
        set.samples.push_back(s);
    }
    return set;
}

// ----- validation shared by both layouts -----

void check_angles(const fs::path& file, const BtfSample& s) {
    auto check = [&](float theta, float phi, const char* which) {
        if (!std::isfinite(theta) || theta < 0.f || theta >= 90.f)
            throw InputError(
                file, std::string(which) + " theta " + num(theta) + " is outside [0, 90) degrees");
        if (!std::isfinite(phi) || phi < 0.f || phi > 360.f)
            throw InputError(
                file, std::string(which) + " phi " + num(phi) + " is outside [0, 360] degrees");
    };
    check(s.light_theta, s.light_phi, "light");
    check(s.view_theta, s.view_phi, "view");
}

// The same physical direction has several spellings: phi 360 = phi 0, and at theta 0 every
// phi is the pole. Duplicates are found on the canonical form.
std::pair<float, float> canonical(float theta, float phi) {
    if (theta == 0.f) return {0.f, 0.f};
    return {theta, phi == 360.f ? 0.f : phi};
}

void check_duplicates(const BtfDataset& set) {
    std::map<std::tuple<float, float, float, float>, std::size_t> seen;
    for (std::size_t i = 0; i < set.samples.size(); ++i) {
        const BtfSample& s = set.samples[i];
        const auto [lt, lp] = canonical(s.light_theta, s.light_phi);
        const auto [vt, vp] = canonical(s.view_theta, s.view_phi);
        const auto [it, inserted] = seen.emplace(std::make_tuple(lt, lp, vt, vp), i);
        if (!inserted)
            throw InputError(set.root / s.file,
                             "same light and view directions as " +
                                 (set.root / set.samples[it->second].file).string() + " (light " +
                                 num(s.light_theta) + "," + num(s.light_phi) + ", view " +
                                 num(s.view_theta) + "," + num(s.view_phi) + ")");
    }
}

void check_uniform_format(const BtfDataset& set, const fs::path& manifest) {
    const detail::Storage first = detail::storage_of(set.samples.front().file);
    for (const BtfSample& s : set.samples)
        if (detail::storage_of(s.file) != first)
            throw InputError(set.root / s.file,
                             "mixes OpenEXR with 8-bit images in one data set (first sample " +
                                 set.samples.front().file.string() + ")");
    if (first == detail::Storage::Half && set.color_space == ColorSpace::Srgb)
        throw InputError(manifest,
                         "field 'color_space' is \"srgb\" but the images are OpenEXR (linear)");
}

// Reads every image header in parallel and checks all sizes against `width` x `height` (taken
// from the first image when 0). The error reported is the lowest-index one, whatever the
// thread count, so messages are deterministic.
void check_sizes(BtfDataset& set, const std::string& reference, const OpenOptions& options,
                 Progress* progress) {
    const std::size_t n = set.samples.size();
    if (set.width == 0) {
        detail::read_image_size(set.root / set.samples.front().file, set.width, set.height);
    }
    if (!options.check_image_sizes) return;
    // "<first image> is WxH" or "<manifest> says WxH"
    const std::string ref = reference.empty()
                                ? (set.root / set.samples.front().file).string() + " is "
                                : reference + " says ";
    if (progress) progress->begin("checking image headers", static_cast<double>(n));
    std::atomic<std::size_t> first_bad{n};
    std::atomic<std::size_t> done{0};
    std::mutex mutex;
    std::string message;
    parallel_for(n, options.threads, 64, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            if (i > first_bad.load()) break;
            std::string problem;
            try {
                int w = 0, h = 0;
                const fs::path file = set.root / set.samples[i].file;
                detail::read_image_size(file, w, h);
                if (w != set.width || h != set.height)
                    problem = InputError(file, "image is " + size_text(w, h) + " but " + ref +
                                                   size_text(set.width, set.height))
                                  .what();
            } catch (const InputError& err) {
                problem = err.what();
            }
            if (!problem.empty()) {
                std::lock_guard lock(mutex);
                if (i < first_bad.load()) {
                    first_bad = i;
                    message = problem;
                }
            }
            const std::size_t d = ++done;
            if (progress && (d % 256 == 0 || d == n)) progress->update(static_cast<double>(d));
        }
    });
    if (first_bad.load() < n) {
        if (progress) progress->end();
        throw InputError(message);
    }
    if (progress) progress->end();
}

}  // namespace

BtfDataset open_dataset(const fs::path& root_in, const OpenOptions& options, Progress* progress) {
    std::error_code ec;
    fs::path root = root_in;
    fs::path manifest;
    if (fs::is_regular_file(root, ec) && detail::lower_extension(root) == ".json") {
        manifest = root;  // a manifest named directly
        root = root.parent_path().empty() ? fs::path(".") : root.parent_path();
    } else if (!fs::is_directory(root, ec)) {
        throw InputError(
            root, fs::exists(root, ec) ? "not a folder or btf.json" : "no such data set folder");
    } else if (fs::is_regular_file(root / "btf.json", ec)) {
        manifest = root / "btf.json";
    }

    BtfDataset set;
    std::string reference;
    if (!manifest.empty()) {
        set = read_manifest(root, manifest);
        for (std::size_t i = 0; i < set.samples.size(); ++i) {
            const fs::path file = root / set.samples[i].file;
            if (const std::string problem = detail::image_file_problem(file); !problem.empty())
                throw InputError(file, problem + " (listed in " + manifest.string() +
                                           " samples[" + std::to_string(i) + "])");
            check_angles(file, set.samples[i]);
        }
        reference = manifest.string();
    } else {
        set = scan_ubo2003(root);
        for (const BtfSample& s : set.samples) check_angles(root / s.file, s);
    }
    check_duplicates(set);
    check_uniform_format(set, manifest);
    check_sizes(set, reference, options, progress);
    return set;
}

}  // namespace lvst::btf
