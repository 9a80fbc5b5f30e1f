// Decode rate of UBO2014 `.btf` samples (Ubo2014File::decode: one rank-K matrix-vector product
// per channel, colour model 11 undone) against decoding the same samples from PNG files written
// by btf::write_sample_image (load_sample_linear: file read + PNG decode + sRGB table), one
// thread each, in the same run. The file is synthetic (random factors, the test writer), written
// to a temporary folder, so the figures are reproducible anywhere.
//
//   lvst_bench_ubo2014 [--size 128] [--views 16] [--lights 16] [--rank 32] [--samples 64]
//                      [--repeat 3] [--dir DIR] [--keep]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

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
    int size = 128, views = 16, lights = 16, rank = 32, samples = 64, repeat = 3;
    std::string dir;
    bool keep = false;
};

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
        else if (s == "--repeat") a.repeat = std::stoi(value());
        else if (s == "--dir") a.dir = value();
        else if (s == "--keep") a.keep = true;
        else {
            std::fprintf(stderr, "unknown option %s\n", s.c_str());
            std::exit(2);
        }
    }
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
    lvst::test::Ubo2014Spec spec;
    spec.width = spec.height = a.size;
    for (int v = 0; v < a.views; ++v)
        spec.views.push_back({1.2f * float(v) / float(a.views), 0.7f * float(v)});
    for (int l = 0; l < a.lights; ++l)
        spec.lights.push_back({1.2f * float(l) / float(a.lights), 1.3f * float(l)});
    spec.color_model = 11;
    spec.scalar_size = 2;
    spec.cosine = true;
    spec.ranks = {a.rank, a.rank, a.rank};
    lvst::test::fill_random_factors(spec, 1);
    const fs::path file = dir / "bench.btf";
    lvst::test::write_ubo2014(file, spec);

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

    double best_btf = 1e30, best_png = 1e30, sink = 0;
    std::vector<float> rgb(static_cast<std::size_t>(a.size) * a.size * 3);
    for (int rep = 0; rep < a.repeat; ++rep) {
        t0 = Clock::now();
        for (std::size_t i = 0; i < n; ++i) {
            f.decode(ids[i], rgb);
            sink += rgb[i % rgb.size()];
        }
        best_btf = std::min(best_btf, seconds_since(t0));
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
    std::printf("  PNG      %.4f s, %.1f samples/s\n", best_png, double(n) / best_png);
    std::printf("  ratio    .btf / PNG = %.2fx samples/s (checksum %.3g)\n", best_png / best_btf,
                sink);
    if (!a.keep) fs::remove_all(dir);
    return 0;
}
