// Decode rate of UBO2014 `.btf` samples against decoding the same samples from PNG files written
// by btf::write_sample_image (load_sample_linear: file read + PNG decode + sRGB table), one
// thread each, in the same run: Ubo2014File::decode (one rank-K matrix-vector product per channel
// and sample) and Ubo2014File::decode_many in batches of --batch samples (one matrix-matrix
// product per channel and batch, what the fitter's sample stream calls). The file is synthetic
// (random factors, the test writer; directions on a spiral over the hemisphere to 75 degrees),
// written to a temporary folder, so the figures are reproducible anywhere.
//
// With --fit, `lvst fit FILE -o DIR/fit.lvst FIT-ARGS...` then runs as a child process and its
// wall time and peak resident memory (wait4's ru_maxrss) are reported against the size of the
// factors and of the decoded BTF: the streaming claim of docs/datasets.md. The full UBO2014 size:
//
//   lvst_bench_ubo2014 --size 400 --views 151 --lights 151 --rank 128 --fit
//
//   lvst_bench_ubo2014 [--size 128] [--views 16] [--lights 16] [--rank 32] [--samples 64]
//                      [--batch 16] [--repeat 3] [--dir DIR] [--keep]
//                      [--fit [-- FIT-ARGS...]]   (default FIT-ARGS: --layers 2 --sweeps 1
//                                                   --max-samples 64)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/ubo2014.hpp>

#include "../tests/fit/ubo2014_writer.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

struct Args {
    int size = 128, views = 16, lights = 16, rank = 32, samples = 64, batch = 16, repeat = 3;
    std::string dir;
    bool keep = false;
    bool fit = false;
    std::vector<std::string> fit_args;
};

// n directions (theta, phi in radians) spread evenly over the cap theta <= 75 degrees: equal
// areas in cos(theta), phi by the golden angle.
std::vector<std::pair<float, float>> spiral_directions(int n) {
    std::vector<std::pair<float, float>> d;
    const double cos_max = std::cos(75.0 * 3.14159265358979 / 180.0);
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (1.0 - cos_max) * (double(i) + 0.5) / double(n);
        d.push_back({static_cast<float>(std::acos(z)),
                     static_cast<float>(std::fmod(2.39996322972865332 * i, 2 * 3.14159265358979))});
    }
    return d;
}

struct ChildRun {
    int status = -1;
    double seconds = 0;
    double peak_mib = 0;
};

// Runs argv as a child process; its exit status, wall time and peak resident set.
ChildRun run_child(const std::vector<std::string>& argv) {
    std::vector<char*> cargs;
    for (const std::string& s : argv) cargs.push_back(const_cast<char*>(s.c_str()));
    cargs.push_back(nullptr);
    const auto t0 = Clock::now();
    const pid_t pid = ::fork();
    if (pid < 0) {
        std::perror("fork");
        std::exit(1);
    }
    if (pid == 0) {
        ::execv(cargs[0], cargs.data());
        std::perror(cargs[0]);
        ::_exit(127);
    }
    ChildRun r;
    struct rusage ru {};
    int status = 0;
    if (::wait4(pid, &status, 0, &ru) != pid) {
        std::perror("wait4");
        std::exit(1);
    }
    r.seconds = seconds_since(t0);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.peak_mib = double(ru.ru_maxrss) / 1024.0;  // KiB on Linux
    return r;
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
        if (s == "--size") a.size = std::stoi(value());
        else if (s == "--views") a.views = std::stoi(value());
        else if (s == "--lights") a.lights = std::stoi(value());
        else if (s == "--rank") a.rank = std::stoi(value());
        else if (s == "--samples") a.samples = std::stoi(value());
        else if (s == "--batch") a.batch = std::max(1, std::stoi(value()));
        else if (s == "--repeat") a.repeat = std::stoi(value());
        else if (s == "--dir") a.dir = value();
        else if (s == "--keep") a.keep = true;
        else if (s == "--fit") a.fit = true;
        else if (s == "--") {
            a.fit_args.assign(argv + i + 1, argv + argc);
            break;
        } else {
            std::fprintf(stderr, "unknown option %s\n", s.c_str());
            std::exit(2);
        }
    }
    if (a.fit_args.empty()) a.fit_args = {"--layers", "2", "--sweeps", "1", "--max-samples", "64"};
    return a;
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);
    const fs::path dir = a.dir.empty() ? fs::temp_directory_path() /
                                             ("lvst_bench_ubo2014-" + std::to_string(::getpid()))
                                       : fs::path(a.dir);
    fs::create_directories(dir);

    // A colour-model-11, half-precision file as the Bonn database stores it.
    const fs::path file = dir / "bench.btf";
    {
        std::fprintf(stderr, "writing %s ...\n", file.string().c_str());
        lvst::test::Ubo2014Spec spec;
        spec.width = spec.height = a.size;
        spec.views = spiral_directions(a.views);
        spec.lights = spiral_directions(a.lights);
        spec.color_model = 11;
        spec.scalar_size = 2;
        spec.cosine = true;
        spec.ranks = {a.rank, a.rank, a.rank};
        lvst::test::fill_random_factors(spec, 1);
        lvst::test::write_ubo2014(file, spec);
    }  // the writer's copies freed before anything is measured

    auto t0 = Clock::now();
    const lvst::btf::Ubo2014File f = lvst::btf::Ubo2014File::open(file);
    const double open_s = seconds_since(t0);
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(a.samples),
                                                f.sample_count());
    // Spread the benchmarked samples over the whole file.
    std::vector<std::size_t> ids;
    for (std::size_t i = 0; i < n; ++i) ids.push_back(i * f.sample_count() / n);

    // The same samples as PNGs (8-bit sRGB, what `lvst gen` writes), behind a manifest.
    lvst::btf::BtfDataset set;
    set.root = dir / "png";
    fs::create_directories(set.root);  // write_sample_image makes only the views' folders
    set.width = set.height = a.size;
    set.color_space = lvst::btf::ColorSpace::Srgb;
    for (std::size_t i = 0; i < n; ++i) {
        lvst::btf::BtfSample s;
        s.file = std::to_string(i) + ".png";
        const auto [l, v] = f.light_view(ids[i]);
        s.light_theta = f.light_directions_deg()[static_cast<std::size_t>(l)].first;
        s.light_phi = f.light_directions_deg()[static_cast<std::size_t>(l)].second;
        s.view_theta = f.view_directions_deg()[static_cast<std::size_t>(v)].first;
        s.view_phi = f.view_directions_deg()[static_cast<std::size_t>(v)].second;
        lvst::RgbImage im = f.decode(ids[i]);
        for (float& x : im.rgb) x = std::clamp(x, 0.f, 1.f);  // PNG cannot hold HDR
        lvst::btf::write_sample_image(set.root / s.file, im, set.color_space);
        set.samples.push_back(s);
    }
    lvst::btf::write_manifest(set);
    const lvst::btf::BtfDataset png = lvst::btf::open_dataset(set.root);

    double best_btf = 1e30, best_batch = 1e30, best_png = 1e30, sink = 0;
    const std::size_t image = static_cast<std::size_t>(a.size) * a.size * 3;
    std::vector<float> rgb(image);
    const auto batch = static_cast<std::size_t>(a.batch);
    std::vector<float> batch_rgb(batch * image);
    for (int rep = 0; rep < a.repeat; ++rep) {
        t0 = Clock::now();
        for (std::size_t i = 0; i < n; ++i) {
            f.decode(ids[i], rgb);
            sink += rgb[i % rgb.size()];
        }
        best_btf = std::min(best_btf, seconds_since(t0));
        t0 = Clock::now();
        for (std::size_t i = 0; i < n; i += batch) {
            const std::size_t m = std::min(batch, n - i);
            f.decode_many(std::span<const std::size_t>(ids).subspan(i, m),
                          std::span<float>(batch_rgb).subspan(0, m * image));
            sink += batch_rgb[i % batch_rgb.size()];
        }
        best_batch = std::min(best_batch, seconds_since(t0));
        t0 = Clock::now();
        for (std::size_t i = 0; i < n; ++i) sink += lvst::btf::load_sample_linear(png, i).rgb[0];
        best_png = std::min(best_png, seconds_since(t0));
    }

    std::printf("file       %s: %dx%d texels, %d views x %d lights, rank %d, half, model 11\n",
                file.string().c_str(), a.size, a.size, a.views, a.lights, a.rank);
    std::printf("open       %.3f s, %.1f MiB of factors (file %.1f MiB)\n", open_s,
                double(f.bytes()) / (1024.0 * 1024.0),
                double(fs::file_size(file)) / (1024.0 * 1024.0));
    std::printf("decode     %zu samples, best of %d, 1 thread\n", n, a.repeat);
    std::printf("  .btf     %.4f s, %.1f samples/s, %.2f GFLOP/s\n", best_btf,
                double(n) / best_btf,
                2.0 * 3.0 * a.rank * double(a.size) * a.size * double(n) / best_btf * 1e-9);
    std::printf("  batch    %.4f s, %.1f samples/s, %.2f GFLOP/s (decode_many, %zu per batch)\n",
                best_batch, double(n) / best_batch,
                2.0 * 3.0 * a.rank * double(a.size) * a.size * double(n) / best_batch * 1e-9,
                batch);
    std::printf("  PNG      %.4f s, %.1f samples/s\n", best_png, double(n) / best_png);
    std::printf("  ratio    .btf / PNG = %.2fx, batch / PNG = %.2fx, batch / .btf = %.2fx "
                "samples/s (checksum %.3g)\n",
                best_png / best_btf, best_png / best_batch, best_btf / best_batch, sink);
    if (a.fit) {
        const double texels = double(a.size) * a.size, samples = double(f.sample_count());
        std::vector<std::string> child = {LVST_EXE, "fit", file.string(), "-o",
                                         (dir / "fit.lvst").string()};
        child.insert(child.end(), a.fit_args.begin(), a.fit_args.end());
        std::string command;
        for (const std::string& s : child) command += (command.empty() ? "" : " ") + s;
        std::fprintf(stderr, "running %s\n", command.c_str());
        const ChildRun r = run_child(child);
        std::printf("fit        %s\n", command.c_str());
        std::printf("  exit %d, %.1f s, peak resident %.1f MiB\n", r.status, r.seconds,
                    r.peak_mib);
        std::printf("  against  the factors %.1f MiB (%.2fx), the decoded BTF %.0f MiB as 8-bit "
                    "(%.3fx) and %.0f MiB as floats (%.3fx)\n",
                    double(f.bytes()) / 1048576.0, r.peak_mib / (double(f.bytes()) / 1048576.0),
                    texels * samples * 3 / 1048576.0,
                    r.peak_mib / (texels * samples * 3 / 1048576.0),
                    texels * samples * 12 / 1048576.0,
                    r.peak_mib / (texels * samples * 12 / 1048576.0));
        if (r.status != 0) return 1;
    }
    if (!a.keep) fs::remove_all(dir);
    return 0;
}
