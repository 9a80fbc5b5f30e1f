// Direction samplings and the writing of generated data sets (ray traced or rendered from a known
// LVST) in the UBO2003 layout with a btf.json manifest.
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include <lvst/io/text_format.hpp>
#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/io/text_file.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::groundtruth {

namespace fs = std::filesystem;

DirectionList grazing_directions() {
    DirectionList d;
    for (int theta : {76, 78, 80})
        for (int phi = 0; phi < 360; phi += 30) d.emplace_back(float(theta), float(phi));
    return d;
}

namespace {

bool parse_number(std::string_view s, float& out) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    if (s.empty()) return false;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc{} && ptr == s.data() + s.size() && std::isfinite(out);
}

// Two directions are the same sample if they round to the same integer degrees (the UBO2003
// file names keep integer degrees only).
std::pair<long, long> name_key(const std::pair<float, float>& d) {
    return {std::lround(d.first), std::lround(d.second) % 360};
}

void check_unique(const DirectionList& list, std::string_view option) {
    std::set<std::pair<long, long>> seen;
    for (const auto& d : list) {
        auto key = name_key(d);
        if (key.first == 0) key.second = 0;  // at the pole phi does not matter
        if (!seen.insert(key).second)
            throw InputError(std::string(option) + ": direction " + std::to_string(key.first) +
                             "," + std::to_string(key.second) +
                             " appears twice (after rounding to integer degrees)");
    }
}

}  // namespace

DirectionList random_directions(int count, const RandomDirections& r, std::string_view option) {
    const std::string opt(option);
    if (count < 1 || count > 2000)
        throw InputError(opt + " random:" + std::to_string(count) + ": expected a count in 1..2000");
    if (!(std::isfinite(r.theta_max_deg) && r.theta_max_deg > 0.f && r.theta_max_deg <= 89.f))
        throw InputError(opt + " random: the theta limit must be in (0, 89] degrees, not " +
                         std::to_string(r.theta_max_deg));
    // splitmix64 over (seed, stream): the same generator as the scenes (no std distributions,
    // whose output differs between standard libraries).
    std::uint64_t state = r.seed * 0x9E3779B97F4A7C15ull ^ (r.stream + 1) * 0xD1B54A32D192ED03ull;
    auto uniform = [&state] {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        return double(z >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
    };
    const double cos_max = std::cos(double(r.theta_max_deg) * std::numbers::pi / 180.0);
    DirectionList d;
    std::set<std::pair<long, long>> seen;
    // Few draws collide after rounding to integer degrees (~27,000 names under 75 degrees);
    // the guard only stops a pathological request (many directions under a tiny cap).
    for (int draws = 0; int(d.size()) < count; ++draws) {
        if (draws > 100 * count + 1000)
            throw InputError(opt + " random:" + std::to_string(count) + ": cannot find " +
                             std::to_string(count) + " directions that differ in integer "
                             "degrees under theta " + std::to_string(r.theta_max_deg));
        // Uniform in solid angle over the cap: cos(theta) uniform in [cos(theta_max), 1].
        const double c = 1.0 - uniform() * (1.0 - cos_max);
        const float theta = float(std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi);
        const float phi = float(uniform() * 360.0);
        const std::pair<float, float> dir{std::min(theta, r.theta_max_deg), phi};
        auto key = name_key(dir);
        if (key.first == 0) key.second = 0;  // at the pole phi does not matter
        if (!seen.insert(key).second) continue;
        d.push_back(dir);
    }
    return d;
}

DirectionList parse_direction_list(std::string_view spec, std::string_view option,
                                   const RandomDirections& random) {
    const std::string opt(option);
    const DirectionList ubo = btf::ubo2003_directions();
    if (spec == "ubo2003") return ubo;
    if (spec == "grazing") return grazing_directions();
    if (spec.starts_with("random:")) {
        const std::string_view n = spec.substr(7);
        int count = 0;
        auto [ptr, ec] = std::from_chars(n.data(), n.data() + n.size(), count);
        if (ec != std::errc{} || ptr != n.data() + n.size() || n.empty())
            throw InputError(opt + " '" + std::string(spec) + "': expected random:N with N in 1..2000");
        return random_directions(count, random, option);
    }
    int count = 0;
    {
        auto [ptr, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), count);
        if (ec == std::errc{} && ptr == spec.data() + spec.size()) {
            if (count < 1 || count > int(ubo.size()))
                throw InputError(opt + " '" + std::string(spec) + "': expected a count in 1..81");
            DirectionList d;
            for (int i = 0; i < count; ++i)
                d.push_back(ubo[std::size_t(i) * ubo.size() / std::size_t(count)]);
            return d;
        }
    }
    DirectionList d;
    std::size_t pos = 0;
    while (pos <= spec.size()) {
        const std::size_t end = std::min(spec.find(';', pos), spec.size());
        const std::string_view item = spec.substr(pos, end - pos);
        const std::size_t comma = item.find(',');
        float t = 0.f, p = 0.f;
        if (comma == std::string_view::npos || !parse_number(item.substr(0, comma), t) ||
            !parse_number(item.substr(comma + 1), p))
            throw InputError(opt + " '" + std::string(spec) +
                             "': expected ubo2003, grazing, a count 1..81, random:N or a list "
                             "T,P;T,P;...");
        if (!(t >= 0.f && t < 90.f) || !(p >= 0.f && p <= 360.f))
            throw InputError(opt + " '" + std::string(item) +
                             "': theta must be in [0, 90) and phi in [0, 360] degrees");
        d.emplace_back(t, p);
        pos = end + 1;
    }
    check_unique(d, option);
    return d;
}

DirectionList filter_theta(const DirectionList& list, float max_theta_deg) {
    DirectionList out;
    for (const auto& d : list)
        if (d.first <= max_theta_deg) out.push_back(d);
    return out;
}

std::optional<ImageFormat> image_format_from_name(std::string_view name) {
    if (name == "png") return ImageFormat::Png;
    if (name == "jpg" || name == "jpeg") return ImageFormat::Jpg;
    if (name == "exr") return ImageFormat::Exr;
    return std::nullopt;
}

namespace {

const char* extension_of(ImageFormat f) {
    return f == ImageFormat::Png ? "png" : f == ImageFormat::Jpg ? "jpg" : "exr";
}

// Views outer, lights inner: the order of the UBO2003 folders, and the order in which the
// tracer shares primary hits.
btf::BtfDataset plan(int width, int height, bool tileable, const GenerateOptions& o) {
    if (width < 1 || height < 1) throw InputError("generate: empty image size");
    const DirectionList views = o.views.empty() ? btf::ubo2003_directions() : o.views;
    const DirectionList lights = o.lights.empty() ? btf::ubo2003_directions() : o.lights;
    btf::BtfDataset set;
    set.width = width;
    set.height = height;
    set.tileable = tileable;
    set.color_space = o.format == ImageFormat::Exr ? btf::ColorSpace::Linear : btf::ColorSpace::Srgb;
    for (const auto& v : views)
        for (const auto& l : lights) {
            btf::BtfSample s;
            s.light_theta = l.first;
            s.light_phi = l.second;
            s.view_theta = v.first;
            s.view_phi = v.second;
            s.file = btf::ubo2003_file_name(set.samples.size(), s, extension_of(o.format));
            set.samples.push_back(s);
        }
    return set;
}

// Creates the temporary folder next to `out` after checking that `out` may be replaced.
fs::path begin_output(const fs::path& out) {
    std::error_code ec;
    if (fs::exists(out, ec)) {
        if (!fs::is_directory(out, ec))
            throw InputError(out, "exists and is not a folder; refusing to replace it");
        const bool dataset = fs::exists(out / "btf.json", ec);
        if (!dataset && !fs::is_empty(out, ec))
            throw InputError(out, "exists and is not a BTF data set (no btf.json); refusing to "
                                  "replace it");
    }
    const fs::path base = out.filename().empty() ? out.parent_path() : out;  // "dir/"
    io::remove_stale_temporaries(base);
    const fs::path tmp = io::sibling_temp(base, "tmp");
    fs::create_directory(tmp, ec);  // beside the output: its parent must exist
    if (ec) throw InputError(tmp, "cannot create folder (" + ec.message() + ")");
    return tmp;
}

// Moves the finished set into place (the old set, if any, renamed aside first).
void commit_output(const fs::path& tmp, const fs::path& out) {
    io::replace_folder_with(tmp, out.filename().empty() ? out.parent_path() : out);
}

// Adds `"key": value` to the manifest write_manifest() just wrote, as its own line before
// "samples" (the manifest keeps one sample per line). The manifest is in the temporary folder,
// which is renamed into place only afterwards, so writing it in place is safe.
void add_manifest_field(const fs::path& root, const std::string& key,
                        const nlohmann::ordered_json& value) {
    const fs::path file = root / "btf.json";
    std::string text;
    {
        std::ifstream in(file, std::ios::binary);
        std::ostringstream ss;
        ss << in.rdbuf();
        text = ss.str();
        if (!in) throw InputError(file, "cannot read back the manifest to add \"" + key + "\"");
    }
    const std::string anchor = "\n  \"samples\": [";
    const std::size_t at = text.find(anchor);
    if (at == std::string::npos)
        throw InputError(file, "manifest has no \"samples\" line to add \"" + key + "\" before");
    text.insert(at + 1, "  " + nlohmann::ordered_json(key).dump() + ": " + value.dump() + ",\n");
    io::write_whole_file(file, text);
}

// `after_manifest(set)` may add to the manifest before the set is moved into place.
template <class Body, class AfterManifest = void (*)(const btf::BtfDataset&)>
btf::BtfDataset write_dataset(btf::BtfDataset set, const fs::path& out, Body&& body,
                              AfterManifest&& after_manifest = [](const btf::BtfDataset&) {}) {
    const fs::path tmp = begin_output(out);
    try {
        set.root = tmp;
        body(set);
        btf::write_manifest(set);
        // The mark that lets a later gen (or the output rule, lvst/io/output_policy.hpp)
        // replace this folder, and nothing it did not make.
        add_manifest_field(set.root, "written_by", "lvst gen");
        after_manifest(set);
    } catch (const InputError& e) {
        // Named as the user will find the set, not as its hidden temporary.
        const std::string why = io::shown_as(e.what(), tmp, out);
        std::error_code ec;
        fs::remove_all(tmp, ec);
        throw InputError(why);
    } catch (...) {
        std::error_code ec;
        fs::remove_all(tmp, ec);
        throw;
    }
    commit_output(tmp, out);
    set.root = out.filename().empty() ? out.parent_path() : out;
    return set;
}

}  // namespace

namespace {

// Rounded to 1e-5 texel so the manifest prints short numbers (far below any feature size).
double short_number(double v) { return std::round(v * 1e5) / 1e5; }

// The "truth" key: what the fitter must not know but tests may check it against.
nlohmann::ordered_json truth_json(const GroundTruthScene& scene, const VisibleHeights& vh) {
    nlohmann::ordered_json heights;
    nlohmann::ordered_json q = nlohmann::ordered_json::array();
    for (double v : vh.quantiles) q.push_back(short_number(v));
    heights["quantiles"] = std::move(q);
    heights["min"] = short_number(vh.min);
    heights["max"] = short_number(vh.max);
    heights["samples"] = vh.samples;
    nlohmann::ordered_json t;
    t["visible_heights"] = std::move(heights);
    t["capture"] = std::string(capture_mode_name(scene.capture()));
    t["preset"] = std::string(scene.preset_name());
    t["relief"] = short_number(scene.relief());
    t["bottom"] = short_number(scene.bottom());
    t["top"] = short_number(scene.top());
    t["period"] = {scene.period_width(), scene.period_height()};
    t["origin"] = {scene.origin_x(), scene.origin_y()};
    return t;
}

void add_truth_to_manifest(const fs::path& root, const nlohmann::ordered_json& truth) {
    add_manifest_field(root, "truth", truth);
}

}  // namespace

btf::BtfDataset generate_groundtruth_dataset(const GroundTruthScene& scene, const TraceOptions& trace,
                                        const GenerateOptions& options, const fs::path& out,
                                        Progress* progress) {
    validate(trace);
    const bool window = scene.capture() == CaptureMode::Window;
    btf::BtfDataset planned = plan(scene.width(), scene.height(), !window, options);
    if (window) {
        float most = 0.f;
        for (const btf::BtfSample& s : planned.samples) most = std::max({most, s.light_theta, s.view_theta});
        most = std::min(most, kMaxReachThetaDeg);
        if (most > scene.reach_theta() + 1e-3f)
            throw InputError("gen: the window's margin was built for directions up to theta " +
                             std::to_string(scene.reach_theta()) + " but the data set has one at " +
                             std::to_string(most) + " (set SceneOptions::max_theta_deg)");
    }
    const std::size_t n_lights = options.lights.empty() ? 81 : options.lights.size();
    nlohmann::ordered_json truth;
    return write_dataset(std::move(planned), out, [&](const btf::BtfDataset& set) {
        const std::size_t n_views = set.samples.size() / n_lights;
        if (progress) progress->begin("gen: tracing", double(set.samples.size()));
        std::vector<glm::vec3> lights(n_lights);
        for (std::size_t l = 0; l < n_lights; ++l) lights[l] = set.samples[l].directions().wi;
        // The truth keeps every camera-ray sample up to ~4 M of them, else every stride-th one
        // (a fixed subsample: the quantiles stay deterministic and memory bounded).
        const int n_spp = int(std::lround(std::sqrt(double(trace.spp))));
        const std::size_t per_view = std::size_t(set.width) * set.height * std::size_t(n_spp * n_spp);
        const std::size_t stride = std::max<std::size_t>(1, (per_view * n_views + (1u << 22) - 1) >> 22);
        std::vector<float> kept, view_heights;
        kept.reserve(per_view * n_views / stride + 1);
        for (std::size_t v = 0; v < n_views; ++v) {
            const btf::BtfSample& first = set.samples[v * n_lights];
            const auto images = render_groundtruth_view(scene, first.directions().wo, lights, trace,
                                                        options.threads, &view_heights);
            for (std::size_t k = (stride - (v * per_view) % stride) % stride; k < view_heights.size(); k += stride)
                kept.push_back(view_heights[k]);
            parallel_for(n_lights, options.threads, 1, [&](std::size_t b, std::size_t e) {
                for (std::size_t l = b; l < e; ++l) {
                    const btf::BtfSample& s = set.samples[v * n_lights + l];
                    btf::write_sample_image(set.root / s.file, images[l], set.color_space);
                }
            });
            if (progress) progress->update(double((v + 1) * n_lights));
        }
        if (progress)
            progress->end("gen: " + std::to_string(set.samples.size()) + " images of " +
                          std::to_string(set.width) + "x" + std::to_string(set.height));
        truth = truth_json(scene, visible_height_quantiles(std::move(kept)));
    }, [&](const btf::BtfDataset& set) { add_truth_to_manifest(set.root, truth); });
}

btf::BtfDataset generate_model_dataset(const Material& material, const EvalOptions& eval,
                                  const GenerateOptions& options, const fs::path& out,
                                  Progress* progress) {
    validate(material, "material");
    btf::BtfDataset planned = plan(material.width, material.height, material.tileable, options);
    return write_dataset(std::move(planned), out, [&](const btf::BtfDataset& set) {
        if (progress) progress->begin("gen: rendering the model", double(set.samples.size()));
        std::atomic<std::size_t> done{0};
        // One image per task: the images are small and independent.
        parallel_for(set.samples.size(), options.threads, 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) {
                const btf::BtfSample& s = set.samples[k];
                const RgbImage img = render_rectified(material, s.directions(), eval);
                btf::write_sample_image(set.root / s.file, img, set.color_space);
                const std::size_t d = done.fetch_add(1) + 1;
                if (progress) progress->update(double(d));
            }
        });
        if (progress)
            progress->end("gen: " + std::to_string(set.samples.size()) + " model images of " +
                          std::to_string(set.width) + "x" + std::to_string(set.height));
    });
}

// ----- the recorded truth -----

VisibleHeights visible_height_quantiles(std::vector<float> heights) {
    std::erase_if(heights, [](float h) { return !std::isfinite(h); });
    if (heights.empty()) throw InputError("visible heights: no camera ray hit anything");
    std::sort(heights.begin(), heights.end());
    VisibleHeights v;
    v.samples = heights.size();
    v.min = heights.front();
    v.max = heights.back();
    v.quantiles.resize(101);
    const double last = double(heights.size() - 1);
    for (int k = 0; k <= 100; ++k) {
        // Linear interpolation between order statistics (the "type 7" quantile of R/NumPy).
        const double pos = last * double(k) / 100.0;
        const std::size_t i = std::min(std::size_t(pos), heights.size() - 1);
        const std::size_t j = std::min(i + 1, heights.size() - 1);
        v.quantiles[std::size_t(k)] = double(heights[i]) + (pos - double(i)) * double(heights[j] - heights[i]);
    }
    return v;
}

VisibleHeights read_truth_visible_heights(const fs::path& dataset) {
    std::error_code ec;
    const fs::path file = fs::is_directory(dataset, ec) ? dataset / "btf.json" : dataset;
    nlohmann::json j;
    {
        std::ifstream in(file, std::ios::binary);
        if (!in) throw InputError(file, std::string("cannot open manifest: ") + std::strerror(errno));
        try {
            j = nlohmann::json::parse(in);
        } catch (const nlohmann::json::exception& e) {
            throw InputError(file, "malformed JSON (" + io::without_library_tag(e.what()) + ")");
        }
    }
    auto bad = [&](const std::string& problem) -> VisibleHeights {
        throw InputError(file, "field 'truth.visible_heights' " + problem);
    };
    if (!j.is_object() || !j.contains("truth") || !j["truth"].is_object() ||
        !j["truth"].contains("visible_heights"))
        return bad("is missing (only sets made by lvst gen PRESET record it)");
    const auto& h = j["truth"]["visible_heights"];
    if (!h.is_object() || !h.contains("quantiles") || !h["quantiles"].is_array() ||
        h["quantiles"].size() != 101)
        return bad("must hold 101 quantiles");
    VisibleHeights v;
    for (const auto& q : h["quantiles"]) {
        if (!q.is_number()) return bad("has a quantile that is not a number");
        v.quantiles.push_back(q.get<double>());
    }
    if (!std::is_sorted(v.quantiles.begin(), v.quantiles.end())) return bad("quantiles must not decrease");
    v.min = h.value("min", v.quantiles.front());
    v.max = h.value("max", v.quantiles.back());
    v.samples = h.value("samples", std::size_t(0));
    return v;
}

double truth_height_coverage(const fs::path& dataset, float bottom, float top) {
    const VisibleHeights v = read_truth_visible_heights(dataset);
    if (!(bottom <= top)) return 0.0;
    const std::vector<double>& q = v.quantiles;
    const double n = double(q.size() - 1);
    // F(z) = fraction <= z: from the last quantile <= z, linearly toward the next one.
    auto at_most = [&](double z) {
        const auto it = std::upper_bound(q.begin(), q.end(), z);
        if (it == q.begin()) return 0.0;
        const std::size_t i = std::size_t(it - q.begin()) - 1;
        if (i + 1 == q.size()) return 1.0;
        return (double(i) + (z - q[i]) / (q[i + 1] - q[i])) / n;
    };
    // F(z-) = fraction < z: from the first quantile >= z, linearly back toward the previous one,
    // so a run of equal quantiles at z (a plane) counts as inside [z, ...].
    auto below = [&](double z) {
        const auto it = std::lower_bound(q.begin(), q.end(), z);
        if (it == q.end()) return 1.0;
        const std::size_t i = std::size_t(it - q.begin());
        if (i == 0) return 0.0;
        return (double(i) - (q[i] - z) / (q[i] - q[i - 1])) / n;
    };
    return std::clamp(at_most(top) - below(bottom), 0.0, 1.0);
}

}  // namespace lvst::groundtruth
