#pragma once
// The one rule for what a command may write (docs/testing.md, "Outputs"), checked by every
// command and sample that writes, before any work:
//   - an output may not be, contain or lie inside any of the command's inputs (paths resolved,
//     symbolic links followed);
//   - an existing output is replaced only when it is the command's own kind and was made by
//     lvst (is_replaceable_output());
//   - its parent folder must exist (no folder is created) and take a new file.
// The writers then write a temporary sibling (temporary_names.hpp) and rename it into place,
// so that a failed run leaves the old output as it was.
#include <filesystem>
#include <string>
#include <vector>

namespace lvst::io {

enum class OutputKind {
    Image,           // write_image(): PNG, JPEG or OpenEXR whose "Software" is kWrittenBy...
    PackedMaterial,  // write_packed_material(): a file with the packed form's magic
    MaterialFolder,  // write_material(): a folder holding a material.json
    DataSet,         // a BTF data set folder whose btf.json records the lvst command (below)
    Report,          // a JSON file (eval --json) whose "written_by" starts with kWrittenBy
    CoordinateMap,   // synth's exemplar-coordinate map, an OpenEXR whose "Software" is lvst's
    AssetFolder,     // export --format ktx2/gltf/glb: holding colour.ktx2 or material.glb, or empty
    DemoFolder,      // lvst demo: a folder whose report.md begins "# lvst demo" (or empty)
    WebScene,        // the web sample's export: a folder whose scene.json has "written_by"
};

// What lvst writes into an output to say it made it: images' and maps' "Software" attribute,
// a report's and a data set manifest's "written_by" ("lvst gen", "lvst eval").
inline constexpr const char* kWrittenBy = "lvst";

// One input of a command, as named in a refusal ("the material", "the data set").
struct OutputInput {
    std::filesystem::path path;
    std::string what;
};

// The path made absolute with symbolic links resolved as far as it exists, so that two
// spellings of one file or folder compare equal ("out/" and "out" too).
std::filesystem::path resolved_path(const std::filesystem::path& p);
// Whether `inner` is `outer` or lies inside it (both resolved first).
bool path_is_within(const std::filesystem::path& inner, const std::filesystem::path& outer);

// Whether `output` exists as `kind` made by lvst (the one kind of existing output a command
// replaces). False for anything else, also when it cannot be read.
bool is_replaceable_output(const std::filesystem::path& output, OutputKind kind);

// Throws InputError naming `output` as given and the reason (the input it would damage, what
// the existing file is, the errno text of a parent that takes no file) when the rule forbids
// writing it. Inputs with an empty path are skipped.
void check_output(const std::filesystem::path& output, OutputKind kind,
                  const std::vector<OutputInput>& inputs);

}  // namespace lvst::io
