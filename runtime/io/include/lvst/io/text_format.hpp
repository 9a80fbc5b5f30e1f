#pragma once
// printf-style formatting into a std::string, for the figures the tools and the fitter print
// ("%.2f dB", "%5.1f%%"). The compiler checks the format against the arguments.
#include <string>

namespace lvst::io {

// The text std::snprintf(format, ...) writes, of any length.
std::string format_text(const char* format, ...) __attribute__((format(printf, 1, 2)));

// `value` with `digits` digits after the point ("%.*f").
std::string fixed(double value, int digits);

// A library's exception text for a person: without the leading "[json.exception.parse_error.101] "
// tag by which nlohmann-json names its exception types.
std::string without_library_tag(const std::string& what);

}  // namespace lvst::io
