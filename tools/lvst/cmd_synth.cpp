// `lvst synth M.lvst -o BIG.lvst --size WxH [--tileable] [--seed S] [--patch P] [--overlap O]
// [--map FILE]`: patch-based synthesis of a larger (or smaller, or non-square) material from an
// exemplar material. Writes the material and the exemplar-coordinate map, both atomically.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/synth/coord_map.hpp>
#include <lvst/synth/synthesize.hpp>

#include <unistd.h>

#include "commands.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

struct SynthArgs {
    std::string input;
    std::string output;
    std::string size;
    std::string map;  // empty: <output>/synth_map.exr
    bool tileable = false;
    std::uint64_t seed = 1;
    int patch = 0;
    int overlap = 0;
    bool brute_force = false;
    float normal_weight = 0.f;
    std::string features = "all";
};

// Where the map goes: --map, or by default OUTPUT/synth_map.exr.
fs::path default_map_path(const fs::path& out) { return out / "synth_map.exr"; }

// Takes the arguments; checks that the output material and the map may be written, before
// anything is read. A map inside either material folder could replace one of its layers or its
// material.json; the default name in the output folder is the one such place it belongs.
void check_outputs(const SynthArgs& a, const fs::path& in, const fs::path& out) {
    lvst::io::check_output(out, lvst::io::OutputKind::MaterialFolder, {{in, "exemplar"}});
    if (a.map.empty()) return;
    const fs::path default_map = default_map_path(out);
    if (lvst::tool::is_within(a.map, in))
        throw lvst::InputError(a.map, "--map lies inside the exemplar " + in.string() +
                                          "; choose a path outside it");
    if (lvst::tool::is_within(a.map, out) &&
        lvst::tool::resolved(a.map) != lvst::tool::resolved(default_map))
        throw lvst::InputError(a.map, "--map lies inside the output material " + out.string() +
                                          "; leave --map out for " + default_map.string() +
                                          ", or choose a path outside it");
    if (!lvst::tool::is_within(a.map, out))
        lvst::io::check_output(a.map, lvst::io::OutputKind::CoordinateMap,
                               {{in, "exemplar"}, {out, "output material"}});
}

// The output lives in memory while it is made and written (its planes, the map, the write's
// half-float copy of a layer): refuse up front what this machine cannot hold, rather than swap
// for minutes and fail.
void check_memory(const lvst::Material& exemplar, glm::ivec2 size, const std::string& size_arg) {
    const double texels = double(size.x) * double(size.y);
    const double needed =
        texels * (double(exemplar.layer_count()) * exemplar.channels() * 4.0 + 2.0 * 4.0) +
        texels * exemplar.channels() * 2.0;
    const double physical = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGE_SIZE));
    if (physical > 0.0 && needed > 0.75 * physical) {
        char line[256];
        std::snprintf(line, sizeof line,
                      "a %dx%d material of %d layer(s) needs about %.1f GB while it is made; this "
                      "machine has %.1f GB (at most 3/4 of it is used)",
                      size.x, size.y, exemplar.layer_count(), needed / 1e9, physical / 1e9);
        throw lvst::InputError("--size " + size_arg, line);
    }
}

// The command line's choices as synthesis options.
lvst::synth::SynthOptions synth_options(const SynthArgs& a, glm::ivec2 size) {
    lvst::synth::SynthOptions o;
    o.width = size.x;
    o.height = size.y;
    o.tileable = a.tileable;
    o.seed = a.seed;
    o.patch = a.patch;
    o.overlap = a.overlap;
    o.normal_weight = a.normal_weight;
    o.features = a.features == "a-kd" ? lvst::synth::FeatureSet::AttenuationKd
                                      : lvst::synth::FeatureSet::AllPlanes;
    o.search = a.brute_force ? lvst::synth::CandidateSearch::BruteForce
                             : lvst::synth::CandidateSearch::Flann;
    o.threads = lvst::tool::global_options().threads;
    return o;
}

// Synthesizes the material; it keeps the exemplar's fit information, its source naming the
// command that made it.
lvst::synth::SynthResult synthesize_material(const lvst::Material& exemplar, const fs::path& in,
                                             const lvst::synth::SynthOptions& o,
                                             lvst::Progress& progress) {
    lvst::synth::SynthResult r = lvst::synth::synthesize(exemplar, o, progress);
    r.material.fit = exemplar.fit;
    r.material.fit.source = "lvst synth " + in.filename().string() + " --size " +
                            std::to_string(o.width) + "x" + std::to_string(o.height) +
                            (o.tileable ? " --tileable" : "") + " --seed " + std::to_string(o.seed) +
                            (exemplar.fit.source.empty() ? "" : " (exemplar from " + exemplar.fit.source + ")");
    return r;
}

// Writes the material and the map. The map is written first, beside the output (the default
// one lives in the material folder, which write_material replaces whole), and moved into place
// once the material is: a map that cannot be written leaves the old material and map as they
// were.
void write_outputs(const lvst::synth::SynthResult& r, const fs::path& out, const fs::path& map,
                   lvst::Progress& progress) {
    progress.begin("synth: writing " + std::to_string(r.material.layer_count()) + " layer(s)", 1.0);
    const fs::path shown_out = lvst::tool::resolved(out);
    const fs::path map_temp =
        lvst::tool::is_within(map, out)
            ? lvst::io::sibling_temp(shown_out.parent_path() /
                                         (shown_out.filename().string() + "_synth_map.exr"),
                                     "tmp", /*keep_extension=*/true)
            : lvst::io::sibling_temp(map, "tmp", /*keep_extension=*/true);
    const auto discard_map = [&] {
        std::error_code ec;
        fs::remove(map_temp, ec);
    };
    try {
        lvst::synth::write_coord_map(r.map, map_temp);
        lvst::write_material(r.material, out);
    } catch (const lvst::InputError& e) {
        discard_map();
        // Named as the user gave it, not by its hidden temporary.
        std::string why = e.what();
        const std::string hidden = map_temp.string();
        for (std::size_t at = why.find(hidden); at != std::string::npos; at = why.find(hidden, at))
            why.replace(at, hidden.size(), map.string());
        throw lvst::InputError(why);
    } catch (...) {
        discard_map();
        throw;
    }
    lvst::io::replace_with(map_temp, map);
    progress.end();
}

// One line: sizes, patches and where the time went.
void report(const lvst::synth::SynthResult& r, const lvst::Material& exemplar,
            const lvst::synth::SynthOptions& o, const fs::path& map, lvst::Progress& progress) {
    const auto& s = r.stats;
    char line[512];
    std::snprintf(line, sizeof line,
                  "synth: %dx%d%s from %dx%d, %d patches of %d (overlap %d), %.2f s "
                  "(index %.2f, place %.2f, gather %.2f), mean overlap error %.4g; map %s",
                  o.width, o.height, o.tileable ? " tileable" : "", exemplar.width, exemplar.height,
                  s.patches, s.patch, s.overlap, s.seconds_index + s.seconds_place + s.seconds_apply,
                  s.seconds_index, s.seconds_place, s.seconds_apply, s.mean_overlap_error,
                  map.string().c_str());
    progress.note(line);
}

void run(const SynthArgs& a) {
    const glm::ivec2 size = lvst::tool::parse_size(a.size, "--size");
    const fs::path in(a.input), out(a.output);
    const fs::path map = a.map.empty() ? default_map_path(out) : fs::path(a.map);
    check_outputs(a, in, out);
    const lvst::Material exemplar = lvst::read_material(in);
    check_memory(exemplar, size, a.size);
    const lvst::synth::SynthOptions o = synth_options(a, size);
    auto progress = lvst::tool::make_progress();
    const lvst::synth::SynthResult r = synthesize_material(exemplar, in, o, *progress);
    write_outputs(r, out, map, *progress);
    report(r, exemplar, o, map, *progress);
}

}  // namespace

LVST_COMMAND(60, [](CLI::App& app) {
    auto* sub = app.add_subcommand(
        "synth", "synthesize a material of any size from an exemplar material (patch-based)");
    auto a = std::make_shared<SynthArgs>();
    sub->add_option("material", a->input, "the exemplar (.lvst folder)")->required();
    sub->add_option("-o,--output", a->output, "the synthesized material (.lvst folder)")->required();
    sub->add_option("--size", a->size, "output size WxH in texels (or N for NxN)")->required();
    sub->add_flag("--tileable", a->tileable, "make the output wrap seamlessly (toroidal)");
    sub->add_option("--seed", a->seed, "random seed (the result is a function of it)");
    sub->add_option("--patch", a->patch, "patch side in texels (default: half the exemplar, 8..32)")
        ->check(lvst::tool::integer_in(0, 65536, "texels"));
    sub->add_option("--overlap", a->overlap, "overlap of neighbouring patches (default: patch/4)")
        ->check(lvst::tool::integer_in(0, 65536, "texels"));
    sub->add_option("--map", a->map,
                    "where to write the exemplar-coordinate map, a float OpenEXR with channels x, y "
                    "(default: OUTPUT/synth_map.exr)");
    sub->add_option("--features", a->features,
                    "what seams are matched on: all (every plane of every layer, each against its "
                    "own typical step between neighbours; default) or a-kd (a and Kd of every "
                    "layer, unit variance each)")
        ->check(CLI::IsMember({"all", "a-kd"}));
    sub->add_option("--normal-weight", a->normal_weight,
                    "with --features a-kd: also match normals, with this weight (default 0)")
        ->check(lvst::tool::real_in(0.0, 1e6, ""));
    sub->add_flag("--brute-force", a->brute_force,
                  "exact search over every candidate instead of FLANN (slow; for comparison)");
    sub->callback([a] { run(*a); });
});
