#pragma once
// The exemplar-coordinate map of a synthesized material: for every output texel, the exemplar
// texel it copies. Synthesis decides the map once, on features of a few channels; applying it
// to every plane of every layer keeps all parameters of a texel (Kd, a, Ks, normal, lobe, Ld)
// consistent with each other and with the layers above and below. Engines can reuse the map,
// e.g. to synthesize other data that shares the exemplar's parameterisation.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::synth {

struct CoordMap {
    int width = 0;            // output size
    int height = 0;
    int exemplar_width = 0;   // size of the exemplar the coordinates index
    int exemplar_height = 0;
    // Row-major, width*height entries each: exemplar column and row of every output texel.
    std::vector<std::int32_t> x;
    std::vector<std::int32_t> y;

    std::size_t texel_count() const { return static_cast<std::size_t>(width) * height; }
    std::size_t index(int ox, int oy) const { return static_cast<std::size_t>(oy) * width + ox; }
    // Row-major exemplar texel index of output texel `i`.
    std::size_t source(std::size_t i) const {
        return static_cast<std::size_t>(y[i]) * exemplar_width + static_cast<std::size_t>(x[i]);
    }
};

// True when the map is sized consistently and every entry names a texel inside the exemplar.
bool is_valid(const CoordMap& map);

// The output material: every plane of every layer of `exemplar` gathered through `map`
// (no interpolation, so every output texel holds exactly one exemplar texel's parameters).
// Heights, BRDF model and fit information are kept; `tileable` is the output's flag.
// Throws InputError (naming `what`) when the map does not fit the exemplar.
// `progress` (may be null) gets a stage over the output texels: with hundreds of layers the
// gather is most of the work.
Material apply_coord_map(const Material& exemplar, const CoordMap& map, bool tileable,
                         int threads = 0, const std::string& what = "coordinate map",
                         Progress* progress = nullptr);

// Writes the map atomically (temporary sibling, then rename) as a 32-bit float OpenEXR with
// channels "x" and "y" holding integer exemplar coordinates (exact up to 2^24) and the
// exemplar size in the header attributes "lvst:exemplar_width" / "lvst:exemplar_height".
void write_coord_map(const CoordMap& map, const std::filesystem::path& file);

// Reads a map written by write_coord_map. Throws InputError naming the file and the problem
// (missing channels, non-integer or out-of-range coordinates).
CoordMap read_coord_map(const std::filesystem::path& file);

}  // namespace lvst::synth
