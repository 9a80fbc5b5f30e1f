#pragma once
// A small text output (a JSON report, a Markdown page, a manifest) written as every output of
// the toolkit is: to a temporary sibling, flushed, then renamed over `file`, so that a failed
// write leaves what was there; a failure names `file` and the reason (errno text).
#include <filesystem>
#include <string_view>

namespace lvst::io {

// Throws InputError naming `file` when the temporary cannot be made, written or flushed, or the
// rename fails; the temporary is removed then.
void write_text_file(const std::filesystem::path& file, std::string_view text);

// The same for any bytes held whole in memory (an encoded PNG or JPEG, a binary buffer),
// without write_text_file()'s scan for a killed run's leftovers (remove_stale_temporaries()):
// for the many files of a data set, whose folder is new.
void write_whole_file(const std::filesystem::path& file, std::string_view bytes);

// The reason a library's write failed, for a message: its own text, then the system's when
// the failing call left one in errno (a full disk, a quota: "No space left on device").
// `saved_errno` is errno as it was right after the failure, set to 0 before the call.
std::string write_failure_reason(const std::string& library_text, int saved_errno);

}  // namespace lvst::io
