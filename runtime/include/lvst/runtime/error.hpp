#pragma once
// Errors about untrusted input (files, command-line values). Every message names the file or
// value at fault and the problem, in one line, so that a tool can print it as it is.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace lvst {

class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& message) : std::runtime_error(message) {}
    // "<file>: <problem>"
    InputError(const std::filesystem::path& file, const std::string& problem)
        : std::runtime_error(file.string() + ": " + problem) {}
};

}  // namespace lvst
