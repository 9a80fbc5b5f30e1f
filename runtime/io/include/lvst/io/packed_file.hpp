#pragma once
// A packed material (lvst/runtime/material_pack.hpp) as a file of its own (`.lvstpack`): the
// form to ship in a game's data when the engine reads assets from memory.
#include <filesystem>

#include <lvst/runtime/material_pack.hpp>

namespace lvst {

// True when the file starts with the packed form's magic (cheap; reads 8 bytes).
bool is_packed_material_file(const std::filesystem::path& file);

// Reads and unpacks; throws InputError "<file>: <status>: <detail>" on any failure.
Material read_packed_material(const std::filesystem::path& file);

// Packs `m` and writes it atomically (a temporary sibling, then rename): an existing file is
// replaced only by a complete one. Throws InputError naming the file if it cannot.
void write_packed_material(const Material& m, const std::filesystem::path& file,
                           PackScalar scalar = PackScalar::Half);

}  // namespace lvst
