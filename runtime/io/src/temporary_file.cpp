#include "temporary_file.hpp"

#include <unistd.h>

#include <atomic>
#include <string>

#include <lvst/runtime/error.hpp>

namespace lvst::io_detail {

namespace fs = std::filesystem;

fs::path sibling_temp(const fs::path& target, const char* tag, bool keep_extension) {
    static std::atomic<unsigned> counter{0};
    const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    // Built by appending: GCC 12 reports a false -Wrestrict on chained "." + std::string.
    std::string name(1, '.');
    name.append(target.filename().string()).append(".").append(tag).append("-");
    name.append(std::to_string(::getpid())).append("-").append(std::to_string(counter++));
    if (keep_extension) name.append(target.extension().string());
    return parent / name;
}

void replace_with(const fs::path& temp, const fs::path& target) {
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        std::error_code ignored;
        fs::remove(temp, ignored);
        throw InputError(target, "cannot replace: " + ec.message());
    }
}

}  // namespace lvst::io_detail
