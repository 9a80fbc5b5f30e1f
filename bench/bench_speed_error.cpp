// Speed against error, as a user meets them: for each windowed `lvst gen` capture, `lvst fit`
// with a sweep of layer counts (1, 2, 4, 8 and the estimated default), BRDFs (diffuse,
// Lafortune), samples per solve and sweeps over the stack, each fit timed and judged by
// `lvst eval` on two sets of the same sample the fit never saw: 256 interpolated directions and
// 432 grazing ones (views at 76-80 degrees). The baselines (kNN over the raw BTF, PCA at the
// default fit's storage, one layer) come from `lvst eval --baselines` in the same run. Writes a
// CSV (one row per model and set) and, with --plot, runs bench/plot_speed_error.py on it (needs
// python3-matplotlib) for a PNG: fit seconds against PSNR, storage as labels, one panel per set
// and preset. docs/speed_vs_error.md reads the result.
//
//   lvst_bench_speed_error [--presets pile,carpet,weave,stalks,pebbles] [--size 64] [--seed 5]
//                          [--data DIR] [--out DIR] [--threads 2] [--quick] [--plot]
//
// --quick fits only 1 and 4 layers, the default, Lafortune and one sweep (5 fits per preset
// instead of 10). The data sets are made once under --data and reused.
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <lvst/io/material_folder.hpp>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

struct Args {
    std::vector<std::string> presets = {"pile", "carpet", "weave", "stalks", "pebbles"};
    int size = 64, seed = 5, threads = 2;
    fs::path data = fs::temp_directory_path() / "lvst_bench_speed_error";
    fs::path out = "speed_error";
    bool quick = false, plot = false;
};

std::vector<std::string> split_list(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", s.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (s == "--presets") a.presets = split_list(value());
        else if (s == "--size") a.size = std::stoi(value());
        else if (s == "--seed") a.seed = std::stoi(value());
        else if (s == "--threads") a.threads = std::stoi(value());
        else if (s == "--data") a.data = value();
        else if (s == "--out") a.out = value();
        else if (s == "--quick") a.quick = true;
        else if (s == "--plot") a.plot = true;
        else {
            std::fprintf(stderr, "unknown option %s\n", s.c_str());
            std::exit(2);
        }
    }
    return a;
}

std::string quoted(const fs::path& p) {
    std::string s = "\"";  // appended, not concatenated: GCC 12's false -Wrestrict
    s += p.string();
    s += '"';
    return s;
}

void run_or_die(const std::string& command) {
    std::fprintf(stderr, "+ %s\n", command.c_str());
    if (std::system(command.c_str()) != 0) {
        std::fprintf(stderr, "failed: %s\n", command.c_str());
        std::exit(1);
    }
}

std::string lvst_command(const Args& a) {
    return std::string("\"") + LVST_EXE + "\" --threads " + std::to_string(a.threads) + " ";
}

// The capture and its two evaluation sets, made with `lvst gen` unless already there.
void ensure_data(const Args& a, const std::string& preset, const fs::path& dir) {
    const std::string common = lvst_command(a) + "-q gen " + preset + " --size " +
                               std::to_string(a.size) + " --format jpg --seed " +
                               std::to_string(a.seed);
    const std::pair<const char*, const char*> sets[] = {
        {"", ""},
        {"-held", " --views random:16 --lights random:16"},
        {"-graz", " --grazing --lights random:12"}};
    for (const auto& [suffix, extra] : sets) {
        const fs::path d = dir.string() + suffix;
        if (!fs::exists(d / "btf.json")) run_or_die(common + extra + " -o " + quoted(d));
    }
}

nlohmann::json read_json(const fs::path& file) {
    std::ifstream in(file);
    return nlohmann::json::parse(in);
}

// Stored values of a material (every parameter of every layer's extent), as lvst info counts.
double stored_floats(const fs::path& model) {
    return double(lvst::read_material(model).stored_floats());
}

struct Config {
    std::string name;
    std::string fit_args;
    bool baselines = false;  // the default fit: its eval also computes the baselines
};

std::vector<Config> configs(bool quick) {
    std::vector<Config> c = {
        {"1 layer", "--layers 1", false},
        {"4 layers", "--layers 4", false},
        {"default", "", true},
        {"default, Lafortune", "--brdf lafortune", false},
        {"default, 1 sweep", "--sweeps 1", false},
    };
    if (!quick) {
        c.push_back({"2 layers", "--layers 2", false});
        c.push_back({"8 layers", "--layers 8", false});
        c.push_back({"default, 96 samples/solve", "--max-samples 96", false});
        c.push_back({"default, 192 samples/solve", "--max-samples 192", false});
        c.push_back({"default, 5 sweeps", "--sweeps 5", false});
    }
    return c;
}

std::string csv_text(std::string s) {
    for (char& ch : s)
        if (ch == ',') ch = ';';
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);
    fs::create_directories(a.out);
    fs::create_directories(a.data);
    const fs::path csv_file = a.out / "speed_error.csv";
    std::ofstream csv(csv_file);
    csv << "preset,model,kind,layers,brdf,fit_seconds,floats,floats_per_texel,set,psnr_srgb,"
           "psnr_srgb_half,rmse\n";
    std::printf("%-8s %-28s %6s %9s %12s %9s %9s\n", "preset", "model", "layers", "fit s",
                "floats/texel", "interp", "grazing");
    for (const std::string& preset : a.presets) {
        const fs::path dir = a.data / (preset + "-" + std::to_string(a.size) + "-s" +
                                       std::to_string(a.seed));
        ensure_data(a, preset, dir);
        const double texels = double(a.size) * a.size;
        for (const Config& c : configs(a.quick)) {
            std::string tag = c.name;
            for (char& ch : tag)
                if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
            const fs::path model = a.out / (preset + "-" + tag + ".lvst");
            fs::remove_all(model);
            const auto t0 = Clock::now();
            run_or_die(lvst_command(a) + "fit " + quoted(dir) + " -o " + quoted(model) + " " +
                       c.fit_args + " 2> " + quoted(a.out / (preset + "-" + tag + ".fit.log")) +
                       " > /dev/null");
            const double fit_s = std::chrono::duration<double>(Clock::now() - t0).count();
            const nlohmann::json mj = read_json(model / "material.json");
            const int layers = static_cast<int>(mj["layers"].size());
            const std::string brdf = mj["brdf"].get<std::string>();
            double psnr[2] = {0, 0};
            for (int set = 0; set < 2; ++set) {
                const std::string set_name = set == 0 ? "interpolated" : "grazing";
                const fs::path eval_dir = dir.string() + (set == 0 ? "-held" : "-graz");
                const fs::path json = a.out / (preset + "-" + tag + "-" + set_name + ".json");
                run_or_die(lvst_command(a) + "eval " + quoted(model) + " " + quoted(eval_dir) +
                           (c.baselines ? " --baselines --train " + quoted(dir) : "") +
                           " --json " + quoted(json) + " > /dev/null 2>&1");
                const nlohmann::json j = read_json(json);
                psnr[set] = j["overall"]["psnr_srgb"].get<double>();
                if (c.baselines) {
                    for (const auto& [key, method] : j["baselines"]["methods"].items()) {
                        const bool is_lvst = key == "lvst";
                        const double seconds =
                            is_lvst ? fit_s : method["build_seconds"].get<double>();
                        const double floats = method["floats"].get<double>();
                        csv << preset << ","
                            << csv_text(is_lvst ? c.name : method["label"].get<std::string>())
                            << "," << (is_lvst ? "lvst" : key) << "," << (is_lvst ? layers : 0)
                            << "," << (is_lvst ? brdf : "") << "," << seconds << "," << floats
                            << "," << floats / texels << "," << set_name << ","
                            << method["psnr_srgb"].get<double>() << ","
                            << method["psnr_srgb_half"].get<double>() << ","
                            << method["rmse"].get<double>() << "\n";
                    }
                } else {
                    const double floats = stored_floats(model);
                    csv << preset << "," << csv_text(c.name) << ",lvst," << layers << "," << brdf
                        << "," << fit_s << "," << floats << "," << floats / texels << ","
                        << set_name << "," << psnr[set] << ","
                        << j["overall"]["psnr_srgb_half"].get<double>() << ","
                        << j["overall"]["rmse"].get<double>() << "\n";
                }
            }
            csv.flush();
            std::printf("%-8s %-28s %6d %9.1f %12.1f %9.2f %9.2f\n", preset.c_str(),
                        c.name.c_str(), layers, fit_s, stored_floats(model) / texels, psnr[0],
                        psnr[1]);
            std::fflush(stdout);
        }
    }
    csv.close();
    std::printf("csv        %s\n", csv_file.string().c_str());
    if (a.plot) {
        const fs::path png = a.out / "speed_error.png";
        // Debian's interpreter, where python3-matplotlib installs (not a user's virtualenv).
        run_or_die("/usr/bin/python3 " + quoted(fs::path(LVST_SOURCE_DIR) / "bench" /
                                       "plot_speed_error.py") +
                   " " + quoted(csv_file) + " " + quoted(png));
        std::printf("plot       %s\n", png.string().c_str());
    }
    return 0;
}
