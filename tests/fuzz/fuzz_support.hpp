#pragma once
// What the fuzz targets share: reporting a finding, the scratch folder, files, and comparing
// materials exactly.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <lvst/runtime/material.hpp>

namespace lvst::fuzz {

// Prints "lvst fuzz <target>: finding: <what>" and aborts: libFuzzer saves the input as a
// crash, a replay test fails.
[[noreturn]] void finding(const std::string& what);

// A fresh folder for this process: $LVST_FUZZ_SCRATCH (or the system's temporary folder)
// /lvst-fuzz-<target>-<pid>, removed again when the process exits normally.
std::filesystem::path make_scratch();

// run_one() with every escaping exception turned into a finding (the readers promise their
// own error type, or a status, and nothing else).
bool run_guarded(std::span<const std::uint8_t> input);

void write_file(const std::filesystem::path& file, std::span<const std::uint8_t> bytes);
std::vector<std::uint8_t> read_file(const std::filesystem::path& file);
std::vector<std::uint8_t> to_bytes(const std::string& text);

// The first field in which `a` and `b` differ ("layer 1 channel Kd.G texel 3"), or empty when
// they are equal in everything a packed material or an .lvst folder stores. Values compare
// with ==, so -0 equals 0 (the writers keep neither NaN nor the sign of zero apart).
std::string material_difference(const Material& a, const Material& b);

}  // namespace lvst::fuzz
