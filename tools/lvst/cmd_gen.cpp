// `lvst gen`: ground-truth BTF data sets (SPEC §7-8). Either a ray-traced preset of a true 3-D
// material, or (--from) the model's rendering of a known LVST, for solver tests.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/material_io.hpp>

#include "commands.hpp"
#include "tool_common.hpp"

namespace lvst::tool {
namespace {

struct GenArgs {
    std::string preset;
    std::string output;
    std::string from;
    std::string size = "64";
    std::uint64_t seed = 1;
    std::optional<float> relief, thickness, scale, ambient;
    int spp = 4;
    std::string views = "ubo2003", lights = "ubo2003";
    bool grazing = false;
    std::optional<float> view_theta_max, light_theta_max;
    std::string format = "png";
    bool no_shadows = false;
    bool list = false;
};

void print_presets() {
    for (const auto& p : groundtruth::groundtruth_presets())
        std::printf("%-8s %s\n", std::string(p.name).c_str(), std::string(p.description).c_str());
}

void run_gen(const GenArgs& a) {
    if (a.list) {
        print_presets();
        return;
    }
    const bool from_model = !a.from.empty();
    if (from_model == !a.preset.empty())
        throw InputError("gen: give either a PRESET or --from M.lvst (see lvst gen --list)");
    if (a.output.empty()) throw InputError("gen: -o DIR is required");

    groundtruth::GenerateOptions g;
    g.threads = global_options().threads;
    const auto format = groundtruth::image_format_from_name(a.format);
    if (!format) throw InputError("--format '" + a.format + "': expected png, jpg or exr");
    g.format = *format;
    g.views = a.grazing ? groundtruth::grazing_directions() : groundtruth::parse_direction_list(a.views, "--views");
    g.lights = groundtruth::parse_direction_list(a.lights, "--lights");
    if (a.view_theta_max) g.views = groundtruth::filter_theta(g.views, *a.view_theta_max);
    if (a.light_theta_max) g.lights = groundtruth::filter_theta(g.lights, *a.light_theta_max);
    if (g.views.empty() || g.lights.empty())
        throw InputError("gen: the theta limits leave no view or no light direction");

    auto progress = make_progress();
    const auto t0 = std::chrono::steady_clock::now();
    btf::BtfDataset set;
    if (from_model) {
        const Material m = read_material(a.from);
        EvalOptions eval;
        eval.shadows = !a.no_shadows;
        set = groundtruth::generate_model_dataset(m, eval, g, a.output, progress.get());
    } else {
        const auto preset = groundtruth::groundtruth_preset_from_name(a.preset);
        if (!preset)
            throw InputError("gen: unknown preset '" + a.preset + "' (lvst gen --list shows them)");
        groundtruth::SceneOptions so;
        const glm::ivec2 size = parse_size(a.size, "--size");
        so.width = size.x;
        so.height = size.y;
        so.seed = a.seed;
        so.relief = a.relief;
        so.thickness = a.thickness;
        so.scale = a.scale;
        const groundtruth::GroundTruthScene scene = groundtruth::make_groundtruth_scene(*preset, so);
        groundtruth::TraceOptions trace;
        trace.spp = a.spp;
        trace.seed = a.seed;
        trace.shadows = !a.no_shadows;
        trace.ambient = a.ambient;
        set = groundtruth::generate_groundtruth_dataset(scene, trace, g, a.output, progress.get());
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[256];
    std::snprintf(line, sizeof line, "gen: wrote %zu images (%dx%d, %zu views x %zu lights) to %s in %.1f s",
                  set.samples.size(), set.width, set.height, g.views.size(), g.lights.size(),
                  set.root.string().c_str(), seconds);
    progress->note(line);
}

}  // namespace

LVST_COMMAND(10, [](CLI::App& app) {
    auto args = std::make_shared<GenArgs>();
    auto* sub = app.add_subcommand(
        "gen", "ray trace a ground-truth BTF of a 3-D material preset (or render one from an LVST "
               "with --from) in the UBO2003 layout with a btf.json manifest");
    sub->add_option("preset", args->preset, "carpet | pebbles | weave | plane | holes (--list)");
    sub->add_option("-o,--output", args->output, "output data set folder");
    auto* from = sub->add_option("--from", args->from,
                                 "render this .lvst with the model instead of a preset");
    sub->add_flag("--list", args->list, "list the presets and their parameters");
    sub->add_option("--size", args->size, "tile size WxH or N (the scene's period)")
        ->capture_default_str();
    sub->add_option("--seed", args->seed, "seed of the geometry, textures and jitter")
        ->capture_default_str();
    sub->add_option("--height", args->relief, "relief of the preset in texels (see --list)");
    sub->add_option("--thickness", args->thickness, "fibre/thread radius or plane gap (see --list)");
    sub->add_option("--scale", args->scale, "feature spacing or size in texels (see --list)");
    sub->add_option("--ambient", args->ambient, "constant ambient term (default: the preset's)");
    sub->add_option("--spp", args->spp, "samples per pixel, a square number (antialiasing)")
        ->capture_default_str();
    sub->add_option("--views", args->views,
                    "view directions: ubo2003 | N (1..81 of them) | grazing | T,P;T,P;...")
        ->capture_default_str();
    sub->add_option("--lights", args->lights, "light directions, same forms as --views")
        ->capture_default_str();
    sub->add_flag("--grazing", args->grazing, "views at theta 76, 78, 80 (12 phis each)");
    sub->add_option("--view-theta-max", args->view_theta_max, "drop views beyond this theta");
    sub->add_option("--light-theta-max", args->light_theta_max, "drop lights beyond this theta");
    sub->add_option("--format", args->format, "png | jpg (8-bit sRGB) | exr (half linear)")
        ->capture_default_str();
    sub->add_flag("--no-shadows", args->no_shadows, "no cast shadows");
    // Scene and tracer options mean nothing for a material rendered by the model.
    for (const char* name : {"--size", "--seed", "--height", "--thickness", "--scale", "--ambient", "--spp"})
        from->excludes(sub->get_option(name));
    sub->callback([args] { run_gen(*args); });
});

}  // namespace lvst::tool
