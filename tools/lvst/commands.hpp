#pragma once
// Subcommands register themselves: each cmd_*.cpp defines one static LVST_COMMAND, so a part
// that is not built (e.g. the GL runtime) simply contributes no command.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace lvst::tool {

// Options every subcommand shares.
struct GlobalOptions {
    int threads = 0;     // <= 0: all hardware threads
    bool quiet = false;  // no progress on stderr
};
GlobalOptions& global_options();

struct CommandEntry {
    int order;  // position in --help
    std::function<void(CLI::App&)> add;
};
std::vector<CommandEntry>& command_registry();

struct CommandRegistration {
    CommandRegistration(int order, std::function<void(CLI::App&)> add) {
        command_registry().push_back({order, std::move(add)});
    }
};

}  // namespace lvst::tool

#define LVST_CONCAT_INNER(a, b) a##b
#define LVST_CONCAT(a, b) LVST_CONCAT_INNER(a, b)
// LVST_COMMAND(order, [](CLI::App& app) { auto* sub = app.add_subcommand(...); ... });
#define LVST_COMMAND(order, fn) \
    static const ::lvst::tool::CommandRegistration LVST_CONCAT(lvst_command_, __LINE__)(order, fn)
