// `lvst pack M.lvst -o M.lvstpack`: the packed in-memory form of a material as one file, for
// engines that read assets from memory (lvst/runtime/material_pack.hpp, docs/format.md).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/output_policy.hpp>
#include <lvst/io/packed_file.hpp>
#include <lvst/runtime/error.hpp>

#include "commands.hpp"

namespace fs = std::filesystem;

namespace {

struct PackArgs {
    std::string input;
    std::string output;
    bool float32 = false;
};

void run_pack(const PackArgs& a) {
    const fs::path in(a.input), out(a.output);
    lvst::io::check_output(out, lvst::io::OutputKind::PackedMaterial, {{in, "material"}});
    const lvst::Material m = lvst::read_material(in);
    const lvst::PackScalar scalar = a.float32 ? lvst::PackScalar::Float32 : lvst::PackScalar::Half;
    lvst::write_packed_material(m, out, scalar);
    std::printf("pack: %s -> %s (%zu bytes, %s)\n", in.string().c_str(), out.string().c_str(),
                lvst::packed_size(m, scalar), a.float32 ? "float32" : "half");
}

}  // namespace

LVST_COMMAND(55, [](CLI::App& app) {
    auto* sub = app.add_subcommand(
        "pack", "write a material as one packed file for engines that load from memory");
    auto a = std::make_shared<PackArgs>();
    sub->add_option("material", a->input, "the .lvst material folder")->required();
    sub->add_option("-o,--output", a->output, "the packed file to write (e.g. M.lvstpack)")
        ->required();
    sub->add_flag("--float32", a->float32, "store 32-bit floats instead of half floats");
    sub->callback([a] { run_pack(*a); });
});
