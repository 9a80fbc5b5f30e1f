// `lvst render-btf M.lvst --like DIR -o OUT`: one rectified image per sample of DIR, rendered
// with the model, under the same relative file names and format, so the folders compare file
// by file (SPEC §7). OUT also gets a btf.json, so it is a data set in its own right.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/material_io.hpp>
#include <lvst/runtime/parallel.hpp>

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

void run(const RenderBtfOptions& o) {
    const lvst::Material m = lvst::read_material(o.material);
    auto progress = lvst::tool::make_progress();
    lvst::btf::OpenOptions open_options;
    open_options.threads = lvst::tool::global_options().threads;
    lvst::btf::BtfDataset set = lvst::btf::open_dataset(o.like, open_options, progress.get());
    if (set.width != m.width || set.height != m.height)
        progress->note("note: material is " + std::to_string(m.width) + "x" +
                       std::to_string(m.height) + ", data set " + std::to_string(set.width) + "x" +
                       std::to_string(set.height) + "; rendering at the material's size");
    const fs::path out(o.output);
    if (fs::exists(out) && !fs::is_directory(out))
        throw lvst::InputError(out, "exists and is not a folder");
    fs::create_directories(out);

    lvst::EvalOptions eval;
    eval.shadows = !o.no_shadows;
    eval.theta_cap_deg = o.theta_cap;
    progress->begin("render-btf", static_cast<double>(set.samples.size()));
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
                                   lvst::render_rectified(m, s.directions(), e, 1, &valid);
                               clamped += static_cast<std::size_t>(
                                   std::count(valid.begin(), valid.end(), 0));
                               const fs::path file = out / s.file;
                               fs::create_directories(file.parent_path());
                               lvst::btf::write_sample_image(file, img, set.color_space);
                               progress->update(static_cast<double>(++done));
                           }
                       });
    progress->end(std::to_string(set.samples.size()) + " images written to " + out.string());
    if (const std::size_t c = clamped.load(); c > 0) {
        // Say so when renders needed texels the material does not hold (SPEC §2): those
        // pixels continue the layers' edges.
        const double share = 100.0 * double(c) /
                             (double(set.samples.size()) * double(m.width) * double(m.height));
        char line[200];
        std::snprintf(line, sizeof line,
                      "note: %.2f%% of the pixels look beyond the texels the layers hold (%s); "
                      "they continue the layers' edges",
                      share, m.tileable ? "tileable" : "directions more oblique than the fit's");
        progress->note(line);
    }
    lvst::btf::BtfDataset rendered = set;
    rendered.root = out;
    rendered.width = m.width;
    rendered.height = m.height;
    rendered.tileable = m.tileable;
    lvst::btf::write_manifest(rendered);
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
        ->check(CLI::Range(0.f, 89.9f));
    sub->callback([o] { run(*o); });
});
