#include <lvst/io/temporary_names.hpp>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <string>
#include <string_view>

#include <lvst/runtime/error.hpp>

namespace lvst::io {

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

void replace_folder_with(const fs::path& temp, const fs::path& target, const fs::path& shown_in) {
    const fs::path& shown = shown_in.empty() ? target : shown_in;
    std::error_code ec;
    fs::path backup;
    if (fs::exists(target, ec)) {
        backup = sibling_temp(target, "old");
        fs::rename(target, backup, ec);
        if (ec) {
            const std::string why = ec.message();  // before the clean-up reuses ec
            fs::remove_all(temp, ec);
            throw InputError(shown, "cannot move the existing folder aside to replace it: " + why);
        }
    }
    fs::rename(temp, target, ec);
    if (ec) {
        const std::string why = ec.message();
        if (!backup.empty()) fs::rename(backup, target, ec);
        fs::remove_all(temp, ec);
        throw InputError(shown, "cannot move the new folder into place: " + why);
    }
    if (!backup.empty()) fs::remove_all(backup, ec);
}

namespace {

// The pid of a sibling_temp() name of `target_name` ("." name "." tag "-" pid "-" n [ext]),
// or 0 for any other name.
long temporary_pid(std::string_view entry, std::string_view target_name) {
    if (entry.size() < target_name.size() + 2 || entry[0] != '.' ||
        entry.substr(1, target_name.size()) != target_name || entry[target_name.size() + 1] != '.')
        return 0;
    const std::string_view rest = entry.substr(target_name.size() + 2);  // tag-pid-n[ext]
    const std::size_t last = rest.rfind('-');
    if (last == std::string_view::npos || last + 1 >= rest.size() ||
        !(rest[last + 1] >= '0' && rest[last + 1] <= '9'))
        return 0;
    const std::size_t before = rest.rfind('-', last - 1);
    if (last == 0 || before == std::string_view::npos || before == 0) return 0;  // no tag
    long pid = 0;
    const char* first = rest.data() + before + 1;
    const char* stop = rest.data() + last;
    const auto [end, ec] = std::from_chars(first, stop, pid);
    if (ec != std::errc{} || end != stop) return 0;
    return pid > 0 ? pid : 0;
}

}  // namespace

int remove_stale_temporaries(const fs::path& target) {
    const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    const std::string name = target.filename().string();
    if (name.empty()) return 0;
    std::error_code ec;
    int removed = 0;
    for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
        const long pid = temporary_pid(it->path().filename().string(), name);
        if (pid == 0 || pid == long(::getpid())) continue;
        // kill(pid, 0) probes without signalling: ESRCH means no such process.
        if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
        std::error_code rm;
        if (fs::remove_all(it->path(), rm) > 0 && !rm) ++removed;
    }
    return removed;
}

std::string shown_as(std::string message, const fs::path& temp, const fs::path& shown) {
    const std::string hidden = temp.string(), name = shown.string();
    if (hidden.empty()) return message;
    for (std::size_t at = message.find(hidden); at != std::string::npos;
         at = message.find(hidden, at + name.size()))
        message.replace(at, hidden.size(), name);
    return message;
}

}  // namespace lvst::io
