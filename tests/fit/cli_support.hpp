#pragma once
// Running the `lvst` executable from tests (LVST_EXE, set by tests/CMakeLists.txt): scratch
// folders per test process, a command with its combined output, JSON reports, shell quoting.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace lvst::test_cli {

// An empty folder LVST_TEST_TMP/group/name (per process: ctest runs cases in parallel).
inline std::filesystem::path scratch_dir(const std::string& group, const std::string& name) {
    const std::filesystem::path dir = std::filesystem::path(LVST_TEST_TMP) / group / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

struct Run {
    int status = 0;
    std::string output;  // stdout and stderr together
};

// Runs `lvst ARGS`, with stdout and stderr into `log`, and returns both.
inline Run lvst_run(const std::string& args, const std::filesystem::path& log) {
    const std::string cmd =
        std::string("\"") + LVST_EXE + "\" " + args + " > \"" + log.string() + "\" 2>&1";
    Run r;
    r.status = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    r.output = ss.str();
    return r;
}

// Runs `lvst -q ARGS` with its output discarded; the exit status.
inline int lvst_quiet(const std::string& args) {
    const std::string cmd = std::string("\"") + LVST_EXE + "\" -q " + args + " 2>/dev/null";
    return std::system(cmd.c_str());
}

inline nlohmann::json read_json(const std::filesystem::path& file) {
    std::ifstream in(file);
    return nlohmann::json::parse(in);
}

// A path quoted for the shell. Built by appending: GCC 12 reports a false -Wrestrict on
// "\"" + std::string.
inline std::string quoted(const std::filesystem::path& p) {
    std::string s(1, '"');
    s.append(p.string()).push_back('"');
    return s;
}

}  // namespace lvst::test_cli
