#pragma once
// One fuzz target: a reader of untrusted input fed arbitrary bytes. Each target_<name>.cpp
// implements the functions below and is linked twice (tests/fuzz/CMakeLists.txt):
//   lvst_fuzz_<name>         with libfuzzer_entry.cpp, clang -fsanitize=fuzzer (scripts/fuzz.sh)
//   lvst_fuzz_replay_<name>  with replay_main.cpp, any compiler: ctest replays the saved crash
//                            inputs of regressions/<name>/ and checks the seeds
// A finding is anything but the documented rejection: a sanitizer report, a crash, an exception
// other than the reader's own error, or an accepted result that breaks the reader's contract
// (finding() reports it and aborts, which both libFuzzer and ctest count as a failure).
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace lvst::fuzz {

// The target's name, as in its file name ("material_pack"): names its scratch folder.
extern const char* const kTargetName;

// Prepares, once per process, what every input shares (layer images next to a fuzzed
// material.json, images a fuzzed manifest can name) in `scratch`, an empty folder of its own.
void prepare(const std::filesystem::path& scratch);

// Feeds one input to the reader. True when the reader accepted it (and the result kept the
// contract), false when it rejected it the documented way.
bool run_one(std::span<const std::uint8_t> input);

struct Seed {
    std::string name;  // a file name for the corpus folder
    std::vector<std::uint8_t> bytes;
};

// Inputs the reader accepts, made with the project's own writers after prepare(): the start
// of the corpus (scripts/fuzz.sh) and a check that the target reaches past the first
// rejection (ctest: every seed must be accepted).
std::vector<Seed> seeds();

}  // namespace lvst::fuzz
