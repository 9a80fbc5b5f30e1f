#pragma once
// `lvst export M --format ktx2 [--compress MODE] -o DIR` (cmd_export_ktx2.cpp).
#include <string>

namespace lvst::tool {

// Writes the material at `input` as one KTX2 texture array per parameter kind into the folder
// `output` (through a temporary sibling renamed into place) and prints each kind's format,
// bytes and measured error. Throws InputError on bad input.
void export_ktx2(const std::string& input, const std::string& output, const std::string& compress);

}  // namespace lvst::tool
