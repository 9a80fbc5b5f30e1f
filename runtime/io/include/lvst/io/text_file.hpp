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

}  // namespace lvst::io
