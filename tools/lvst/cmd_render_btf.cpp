// `lvst render-btf M.lvst --like DIR -o OUT`: one rectified image per sample of DIR, rendered
// with the model, under the same relative file names and format, so the folders compare file
// by file (README.md, "The command line"). OUT also gets a btf.json, so it is a data set in its
// own right; its "rendered_from" key marks the folder as this command's, the one kind of folder
// it replaces.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/ubo2014.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/io/text_file.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "commands.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

struct RenderBtfOptions {
    std::string material;
    std::string like;
    std::string output;
    bool no_shadows = false;
    float theta_cap = 85.f;
};

// Whether `folder` is empty or a previous render-btf output, the two kinds of existing
// folder this command may replace (README.md, "The command line": nothing else existing is
// overwritten).
bool replaceable(const fs::path& folder) {
    std::error_code ec;
    if (fs::is_empty(folder, ec) && !ec) return true;
    std::ifstream in(folder / "btf.json", std::ios::binary);
    if (!in) return false;
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    return j.is_object() && j.contains("rendered_from");
}

// Renders every sample of `set` into the new folder `out`, with its btf.json.
void render_into(const RenderBtfOptions& o, const lvst::Material& m,
                 const lvst::btf::BtfDataset& set, const fs::path& out, lvst::Progress& progress,
                 const std::string& shown) {
    fs::create_directory(out);  // a sibling of the output, whose parent check_output saw
    lvst::EvalOptions eval;
    eval.shadows = !o.no_shadows;
    eval.theta_cap_deg = o.theta_cap;
    progress.begin("render-btf", static_cast<double>(set.samples.size()));
    std::atomic<std::size_t> done{0};
    std::atomic<std::size_t> clamped{0};  // pixels whose lookups left what the layers hold
    // Parallel over samples, each rendered on one thread: images are independent.
    lvst::parallel_for(set.samples.size(), lvst::tool::global_options().threads, 1,
                       [&](std::size_t begin, std::size_t end) {
                           for (std::size_t k = begin; k < end; ++k) {
                               const auto& s = set.samples[k];
                               lvst::EvalOptions e = eval;
                               e.incident_radiance = s.incident_radiance;
                               lvst::ValidityMask valid;
                               const lvst::RgbImage img =
                                   lvst::render_rectified(m, s.directions(), e, {}, &valid);
                               clamped += static_cast<std::size_t>(
                                   std::count(valid.begin(), valid.end(), 0));
                               const fs::path file = out / s.file;
                               lvst::btf::write_sample_image(file, img, set.color_space);
                               progress.update(static_cast<double>(++done));
                           }
                       });
    progress.end(std::to_string(set.samples.size()) + " images written to " + shown);
    if (const std::size_t c = clamped.load(); c > 0) {
        // Say so when renders needed texels the material does not hold (docs/model.md,
        // "Layers beyond the window"): those pixels continue the layers' edges.
        const double share = 100.0 * double(c) /
                             (double(set.samples.size()) * double(m.width) * double(m.height));
        char line[200];
        std::snprintf(line, sizeof line,
                      "note: %.2f%% of the pixels look beyond the texels the layers hold (%s); "
                      "they continue the layers' edges",
                      share, m.tileable ? "tileable" : "directions more oblique than the fit's");
        progress.note(line);
    }
    lvst::btf::BtfDataset rendered = set;
    rendered.root = out;
    rendered.width = m.width;
    rendered.height = m.height;
    rendered.tileable = m.tileable;
    lvst::btf::write_manifest(rendered);
    // The marker that lets a later run replace this folder (and nothing else).
    const fs::path manifest = out / "btf.json";
    nlohmann::json j;
    {
        std::ifstream in(manifest, std::ios::binary);
        j = nlohmann::json::parse(in);
    }
    j["rendered_from"] = {{"material", lvst::tool::resolved(o.material).string()},
                          {"like", lvst::tool::resolved(o.like).string()}};
    lvst::io::write_text_file(manifest, j.dump(2) + "\n");
}

void run(const RenderBtfOptions& o) {
    // The output is checked before anything is read or rendered: a refused run costs nothing.
    const fs::path out = lvst::tool::resolved(o.output);
    // --like may name the manifest itself; its folder is what must not be written into. A
    // UBO2014 .btf is one file: only the file itself must stay out of the output.
    const bool like_is_btf_file = lvst::btf::is_ubo2014_file(o.like);
    const fs::path like_folder = lvst::tool::resolved(
        fs::is_regular_file(o.like) && !like_is_btf_file ? fs::path(o.like).parent_path()
                                                         : fs::path(o.like));
    for (const auto& [path, what] : {std::pair{like_folder, "--like data set"},
                                     std::pair{lvst::tool::resolved(o.material), "material"}}) {
        if (lvst::tool::is_within(out, path))
            throw lvst::InputError(o.output, std::string("is the ") + what +
                                                 " folder or lies inside it; choose another "
                                                 "output folder");
        if (lvst::tool::is_within(path, out))
            throw lvst::InputError(o.output, std::string("holds the ") + what +
                                                 " folder; choose another output folder");
    }
    if (fs::exists(out) && !fs::is_directory(out))
        throw lvst::InputError(o.output, "exists and is not a folder");
    if (fs::is_directory(out) && !replaceable(out))
        throw lvst::InputError(o.output,
                               "exists, is not empty and is not a render-btf output (no btf.json "
                               "with \"rendered_from\"); not overwriting it");
    if (!out.has_parent_path() || out.parent_path() == out)
        throw lvst::InputError(o.output, "cannot be a root folder");
    // The rest of the output rule: the parent exists and takes a new folder.
    lvst::io::check_output(o.output, lvst::io::OutputKind::DataSet,
                           {{like_folder, "--like data set"}, {o.material, "material"}});

    const lvst::Material m = lvst::read_material(o.material);
    auto progress = lvst::tool::make_progress();
    lvst::btf::OpenOptions open_options;
    open_options.threads = lvst::tool::global_options().threads;
    // A UBO2014 .btf gives its directions; the renders are linear EXR, as its data are HDR.
    lvst::btf::BtfDataset set =
        lvst::btf::is_ubo2014_file(o.like)
            ? lvst::btf::describe_as_dataset(lvst::btf::Ubo2014File::open(o.like), ".exr")
            : lvst::btf::open_dataset(o.like, open_options, progress.get());
    if (set.width != m.width || set.height != m.height)
        progress->note("note: material is " + std::to_string(m.width) + "x" +
                       std::to_string(m.height) + ", data set " + std::to_string(set.width) + "x" +
                       std::to_string(set.height) + "; rendering at the material's size");
    // Everything is rendered into a hidden sibling and renamed into place at the end, so an
    // interrupted run leaves the old output (or none) whole, never a mix of both.
    std::error_code ec;
    lvst::io::remove_stale_temporaries(out);
    const fs::path temp = lvst::io::sibling_temp(out, "render-tmp");
    try {
        render_into(o, m, set, temp, *progress, o.output);
    } catch (const lvst::InputError& e) {
        // Named as the user will find the set, not as its hidden temporary.
        const std::string why = lvst::io::shown_as(e.what(), temp, o.output);
        fs::remove_all(temp, ec);
        throw lvst::InputError(why);
    } catch (...) {
        fs::remove_all(temp, ec);
        throw;
    }
    lvst::io::replace_folder_with(temp, out, o.output);
}

}  // namespace

LVST_COMMAND(40, [](CLI::App& app) {
    auto* sub = app.add_subcommand(
        "render-btf", "render a material for every (light, view) pair of a data set");
    auto o = std::make_shared<RenderBtfOptions>();
    sub->add_option("material", o->material, "the .lvst material")->required();
    sub->add_option("--like", o->like, "data set whose directions and file names to use")
        ->required();
    sub->add_option("-o,--output", o->output, "output folder")->required();
    sub->add_flag("--no-shadows", o->no_shadows, "render without cast shadows");
    sub->add_option("--theta-cap", o->theta_cap, "cap on theta for parallax, degrees")
        ->capture_default_str()
        ->check(lvst::tool::real_in(0.0, 89.9, "degrees"));
    sub->callback([o] { run(*o); });
});
