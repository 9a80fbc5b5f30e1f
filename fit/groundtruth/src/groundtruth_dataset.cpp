// Direction samplings and the writing of generated data sets (ray traced or rendered from a known
// LVST) in the UBO2003 layout with a btf.json manifest.
#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <system_error>

#include <unistd.h>

#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/parallel.hpp>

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

DirectionList parse_direction_list(std::string_view spec, std::string_view option) {
    const std::string opt(option);
    const DirectionList ubo = btf::ubo2003_directions();
    if (spec == "ubo2003") return ubo;
    if (spec == "grazing") return grazing_directions();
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
                             "': expected ubo2003, grazing, a count 1..81 or a list T,P;T,P;...");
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
    static std::atomic<unsigned> counter{0};
    char tag[40];
    std::snprintf(tag, sizeof tag, ".tmp-%d-%u", int(::getpid()), counter.fetch_add(1));
    fs::path name = out.filename();
    if (name.empty()) name = out.parent_path().filename();  // "dir/"
    const fs::path base = out.filename().empty() ? out.parent_path() : out;
    const fs::path tmp = base.parent_path() / (name.string() + tag);
    fs::create_directories(tmp, ec);
    if (ec) throw InputError(tmp, "cannot create folder (" + ec.message() + ")");
    return tmp;
}

// Moves the finished set into place: the old set (if any) is renamed aside first, so `out`
// is never missing a complete set for longer than between two renames.
void commit_output(const fs::path& tmp, const fs::path& out_in) {
    const fs::path out = out_in.filename().empty() ? out_in.parent_path() : out_in;
    std::error_code ec;
    fs::path old;
    if (fs::exists(out, ec)) {
        const std::string tag = tmp.filename().string().substr(out.filename().string().size());
        old = out.parent_path() / (out.filename().string() + ".old" + tag);
        fs::rename(out, old, ec);
        if (ec) throw InputError(out, "cannot replace (" + ec.message() + ")");
    }
    fs::rename(tmp, out, ec);
    if (ec) {
        if (!old.empty()) fs::rename(old, out, ec);
        throw InputError(out, "cannot move the new data set into place");
    }
    if (!old.empty()) fs::remove_all(old, ec);
}

template <class Body>
btf::BtfDataset write_dataset(btf::BtfDataset set, const fs::path& out, Body&& body) {
    const fs::path tmp = begin_output(out);
    try {
        set.root = tmp;
        body(set);
        btf::write_manifest(set);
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

btf::BtfDataset generate_groundtruth_dataset(const GroundTruthScene& scene, const TraceOptions& trace,
                                        const GenerateOptions& options, const fs::path& out,
                                        Progress* progress) {
    validate(trace);
    btf::BtfDataset planned = plan(scene.width(), scene.height(), true, options);
    const std::size_t n_lights = options.lights.empty() ? 81 : options.lights.size();
    return write_dataset(std::move(planned), out, [&](const btf::BtfDataset& set) {
        const std::size_t n_views = set.samples.size() / n_lights;
        if (progress) progress->begin("gen: tracing", double(set.samples.size()));
        std::vector<glm::vec3> lights(n_lights);
        for (std::size_t l = 0; l < n_lights; ++l) lights[l] = set.samples[l].directions().wi;
        for (std::size_t v = 0; v < n_views; ++v) {
            const btf::BtfSample& first = set.samples[v * n_lights];
            const auto images = render_groundtruth_view(scene, first.directions().wo, lights, trace,
                                                        options.threads);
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
    });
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
                const RgbImage img = render_rectified(material, s.directions(), eval, 1);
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

}  // namespace lvst::groundtruth
