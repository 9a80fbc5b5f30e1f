#pragma once
// Small helpers the subcommands share: progress, parsing and checking of option values, paths.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/output_policy.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>
#if LVST_HAVE_ASSET
#include <lvst/runtime/gl/plane_arrays.hpp>
#endif

namespace lvst::tool {

// A progress sink on stderr that honours --quiet and stops the run at its next call after
// SIGINT, SIGTERM or SIGHUP (interrupt.hpp).
std::unique_ptr<Progress> make_progress();

// "WxH" (e.g. "512x256") or a single "N" meaning NxN. Throws InputError naming `option`.
glm::ivec2 parse_size(const std::string& text, const std::string& option);
// "A,B" as two floats (e.g. "45,90"). Throws InputError naming `option`.
glm::vec2 parse_pair(const std::string& text, const std::string& option);
// "X,Y,Z" as three finite floats. Throws InputError naming `option`.
glm::vec3 parse_triple(const std::string& text, const std::string& option);
// "T,P" or "T,P,D" for a camera: theta in [0, 180] and phi in degrees, D the distance in
// bounding radii (> 1; 0 in the result when omitted). Throws InputError naming `option`.
glm::vec3 parse_camera(const std::string& text, const std::string& option);
// "BOTTOM:TOP" heights. Throws InputError naming `option`.
glm::vec2 parse_range(const std::string& text, const std::string& option);

// Option checks with readable bounds. CLI::Range and CLI::NonNegativeNumber print their bounds
// as doubles (a 309-digit maximum) and let "nan" through; these refuse NaN and say the range
// the way a person would write it. `unit` follows the range ("degrees"), may be empty.
CLI::Validator real_in(double lo, double hi, const std::string& unit);
CLI::Validator integer_in(long long lo, long long hi, const std::string& unit);

// The path made absolute with symbolic links resolved as far as it exists, so that two
// spellings of one folder compare equal.
std::filesystem::path resolved(const std::filesystem::path& p);
// Whether `inner` is `outer` or lies inside it (both resolved first).
bool is_within(const std::filesystem::path& inner, const std::filesystem::path& outer);

// A data set argument as an input of the output rule (lvst/io/output_policy.hpp): its folder
// when it names the folder's btf.json, else the path itself (a folder, a UBO2014 .btf file).
io::OutputInput dataset_input(const std::string& path, const std::string& what = "data set");

// The forms a material argument takes.
enum class MaterialFile {
    Folder,  // an .lvst folder
    Packed,  // a packed file (.lvstpack; recognised by its magic)
    Gltf,    // the glTF 2.0 asset of `lvst export --format gltf|glb` (by the .gltf or .glb
             // extension)
};

// One texture array of a glTF asset, as `lvst info` describes it.
struct StoredArray {
    std::string kind, format, uri;
    double bits_per_texel = 0;
    std::size_t level_bytes = 0, file_bytes = 0;  // texel data of every level; the file
    int levels = 0;
};

struct OpenedMaterial {
    Material material;
    MaterialFile file = MaterialFile::Folder;
    PlaneEncoding encoding = PlaneEncoding::ExrHalf;  // a folder's planes
    std::vector<StoredArray> arrays;                  // a glTF asset's, one per kind
#if LVST_HAVE_ASSET
    std::vector<gl::PlaneArray> planes;  // with `planes`: a glTF asset's KTX2 arrays as stored
#endif
};

// The one place the commands open a material argument (render, view, info): an .lvst folder, a
// packed file or a .gltf or .glb asset (decoded as a GPU samples its KTX2 arrays; lvst::asset,
// material_gltf_reader.hpp). With `planes`, a glTF asset's arrays are kept as stored too (for
// LVST_PLANES; --planes of another material is refused). Throws InputError "<file>: <problem>".
OpenedMaterial open_material(const std::filesystem::path& path, bool planes = false);

}  // namespace lvst::tool
