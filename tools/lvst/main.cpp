// The `lvst` command line (README.md, "The command line"). Untrusted input errors arrive as
// lvst::InputError and are printed as one line; the exit status is non-zero for every failure.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <lvst/runtime/error.hpp>

#include "commands.hpp"
#include "interrupt.hpp"
#include "tool_common.hpp"

namespace lvst::tool {

GlobalOptions& global_options() {
    static GlobalOptions options;
    return options;
}

std::vector<CommandEntry>& command_registry() {
    static std::vector<CommandEntry> registry;
    return registry;
}

}  // namespace lvst::tool

int main(int argc, char** argv) {
    using namespace lvst::tool;
    CLI::App app{"lvst: fit, synthesize and render Layered Volumetric Surface Textures", "lvst"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "lvst " LVST_VERSION);
    auto& g = global_options();
    app.add_option("--threads", g.threads, "worker threads (0: all hardware threads)")
        ->check(integer_in(0, 4096, "(0: all hardware threads)"));
    app.add_flag("-q,--quiet", g.quiet, "no progress on stderr");
    // A refused option value is one line, like every other error: "lvst: error: --sweeps: '-1'
    // is outside 1..1000" (CLI11's default adds a second line pointing to --help).
    app.failure_message([](const CLI::App*, const CLI::Error& e) {
        return std::string("lvst: error: ") + e.what() + "\n";
    });

    auto& registry = command_registry();
    std::sort(registry.begin(), registry.end(),
              [](const CommandEntry& a, const CommandEntry& b) { return a.order < b.order; });
    for (const auto& entry : registry) entry.add(app);

    // The commands run inside parse(), so the handlers come first.
    install_interrupt_handlers();
    try {
        app.parse(argc, argv);
    } catch (const CLI::RequiredError& e) {
        // With no subcommand parsed, CLI11 reports an unknown one as "A subcommand is
        // required"; the word it did not know is left in remaining().
        if (app.get_subcommands().empty()) {
            const std::vector<std::string> rest = app.remaining();
            if (!rest.empty())
                std::fprintf(stderr, "lvst: error: unknown command '%s' (lvst --help lists them)\n",
                             rest.front().c_str());
            else
                std::fprintf(stderr, "lvst: error: a command is required (lvst --help lists them)\n");
            return e.get_exit_code();
        }
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const lvst::InputError& e) {
        std::fprintf(stderr, "lvst: error: %s\n", e.what());
        return 1;
    } catch (const std::filesystem::filesystem_error& e) {
        // What a path cannot be looked at for (a link loop, a folder without permission), in
        // the form of every other error: "<path>: <errno text>", not the library's
        // "filesystem error: status: ... [<path>]".
        std::fprintf(stderr, "lvst: error: %s: %s\n", e.path1().c_str(),
                     e.code().message().c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lvst: error: %s\n", e.what());
        return 2;
    } catch (const Interrupted& i) {
        std::fprintf(stderr, "lvst: interrupted (signal %d): the outputs of this run were not "
                             "written, existing ones are unchanged\n", i.signal);
        return 128 + i.signal;
    }
    if (const int sig = pending_interrupt(); sig != 0) {
        std::fprintf(stderr, "lvst: interrupted (signal %d) after the run had finished; its "
                             "outputs are complete\n", sig);
        return 128 + sig;
    }
    return 0;
}
