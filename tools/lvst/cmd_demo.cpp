// `lvst demo [-o DIR]`: the whole pipeline on a built-in default, for a first run. It runs the
// same subcommands a user would type, as child processes of this executable, and prints each
// command line first, so the demo doubles as a walk-through of the command line.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/io/image_file.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/output_policy.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/io/text_file.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include "commands.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

using lvst::io::fixed;

using namespace lvst;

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

// Every step run, with its wall-clock time, for the report.
std::vector<std::pair<std::string, double>>& step_log() {
    static std::vector<std::pair<std::string, double>> log;
    return log;
}

// Runs `lvst <args...>`; throws when it fails, quoting the command.
void run_step(const fs::path& exe, const std::vector<std::string>& args) {
    const auto t0 = std::chrono::steady_clock::now();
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
    step_log().emplace_back(
        line, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

std::string thousands(double v) {
    // Built by appending (GCC 12 reports a false -Wrestrict for std::string::insert here).
    const std::string digits = std::to_string(static_cast<long long>(v + 0.5));
    std::string out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out.push_back(',');
        out.push_back(digits[i]);
    }
    return out;
}

std::uintmax_t bytes_of(const fs::path& p) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return fs::file_size(p, ec);
    std::uintmax_t total = 0;
    for (const auto& e : fs::recursive_directory_iterator(p, ec))
        if (e.is_regular_file(ec)) total += e.file_size(ec);
    return total;
}

// A sheet of tiles (rows of equally sized linear images), each magnified `zoom` times by
// pixel replication, `gap` pixels apart on a dark grey ground.
RgbImage make_sheet(const std::vector<std::vector<RgbImage>>& rows, int zoom, int gap) {
    int tile_w = 0, tile_h = 0, columns = 0;
    for (const auto& row : rows) {
        columns = std::max(columns, static_cast<int>(row.size()));
        for (const RgbImage& t : row) {
            tile_w = std::max(tile_w, t.width);
            tile_h = std::max(tile_h, t.height);
        }
    }
    RgbImage sheet(gap + columns * (tile_w * zoom + gap),
                   gap + static_cast<int>(rows.size()) * (tile_h * zoom + gap));
    std::fill(sheet.rgb.begin(), sheet.rgb.end(), 0.02f);
    for (std::size_t r = 0; r < rows.size(); ++r)
        for (std::size_t c = 0; c < rows[r].size(); ++c) {
            const RgbImage& t = rows[r][c];
            const int x0 = gap + static_cast<int>(c) * (tile_w * zoom + gap);
            const int y0 = gap + static_cast<int>(r) * (tile_h * zoom + gap);
            for (int y = 0; y < t.height * zoom; ++y)
                for (int x = 0; x < t.width * zoom; ++x) {
                    const float* s = t.pixel(x / zoom, y / zoom);
                    float* d = sheet.pixel(x0 + x, y0 + y);
                    d[0] = s[0];
                    d[1] = s[1];
                    d[2] = s[2];
                }
        }
    return sheet;
}

// The paper's Figure 5: captured images (top row) over renders of the same directions (a row
// for each folder of `rendered`), for `count` samples spread over a set. Returns the caption.
std::string write_comparison_sheet(const fs::path& captured, const std::vector<fs::path>& rendered,
                                   const fs::path& file, int count) {
    const btf::BtfDataset truth = btf::open_dataset(captured);
    std::vector<btf::BtfDataset> models;
    std::size_t n = truth.samples.size();
    for (const fs::path& r : rendered) {
        models.push_back(btf::open_dataset(r));
        n = std::min(n, models.back().samples.size());
    }
    std::vector<std::vector<RgbImage>> rows(1 + models.size());
    std::string views;
    for (int i = 0; i < count && n > 0; ++i) {
        const std::size_t k = (n - 1) * static_cast<std::size_t>(i) / std::max(1, count - 1);
        rows[0].push_back(btf::load_sample_linear(truth, k));
        for (std::size_t m = 0; m < models.size(); ++m)
            rows[m + 1].push_back(btf::load_sample_linear(models[m], k));
        const btf::BtfSample& s = truth.samples[k];
        views += (views.empty() ? "" : ", ") + fixed(s.view_theta, 0) + "/" +
                 fixed(s.light_theta, 0);
    }
    write_image(file, make_sheet(rows, 2, 4));
    return "view/light theta in degrees, left to right: " + views;
}

// The paper's Figure 4: every layer's parameters over the window, one row per layer (top
// layer first): Kd, attenuation a, the normal as (N + 1) / 2, the diffuse radiance term Ld.
void write_layer_sheet(const fs::path& material, const fs::path& file) {
    const Material m = crop_to_window(read_material(material));
    std::vector<std::vector<RgbImage>> rows;
    for (const Layer& layer : m.layers) {
        std::vector<RgbImage> row(4, RgbImage(m.width, m.height));
        for (std::size_t t = 0; t < m.texel_count(); ++t) {
            const float nx = layer.plane(Channel::Nx)[t], ny = layer.plane(Channel::Ny)[t];
            const float nz = std::sqrt(std::max(0.f, 1.f - nx * nx - ny * ny));
            const float a = layer.plane(Channel::A)[t], ld = layer.plane(Channel::Ld)[t];
            for (int c = 0; c < 3; ++c) {
                row[0].rgb[t * 3 + c] = layer.plane(static_cast<Channel>(c))[t];
                row[1].rgb[t * 3 + c] = a;
                row[3].rgb[t * 3 + c] = ld;
            }
            // The normal map is stored as codes, not radiance: undo the sRGB curve write_image
            // applies so the picture shows (N + 1) / 2.
            const float n3[3] = {nx, ny, nz};
            for (int c = 0; c < 3; ++c) row[2].rgb[t * 3 + c] = srgb_to_linear(0.5f * (n3[c] + 1.f));
        }
        rows.push_back(std::move(row));
    }
    write_image(file, make_sheet(rows, 2, 4));
}

nlohmann::json read_json(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw lvst::InputError(file, "cannot read");
    return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/true);
}

// report.md: the figures of the run (errors against the baselines, storage, times) and its
// pictures, written atomically next to them.
void write_report(const fs::path& dir, const std::string& preset, const fs::path& material,
                  const fs::path& sweeps_only,
                  const std::vector<std::pair<std::string, std::string>>& pictures,
                  double seconds) {
    const nlohmann::json held = read_json(dir / "eval-held-out.json");
    const nlohmann::json grazing = read_json(dir / "eval-grazing.json");
    const nlohmann::json held_sweeps = read_json(dir / "eval-held-out-sweeps.json");
    const nlohmann::json grazing_sweeps = read_json(dir / "eval-grazing-sweeps.json");
    const nlohmann::json fitted = read_json(material / "material.json");
    const nlohmann::json swept = read_json(sweeps_only / "material.json");
    std::string md = "# lvst demo: " + preset + "\n\n";
    md += "A ray-traced capture window onto a deep `" + preset +
          "` sample (`btf/`, 81 x 81 directions, JPEG), fitted with the defaults (" +
          std::to_string(fitted["layers"].size()) + " layers, " +
          fixed(fitted["fit"].value("seconds", -1.0), 1) +
          " s), and judged on the same sample seen from directions the fit never saw: "
          "`held-out/` (interpolated, off-grid) and `grazing/` (views at 76-80 degrees, beyond "
          "the capture's 75). Whole images, PSNR on 8-bit sRGB (higher is better), against "
          "k-nearest-neighbour interpolation of the raw BTF (k = 4), PCA at the LVST's storage "
          "and a one-layer fit. The LVST's row is the default fit (the paper's layer sweeps, "
          "then the joint refinement of every layer); `" + sweeps_only.filename().string() +
          "` is the same fit with `--refine off`, the sweeps alone (" +
          fixed(swept["fit"].value("seconds", -1.0), 1) + " s). Training PSNR (" +
          std::to_string(fitted["fit"].value("samples", 0)) + " samples): " +
          fixed(fitted["fit"].value("psnr_srgb", -1.0), 2) + " dB refined, " +
          fixed(swept["fit"].value("psnr_srgb", -1.0), 2) + " dB from the sweeps alone.\n\n";
    md += "| set | method | PSNR dB | half-res PSNR dB | floats stored | build s |\n";
    md += "|---|---|---|---|---|---|\n";
    for (const auto& [name, doc, sweeps] :
         {std::tuple<std::string, const nlohmann::json*, const nlohmann::json*>{
              "interpolated", &held, &held_sweeps},
          {"grazing", &grazing, &grazing_sweeps}}) {
        const nlohmann::json& methods = (*doc)["baselines"]["methods"];
        const nlohmann::json& overall = (*sweeps)["overall"];
        md += "| " + name + " | LVST, sweeps only (`--refine off`) | " +
              fixed(overall.value("psnr_srgb", 0.0), 2) + " | " +
              fixed(overall.value("psnr_srgb_half", 0.0), 2) + " | " +
              (methods.contains("lvst") ? thousands(methods["lvst"].value("floats", 0.0)) : "") +
              " | " + fixed(swept["fit"].value("seconds", 0.0), 2) + " |\n";
        for (const char* key : {"lvst", "knn", "pca", "one_layer"}) {
            if (!methods.contains(key)) continue;
            const nlohmann::json& m = methods[key];
            md += "| " + name + " | " + m.value("label", std::string(key)) + " | " +
                  fixed(m.value("psnr_srgb", 0.0), 2) + " | " +
                  fixed(m.value("psnr_srgb_half", 0.0), 2) + " | " +
                  thousands(m.value("floats", 0.0)) + " | " +
                  fixed(m.value("build_seconds", 0.0), 2) + " |\n";
        }
    }
    md += "\nStorage on disk: `" + material.filename().string() + "` " +
          thousands(double(bytes_of(material))) + " bytes (half-float OpenEXR, zip), `" +
          material.stem().string() + ".lvstpack` " +
          thousands(double(bytes_of(dir / (material.stem().string() + ".lvstpack")))) +
          " bytes (the packed form an engine loads from memory), the capture `btf/` " +
          thousands(double(bytes_of(dir / "btf"))) + " bytes.\n\n";
    md += "## Pictures\n\n";
    for (const auto& [file, caption] : pictures)
        md += "![" + caption + "](" + file + ")\n\n*" + caption + "*\n\n";
    md += "## Steps\n\n| command | s |\n|---|---|\n";
    for (const auto& [line, s] : step_log()) md += "| `" + line + "` | " + fixed(s, 1) + " |\n";
    md += "\nTotal " + fixed(seconds, 1) + " s.\n";
    lvst::io::write_text_file(dir / "report.md", md);
}

bool has_command(CLI::App& app, const std::string& name) {
    for (auto* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        if (sub->get_name() == name) return true;
    return false;
}

using Captions = std::vector<std::pair<std::string, std::string>>;  // file, caption

// Where every step of the demo reads and writes, under the output folder.
struct DemoPaths {
    fs::path dir;
    std::string btf, held, grazing;          // the capture, and the two sets it is judged on
    std::string material, sweeps_only, big;  // the fit, the fit without refinement, the tile

    DemoPaths(const DemoOptions& o)
        : dir(o.output),
          btf((dir / "btf").string()),
          held((dir / "held-out").string()),
          grazing((dir / "grazing").string()),
          material((dir / (o.preset + ".lvst")).string()),
          sweeps_only((dir / (o.preset + "-sweeps.lvst")).string()),
          big((dir / (o.preset + "-big.lvst")).string()) {}
};

// A capture window onto a deep sample (gen's default for materials), the same sample seen
// from off-grid directions the fit never gets, and at grazing views beyond the capture's
// 75 degrees: the two sets the material is judged on, against the baselines.
void generate_captures(const fs::path& exe, const DemoOptions& o, const DemoPaths& p) {
    const std::string size = std::to_string(o.size);
    run_step(exe, {"gen", o.preset, "-o", p.btf, "--size", size, "--seed", "1"});
    run_step(exe, {"gen", o.preset, "-o", p.held, "--size", size, "--seed", "1", "--views",
                   "random:16", "--lights", "random:16"});
    run_step(exe, {"gen", o.preset, "-o", p.grazing, "--size", size, "--seed", "1", "--grazing",
                   "--lights", "random:8"});
}

// The default fit, and the same fit without the joint refinement: what the paper's sweeps
// alone give.
void fit_both(const fs::path& exe, const DemoOptions& o, const DemoPaths& p) {
    std::vector<std::string> fit{"fit", p.btf, "-o", p.material};
    if (o.layers > 0) {
        fit.push_back("--layers");
        fit.push_back(std::to_string(o.layers));
    }
    run_step(exe, fit);
    fit[3] = p.sweeps_only;
    fit.push_back("--refine");
    fit.push_back("off");
    run_step(exe, fit);
}

// Both fits against the held-out and grazing sets (the default one against the baselines
// too), re-rendered for every sample of the three sets, and packed.
void evaluate_and_render(const fs::path& exe, const DemoOptions& o, const DemoPaths& p) {
    const fs::path& dir = p.dir;
    run_step(exe, {"info", p.material});
    run_step(exe, {"eval", p.material, p.held, "--baselines", "--train", p.btf, "--json",
                   (dir / "eval-held-out.json").string()});
    run_step(exe, {"eval", p.material, p.grazing, "--baselines", "--train", p.btf, "--json",
                   (dir / "eval-grazing.json").string()});
    run_step(exe, {"eval", p.sweeps_only, p.held, "--json",
                   (dir / "eval-held-out-sweeps.json").string()});
    run_step(exe, {"eval", p.sweeps_only, p.grazing, "--json",
                   (dir / "eval-grazing-sweeps.json").string()});
    run_step(exe, {"render-btf", p.material, "--like", p.btf, "-o", (dir / "rendered").string()});
    run_step(exe, {"render-btf", p.material, "--like", p.held, "-o",
                   (dir / "rendered-held-out").string()});
    run_step(exe, {"render-btf", p.material, "--like", p.grazing, "-o",
                   (dir / "rendered-grazing").string()});
    run_step(exe, {"render-btf", p.sweeps_only, "--like", p.held, "-o",
                   (dir / "rendered-held-out-sweeps").string()});
    run_step(exe, {"render-btf", p.sweeps_only, "--like", p.grazing, "-o",
                   (dir / "rendered-grazing-sweeps").string()});
    run_step(exe, {"pack", p.material, "-o", (dir / (o.preset + ".lvstpack")).string()});
}

// The synthesized tile, drawn tiled on meshes where this build renders: parallax layers with
// fins at the silhouettes, shells, and the plain diffuse texture of the same material for
// comparison. Gives the pictures drawn.
Captions synthesize_and_draw(CLI::App& app, const fs::path& exe, const DemoPaths& p) {
    Captions pictures;
    run_step(exe,
             {"synth", p.material, "-o", p.big, "--size", "256x256", "--tileable", "--seed", "1"});
    if (!has_command(app, "render")) return pictures;  // a build without GL
    const struct {
        const char* file;
        const char* mesh;
        const char* mode;
        bool fins;
        const char* caption;
    } views[] = {
        {"sphere-parallax-fins.png", "sphere", "parallax", true,
         "synthesized 256x256 tile on a sphere: parallax layers + fins"},
        {"cylinder-shells.png", "cylinder", "shells", false, "the same on a cylinder: shells"},
        {"torus-parallax-fins.png", "torus", "parallax", true,
         "the same on a torus: parallax layers + fins"},
        {"sphere-diffuse.png", "sphere", "diffuse", false,
         "baseline: a plain diffuse texture of the same material"},
    };
    for (const auto& v : views) {
        std::vector<std::string> args{"render",    p.big,     "-o",       (p.dir / v.file).string(),
                                      "--mesh",    v.mesh,    "--mode",   v.mode,
                                      "--size",    "512x512", "--camera", "60,-90,3",
                                      "--samples", "4"};
        if (v.fins) args.push_back("--fins");
        run_step(exe, args);
        pictures.emplace_back(v.file, v.caption);
    }
    return pictures;
}

// Sheets: captured against rendered (held out and grazing), and the fitted layers.
Captions write_sheets(const DemoPaths& p) {
    const fs::path& dir = p.dir;
    Captions sheets;
    sheets.emplace_back(
        "sheet-held-out.png",
        "held-out directions: captured (top), the sweeps alone (middle), the default fit with "
        "the joint refinement (bottom); " +
            write_comparison_sheet(p.held,
                                   {dir / "rendered-held-out-sweeps", dir / "rendered-held-out"},
                                   dir / "sheet-held-out.png", 8));
    sheets.emplace_back(
        "sheet-grazing.png",
        "grazing views beyond the capture: captured (top), the sweeps alone (middle), the "
        "default fit with the joint refinement (bottom); " +
            write_comparison_sheet(p.grazing,
                                   {dir / "rendered-grazing-sweeps", dir / "rendered-grazing"},
                                   dir / "sheet-grazing.png", 8));
    write_layer_sheet(p.material, dir / "sheet-layers.png");
    sheets.emplace_back("sheet-layers.png",
                        "the fitted layers over the window, top layer first: Kd, attenuation a "
                        "(white: transparent), normal ((N + 1) / 2), diffuse radiance term Ld");
    return sheets;
}

// An earlier demo's output, moved aside while a new one is made in its place (the steps
// write into the output folder by its final name, so that the paths recorded in the fitted
// materials and reports stay true) and put back if the new run fails or is interrupted.
class PreviousOutput {
public:
    explicit PreviousOutput(const fs::path& dir) : dir_(dir) {
        std::error_code ec;
        io::remove_stale_temporaries(dir_);
        existed_ = fs::is_directory(dir_, ec);
        if (existed_ && !fs::is_empty(dir_, ec)) {
            aside_ = io::sibling_temp(dir_, "old");
            fs::rename(dir_, aside_, ec);
            if (ec) throw InputError(dir_, "cannot be moved aside for the new run: " + ec.message());
        }
        fs::create_directory(dir_, ec);
        if (ec) {
            restore();
            throw InputError(dir_, "cannot be made: " + ec.message());
        }
    }
    PreviousOutput(const PreviousOutput&) = delete;
    PreviousOutput& operator=(const PreviousOutput&) = delete;
    // The new run failed: its partial output goes and the old one comes back as it was.
    void restore() {
        std::error_code ec;
        fs::remove_all(dir_, ec);
        if (!aside_.empty()) fs::rename(aside_, dir_, ec);
        else if (existed_) fs::create_directory(dir_, ec);
    }
    // The new run is complete: the old output is no longer needed.
    void discard() {
        std::error_code ec;
        if (!aside_.empty()) fs::remove_all(aside_, ec);
    }

private:
    fs::path dir_, aside_;
    bool existed_ = false;
};

void run_pipeline(CLI::App& app, const DemoOptions& o, const DemoPaths& p) {
    const auto start = std::chrono::steady_clock::now();
    const fs::path exe = self_executable();
    generate_captures(exe, o, p);
    fit_both(exe, o, p);
    evaluate_and_render(exe, o, p);
    Captions pictures = synthesize_and_draw(app, exe, p);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const Captions sheets = write_sheets(p);
    pictures.insert(pictures.begin(), sheets.begin(), sheets.end());
    write_report(p.dir, o.preset, p.material, p.sweeps_only, pictures, seconds);
    std::fprintf(
        stderr,
        "\ndemo: done in %.1f s. Results in %s: btf/ (the capture), held-out/ and grazing/ "
        "(directions the fit never saw), %s (fitted material), rendered/ (the material "
        "re-rendered for every sample of btf/), eval-held-out.json and eval-grazing.json "
        "(errors against kNN, PCA and one layer), meshes rendered from a synthesized tile; "
        "report.md shows the figures and pictures.\n",
        seconds, p.dir.string().c_str(), fs::path(p.material).filename().string().c_str());
}

void run(CLI::App& app, const DemoOptions& o) {
    // The output rule (output_policy.hpp) before any work: an existing folder is replaced only
    // when it is empty or an earlier demo's output, and its parent must exist.
    io::check_output(o.output, io::OutputKind::DemoFolder, {});
    const DemoPaths p(o);
    PreviousOutput previous(p.dir);
    try {
        run_pipeline(app, o, p);
    } catch (...) {
        previous.restore();
        throw;
    }
    previous.discard();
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
