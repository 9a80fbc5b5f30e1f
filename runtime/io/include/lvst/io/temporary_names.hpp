#pragma once
// The temporary names every writer of the toolkit writes to before it renames its output into
// place, so that a failed or interrupted run never damages an existing file or folder, and the
// clean-up of what a killed run (SIGKILL, a power cut) left behind.
#include <filesystem>
#include <string>

namespace lvst::io {

// A name in the same parent folder that no concurrent writer uses:
// ".<name>.<tag>-<pid>-<n>", plus the target's extension when `keep_extension` (for writers
// that pick the format by it). Hidden, so folder scans (the UBO2003 layout) skip it; the pid
// tells remove_stale_temporaries() whether its writer still runs.
std::filesystem::path sibling_temp(const std::filesystem::path& target, const char* tag,
                                   bool keep_extension = false);

// Renames the finished `temp` onto `target`; on failure removes `temp` and throws InputError
// naming `target`.
void replace_with(const std::filesystem::path& temp, const std::filesystem::path& target);

// Puts the finished folder `temp` at `target`. A folder cannot be renamed onto a non-empty
// one, so an existing `target` is renamed aside first (a sibling_temp() "old" name), restored
// if the second rename fails and removed once the new folder is in place: `target` lacks a
// complete folder only between two renames. On failure removes `temp` and throws InputError
// naming `shown` (empty: `target`) and what failed.
void replace_folder_with(const std::filesystem::path& temp, const std::filesystem::path& target,
                         const std::filesystem::path& shown = {});

// `message` with every mention of the temporary `temp` replaced by `shown`, the name the user
// gave: an error met while writing into a temporary names the output as it will be found.
std::string shown_as(std::string message, const std::filesystem::path& temp,
                     const std::filesystem::path& shown);

// Removes the sibling_temp() names of `target` (any tag) whose writing process no longer
// runs: what a run killed before its clean-up could run left beside the output. Names of
// live processes (a concurrent writer) and everything else are left alone; errors are ignored
// (a leftover that cannot be removed stays, as before). Returns how many were removed.
int remove_stale_temporaries(const std::filesystem::path& target);

}  // namespace lvst::io
