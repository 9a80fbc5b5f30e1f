#include <lvst/io/text_format.hpp>

#include <cstdarg>
#include <cstdio>

namespace lvst::io {

std::string format_text(const char* format, ...) {
    std::va_list args;
    va_start(args, format);
    std::va_list again;
    va_copy(again, args);
    const int length = std::vsnprintf(nullptr, 0, format, args);
    va_end(args);
    std::string text;
    if (length > 0) {
        text.resize(static_cast<std::size_t>(length));
        std::vsnprintf(text.data(), text.size() + 1, format, again);
    }
    va_end(again);
    return text;
}

std::string fixed(double value, int digits) { return format_text("%.*f", digits, value); }

std::string without_library_tag(const std::string& what) {
    if (what.empty() || what[0] != '[') return what;
    const std::size_t end = what.find("] ");
    return end == std::string::npos ? what : what.substr(end + 2);
}

}  // namespace lvst::io
