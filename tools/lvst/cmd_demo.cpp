// `lvst demo [-o DIR]`: the whole pipeline on a built-in default, for a first run. It runs the
// same subcommands a user would type, as child processes of this executable, and prints each
// command line first, so the demo doubles as a walk-through of the command line.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <lvst/runtime/error.hpp>

#include "commands.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

struct DemoOptions {
    std::string output = "lvst-demo";
    std::string preset = "pile";
    int size = 64;
    int layers = 0;  // 0: let the fitter choose
};

fs::path self_executable() {
    std::error_code ec;
    fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw lvst::InputError("/proc/self/exe: cannot locate the lvst executable");
    return p;
}

// Runs `lvst <args...>`; throws when it fails, quoting the command.
void run_step(const fs::path& exe, const std::vector<std::string>& args) {
    std::string line = "lvst";
    for (const auto& a : args) line += " " + (a.find(' ') == std::string::npos ? a : "'" + a + "'");
    std::fprintf(stderr, "\n$ %s\n", line.c_str());
    std::fflush(stderr);
    std::vector<std::string> full{exe.string()};
    const int threads = lvst::tool::global_options().threads;
    if (threads > 0) {
        full.push_back("--threads");
        full.push_back(std::to_string(threads));
    }
    if (lvst::tool::global_options().quiet) full.push_back("--quiet");
    full.insert(full.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : full) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
        throw lvst::InputError(exe, "cannot start");
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw lvst::InputError("demo step failed: " + line);
}

bool has_command(CLI::App& app, const std::string& name) {
    for (auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        if (sub->get_name() == name) return true;
    return false;
}

void run(CLI::App& app, const DemoOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    const fs::path exe = self_executable();
    const fs::path dir(o.output);
    fs::create_directories(dir);
    const std::string size = std::to_string(o.size);
    const std::string btf = (dir / "btf").string();
    const std::string material = (dir / (o.preset + ".lvst")).string();

    // A capture window onto a deep sample (gen's default for materials), the same sample seen
    // from off-grid directions the fit never gets, and at grazing views beyond the capture's
    // 75 degrees: the two sets the material is judged on, against the baselines.
    const std::string held = (dir / "held-out").string();
    const std::string grazing = (dir / "grazing").string();
    run_step(exe, {"gen", o.preset, "-o", btf, "--size", size, "--seed", "1"});
    run_step(exe, {"gen", o.preset, "-o", held, "--size", size, "--seed", "1", "--views",
                   "random:16", "--lights", "random:16"});
    run_step(exe, {"gen", o.preset, "-o", grazing, "--size", size, "--seed", "1", "--grazing",
                   "--lights", "random:8"});
    if (has_command(app, "fit")) {
        std::vector<std::string> fit{"fit", btf, "-o", material};
        if (o.layers > 0) {
            fit.push_back("--layers");
            fit.push_back(std::to_string(o.layers));
        }
        run_step(exe, fit);
    } else {
        // Without the fitter, show the model on a known material instead.
        throw lvst::InputError("this build has no `lvst fit`; the demo needs it");
    }
    run_step(exe, {"info", material});
    run_step(exe, {"eval", material, held, "--baselines", "--train", btf, "--json",
                   (dir / "eval-held-out.json").string()});
    run_step(exe, {"eval", material, grazing, "--baselines", "--train", btf, "--json",
                   (dir / "eval-grazing.json").string()});
    run_step(exe, {"render-btf", material, "--like", btf, "-o", (dir / "rendered").string()});
    if (has_command(app, "synth"))
        run_step(exe, {"synth", material, "-o", (dir / (o.preset + "-big.lvst")).string(),
                       "--size", "512x512", "--tileable", "--seed", "1"});
    if (has_command(app, "render"))
        run_step(exe, {"render", material, "-o", (dir / (o.preset + "-sphere.png")).string(),
                       "--mesh", "sphere", "--size", "512x512"});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr,
                 "\ndemo: done in %.1f s. Results in %s: btf/ (the capture), held-out/ and grazing/ "
                 "(directions the fit never saw), %s (fitted material), rendered/ (the material "
                 "re-rendered for every sample of btf/), eval-held-out.json and eval-grazing.json "
                 "(errors against kNN, PCA and one layer).\n",
                 seconds, dir.string().c_str(), fs::path(material).filename().string().c_str());
}

}  // namespace

LVST_COMMAND(90, [](CLI::App& app) {
    auto* sub = app.add_subcommand("demo", "run the whole pipeline on a built-in default");
    auto o = std::make_shared<DemoOptions>();
    sub->add_option("-o,--output", o->output, "output folder")->capture_default_str();
    sub->add_option("--preset", o->preset, "ground-truth preset to generate")->capture_default_str();
    sub->add_option("--size", o->size, "texels per side")->capture_default_str()->check(
        CLI::Range(8, 512));
    sub->add_option("--layers", o->layers, "layer count (0: chosen by the fitter)")
        ->check(CLI::Range(0, 16));
    CLI::App* root = &app;
    sub->callback([root, o] { run(*root, *o); });
});
