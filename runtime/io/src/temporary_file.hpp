#pragma once
// Private to lvst::io: the temporary names every writer of this library writes to before it
// renames its output into place, so that a failed run never damages an existing file.
#include <filesystem>

namespace lvst::io_detail {

// A name in the same parent folder that no concurrent writer uses:
// ".<name>.<tag>-<pid>-<n>", plus the target's extension when `keep_extension` (for writers
// that pick the format by it).
std::filesystem::path sibling_temp(const std::filesystem::path& target, const char* tag,
                                   bool keep_extension = false);

// Renames the finished `temp` onto `target`; on failure removes `temp` and throws InputError
// naming `target`.
void replace_with(const std::filesystem::path& temp, const std::filesystem::path& target);

}  // namespace lvst::io_detail
