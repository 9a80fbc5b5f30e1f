#include "tool_common.hpp"

#include <charconv>
#include <cmath>

#include <lvst/runtime/error.hpp>

#include "commands.hpp"

namespace lvst::tool {

std::unique_ptr<Progress> make_progress() {
    return std::make_unique<StderrProgress>(global_options().quiet);
}

namespace {
bool parse_float(std::string_view s, float& out) {
    if (s.empty()) return false;
    const auto* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc{} && ptr == end && std::isfinite(out);
}
bool parse_int(std::string_view s, int& out) {
    if (s.empty()) return false;
    const auto* end = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), end, out);
    return ec == std::errc{} && ptr == end;
}
}  // namespace

glm::ivec2 parse_size(const std::string& text, const std::string& option) {
    const auto x = text.find_first_of("xX");
    int w = 0, h = 0;
    const bool ok = x == std::string::npos
                        ? parse_int(text, w) && (h = w, true)
                        : parse_int(std::string_view(text).substr(0, x), w) &&
                              parse_int(std::string_view(text).substr(x + 1), h);
    if (!ok || w <= 0 || h <= 0 || w > 65536 || h > 65536)
        throw InputError(option + " '" + text + "': expected WxH with positive sizes, e.g. 512x512");
    return {w, h};
}

glm::vec2 parse_pair(const std::string& text, const std::string& option) {
    const auto c = text.find(',');
    float a = 0, b = 0;
    if (c == std::string::npos || !parse_float(std::string_view(text).substr(0, c), a) ||
        !parse_float(std::string_view(text).substr(c + 1), b))
        throw InputError(option + " '" + text + "': expected two numbers A,B, e.g. 45,90");
    return {a, b};
}

glm::vec2 parse_range(const std::string& text, const std::string& option) {
    const auto c = text.find(':');
    float a = 0, b = 0;
    if (c == std::string::npos || !parse_float(std::string_view(text).substr(0, c), a) ||
        !parse_float(std::string_view(text).substr(c + 1), b) || !(b > a))
        throw InputError(option + " '" + text +
                         "': expected BOTTOM:TOP heights in texels with TOP > BOTTOM, e.g. -2:2");
    return {a, b};
}

}  // namespace lvst::tool
