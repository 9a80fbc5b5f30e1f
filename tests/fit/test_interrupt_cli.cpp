// A run stopped by a signal loses nothing and leaves nothing (README.md, "The command line"):
// `lvst gen`, `fit` and `render-btf` interrupted with SIGINT or SIGTERM while they work exit
// with 128 + the signal, leave an existing output exactly as it was, and leave no temporary
// file or folder; and what a killed run (SIGKILL, no clean-up) left is removed by the next
// write of the same output.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using lvst::test_cli::quoted;

namespace {

fs::path scratch(const std::string& name) { return lvst::test_cli::scratch_dir("interrupt", name); }

std::string slurp(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Every file under `folder` with its contents, to compare a folder before and after.
std::vector<std::pair<std::string, std::string>> snapshot(const fs::path& folder) {
    std::vector<std::pair<std::string, std::string>> files;
    for (const auto& e : fs::recursive_directory_iterator(folder))
        if (e.is_regular_file())
            files.emplace_back(fs::relative(e.path(), folder).string(), slurp(e.path()));
    std::sort(files.begin(), files.end());
    return files;
}

// Entries of `folder` whose names start with '.' (the writers' temporary names).
std::vector<std::string> hidden_entries(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(folder))
        if (e.path().filename().string().starts_with(".")) names.push_back(e.path().filename());
    return names;
}

struct Stopped {
    int exit_code = -1;  // -1: ended by a signal, not by exit()
    bool signalled_while_running = false;
    std::string output;
};

// Starts `lvst ARGS` with its output in `log`, sends `sig` once the log contains `started`
// (the progress line of the stage to interrupt), and waits for it to end.
Stopped run_and_signal(const std::string& args, const fs::path& log, const std::string& started,
                       int sig) {
    const std::string command = std::string("exec \"") + LVST_EXE + "\" " + args;
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    Stopped s;
    int status = 0;
    // Up to 60 s for the stage to start (the slowest machine seen took 3 s).
    for (int i = 0; i < 1200; ++i) {
        if (::waitpid(pid, &status, WNOHANG) == pid) {
            s.output = slurp(log);
            s.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
            return s;  // finished before the signal: the caller's checks will say so
        }
        if (slurp(log).find(started) != std::string::npos) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    s.signalled_while_running = ::kill(pid, sig) == 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    s.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    s.output = slurp(log);
    return s;
}

// A data set and a material fitted to it, small enough to make in seconds.
struct Fixture {
    fs::path dir, data, material;
    explicit Fixture(const std::string& name) : dir(scratch(name)) {
        data = dir / "btf";
        material = dir / "m.lvst";
        REQUIRE(lvst::test_cli::lvst_quiet("gen pile --size 32 --views 27 --lights 9 -o " +
                                           quoted(data)) == 0);
        REQUIRE(lvst::test_cli::lvst_quiet("--threads 2 fit " + quoted(data) + " -o " +
                                           quoted(material) + " --layers 2 --sweeps 1") == 0);
    }
};

}  // namespace

TEST_CASE("gen interrupted while tracing leaves no data set and no temporary folder",
          "[fit][cli][interrupt]") {
    const fs::path dir = scratch("gen_new");
    const fs::path out = dir / "out" / "btf";
    fs::create_directories(out.parent_path());
    const Stopped s = run_and_signal("--threads 2 gen pile --size 48 -o " + quoted(out),
                                     dir / "gen.log", "tracing", SIGINT);
    INFO(s.output);
    REQUIRE(s.signalled_while_running);
    CHECK(s.exit_code == 128 + SIGINT);
    CHECK(s.output.find("interrupted") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK(fs::is_empty(out.parent_path()));
}

TEST_CASE("an interrupted run leaves the existing output exactly as it was",
          "[fit][cli][interrupt][slow]") {
    Fixture f("existing");
    const auto data_before = snapshot(f.data);
    const auto material_before = snapshot(f.material);

    SECTION("gen over an existing data set, SIGTERM") {
        const Stopped s = run_and_signal("--threads 2 gen pile --size 48 -o " + quoted(f.data),
                                         f.dir / "gen.log", "tracing", SIGTERM);
        INFO(s.output);
        REQUIRE(s.signalled_while_running);
        CHECK(s.exit_code == 128 + SIGTERM);
    }
    SECTION("fit over an existing material, SIGINT") {
        const Stopped s = run_and_signal("--threads 2 fit " + quoted(f.data) + " -o " +
                                             quoted(f.material) + " --layers 6 --sweeps 4",
                                         f.dir / "fit.log", "sweep 1", SIGINT);
        INFO(s.output);
        REQUIRE(s.signalled_while_running);
        CHECK(s.exit_code == 128 + SIGINT);
    }
    SECTION("render-btf over its previous render, SIGINT") {
        const fs::path out = f.dir / "render";
        REQUIRE(lvst::test_cli::lvst_quiet("render-btf " + quoted(f.material) + " --like " +
                                           quoted(f.data) + " -o " + quoted(out)) == 0);
        const auto render_before = snapshot(out);
        // The full 81 x 81 directions of a set of the same size, so that the render runs
        // long enough to be interrupted.
        const fs::path big = f.dir / "big";
        REQUIRE(lvst::test_cli::lvst_quiet("gen plane --size 32 -o " + quoted(big)) == 0);
        const Stopped s = run_and_signal("--threads 1 render-btf " + quoted(f.material) +
                                             " --like " + quoted(big) + " -o " + quoted(out),
                                         f.dir / "render.log", "render", SIGINT);
        INFO(s.output);
        REQUIRE(s.signalled_while_running);
        CHECK(s.exit_code == 128 + SIGINT);
        CHECK(snapshot(out) == render_before);
        CHECK(hidden_entries(f.dir).empty());
        return;
    }
    CHECK(snapshot(f.data) == data_before);
    CHECK(snapshot(f.material) == material_before);
    CHECK(hidden_entries(f.dir).empty());
}

TEST_CASE("what a killed run left beside an output is removed by the next write of it",
          "[fit][cli][interrupt][slow]") {
    Fixture f("stale");
    // A pid that no longer runs: a child that has exited and been reaped.
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    REQUIRE(::waitpid(dead, nullptr, 0) == dead);
    const fs::path stale = f.dir / (".m.lvst.tmp-" + std::to_string(dead) + "-0");
    const fs::path stale_old = f.dir / (".m.lvst.old-" + std::to_string(dead) + "-3");
    // pid 1 always runs: a concurrent writer's temporary must be left alone.
    const fs::path live = f.dir / ".m.lvst.tmp-1-0";
    // Names that only look alike belong to someone else.
    const fs::path other = f.dir / ".m.lvst.notes";
    for (const fs::path& p : {stale, stale_old, live}) {
        fs::create_directories(p);
        std::ofstream(p / "layer_0.exr") << "half-written";
    }
    std::ofstream(other) << "keep";
    REQUIRE(lvst::test_cli::lvst_quiet("--threads 2 fit " + quoted(f.data) + " -o " +
                                       quoted(f.material) + " --layers 2 --sweeps 1") == 0);
    CHECK_FALSE(fs::exists(stale));
    CHECK_FALSE(fs::exists(stale_old));
    CHECK(fs::exists(live));
    CHECK(fs::exists(other));
}
