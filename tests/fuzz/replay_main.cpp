// A main() for one fuzz target (fuzz_target.hpp) that needs no libFuzzer, so that any compiler
// builds it and ctest runs it in the normal suite:
//   lvst_fuzz_replay_<name> PATH...             feeds every file (a folder: every file in it,
//                                               by name; hidden files and *.md skipped) once;
//                                               fails when it finds no input at all
//   lvst_fuzz_replay_<name> --check-seeds       every seed must be accepted
//   lvst_fuzz_replay_<name> --write-seeds DIR   writes the seeds into DIR (scripts/fuzz.sh)
// A finding aborts the process (finding()), so the test fails on the input printed last.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <system_error>
#include <vector>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace fs = std::filesystem;
using namespace lvst::fuzz;

namespace {

bool is_input_file(const fs::path& file) {
    const std::string name = file.filename().string();
    return !name.starts_with(".") && file.extension() != ".md";
}

// The files `paths` name, folders expanded (not recursively), each folder's files by name.
std::vector<fs::path> input_files(const std::vector<fs::path>& paths) {
    std::vector<fs::path> files;
    for (const fs::path& p : paths) {
        if (!fs::is_directory(p)) {
            files.push_back(p);
            continue;
        }
        std::vector<fs::path> inside;
        for (const auto& entry : fs::directory_iterator(p))
            if (entry.is_regular_file() && is_input_file(entry.path()))
                inside.push_back(entry.path());
        std::sort(inside.begin(), inside.end());
        for (fs::path& f : inside) files.push_back(std::move(f));
    }
    return files;
}

int usage() {
    std::fprintf(stderr,
                 "usage: lvst_fuzz_replay_%s PATH... | --check-seeds | --write-seeds DIR\n",
                 kTargetName);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return usage();
    const std::string_view mode = argv[1];
    prepare(make_scratch());
    if (mode == "--check-seeds") {
        if (argc != 2) return usage();
        const std::vector<Seed> all = seeds();
        if (all.empty()) {
            std::fprintf(stderr, "%s: no seeds\n", kTargetName);
            return 1;
        }
        for (const Seed& s : all) {
            std::fprintf(stderr, "%s: seed %s (%zu bytes)\n", kTargetName, s.name.c_str(),
                         s.bytes.size());
            if (!run_guarded(s.bytes)) {
                std::fprintf(stderr, "%s: seed %s is rejected by the reader\n", kTargetName,
                             s.name.c_str());
                return 1;
            }
        }
        std::fprintf(stderr, "%s: %zu seeds accepted\n", kTargetName, all.size());
        return 0;
    }
    if (mode == "--write-seeds") {
        if (argc != 3) return usage();
        const fs::path dir = argv[2];
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) {
            std::fprintf(stderr, "%s: cannot create %s\n", kTargetName, dir.c_str());
            return 1;
        }
        const std::vector<Seed> all = seeds();
        for (const Seed& s : all) write_file(dir / s.name, s.bytes);
        std::fprintf(stderr, "%s: %zu seeds written to %s\n", kTargetName, all.size(),
                     dir.c_str());
        return 0;
    }
    std::vector<fs::path> paths;
    for (int i = 1; i < argc; ++i) paths.emplace_back(argv[i]);
    const std::vector<fs::path> files = input_files(paths);
    if (files.empty()) {
        std::fprintf(stderr, "%s: no input files\n", kTargetName);
        return 1;
    }
    std::size_t accepted = 0;
    for (const fs::path& f : files) {
        std::fprintf(stderr, "%s: replaying %s\n", kTargetName, f.c_str());
        accepted += run_guarded(read_file(f)) ? 1 : 0;
    }
    std::fprintf(stderr, "%s: replayed %zu inputs (%zu accepted) without a finding\n",
                 kTargetName, files.size(), accepted);
    return 0;
}
