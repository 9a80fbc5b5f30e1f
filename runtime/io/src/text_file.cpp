#include <lvst/io/text_file.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <system_error>

#include <lvst/io/temporary_names.hpp>
#include <lvst/runtime/error.hpp>

namespace lvst::io {

void write_text_file(const std::filesystem::path& file, std::string_view text) {
    remove_stale_temporaries(file);
    write_whole_file(file, text);
}

std::string write_failure_reason(const std::string& library_text, int saved_errno) {
    if (saved_errno == 0) return library_text;
    const std::string system = std::strerror(saved_errno);
    if (library_text.empty()) return system;
    // OpenImageIO's and OpenEXR's texts already name the file; keep them short.
    return library_text.find(system) == std::string::npos ? library_text + " (" + system + ")"
                                                          : library_text;
}

void write_whole_file(const std::filesystem::path& file, std::string_view text) {
    const std::filesystem::path tmp = sibling_temp(file, "tmp");
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(file, std::string("cannot write: ") + std::strerror(errno));
    const bool written =
        std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
    const int write_errno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) {
        const std::string why = std::strerror(written ? errno : write_errno);
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw InputError(file, "cannot write: " + why);
    }
    replace_with(tmp, file);
}

}  // namespace lvst::io
