// Loading speed of BTF data sets: SampleStore::load (OpenCV decode + structure checks into the
// resident 8-bit store) against plain OpenImageIO decoding of the same files (one
// OIIO::ImageInput per file, same thread count, same destination buffer), and plain
// cv::imread. The data set is generated here (UBO2003 names, smooth procedural PNGs) in a
// temporary folder, so the figures are reproducible on any machine.
//
//   lvst_bench_load [--size 64] [--views 81] [--lights 81] [--threads T] [--format png|jpg|exr]
//                   [--repeat 3] [--dir DIR] [--keep]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <unistd.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/io/parallel.hpp>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Resident set size (current and peak) of this process in MiB, from /proc/self/status.
void memory_mib(double& rss, double& peak) {
    rss = peak = 0;
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("VmRSS:", 0) == 0) rss = std::stod(line.substr(6)) / 1024.0;
        if (line.rfind("VmHWM:", 0) == 0) peak = std::stod(line.substr(6)) / 1024.0;
    }
}

// A smooth, sample-dependent texture (compresses like a real photograph, not like noise).
lvst::RgbImage make_image(int size, std::size_t k) {
    lvst::RgbImage img(size, size);
    const float phase = static_cast<float>(k % 97) * 0.13f;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const float u = static_cast<float>(x) / static_cast<float>(size);
            const float v = static_cast<float>(y) / static_cast<float>(size);
            float* p = img.pixel(x, y);
            p[0] = 0.5f + 0.4f * std::sin(9.f * u + phase) * std::cos(7.f * v);
            p[1] = 0.4f + 0.3f * std::sin(13.f * (u + v) + 2.f * phase);
            p[2] = 0.3f + 0.25f * std::cos(11.f * u * v + phase) + 0.05f * std::sin(40.f * u);
        }
    return img;
}

struct Args {
    int size = 64, views = 81, lights = 81, threads = 0, repeat = 3;
    std::string format = "png";
    fs::path dir;
    bool keep = false;
};

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", s.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (s == "--size")
            a.size = std::stoi(next());
        else if (s == "--views")
            a.views = std::stoi(next());
        else if (s == "--lights")
            a.lights = std::stoi(next());
        else if (s == "--threads")
            a.threads = std::stoi(next());
        else if (s == "--repeat")
            a.repeat = std::max(1, std::stoi(next()));
        else if (s == "--format")
            a.format = next();
        else if (s == "--dir")
            a.dir = next();
        else if (s == "--keep")
            a.keep = true;
        else {
            std::fprintf(
                stderr,
                "usage: lvst_bench_load [--size 64] [--views 81] [--lights 81] [--threads T]"
                " [--format png|jpg|exr] [--repeat 3] [--dir DIR] [--keep]\n");
            std::exit(2);
        }
    }
    if (a.format != "png" && a.format != "jpg" && a.format != "exr") {
        std::fprintf(stderr, "--format must be png, jpg or exr\n");
        std::exit(2);
    }
    a.views = std::clamp(a.views, 1, 81);
    a.lights = std::clamp(a.lights, 1, 81);
    if (a.threads <= 0) a.threads = lvst::default_thread_count();
    if (a.dir.empty())
        a.dir = fs::temp_directory_path() / ("lvst_bench_load_" + std::to_string(::getpid()));
    return a;
}

}  // namespace

int main(int argc, char** argv) {
    const Args args = parse(argc, argv);
    const auto dirs = lvst::btf::ubo2003_directions();
    std::printf(
        "bench_load: %d views x %d lights = %d %s images of %dx%d, %d threads, best of %d\n",
        args.views, args.lights, args.views * args.lights, args.format.c_str(), args.size,
        args.size, args.threads, args.repeat);
    std::printf("OpenImageIO %s, OpenCV %s\n", OIIO_VERSION_STRING, CV_VERSION);

    // ----- generate -----
    fs::remove_all(args.dir);
    fs::create_directories(args.dir);
    std::vector<lvst::btf::BtfSample> samples;
    for (int v = 0; v < args.views; ++v)
        for (int l = 0; l < args.lights; ++l) {
            lvst::btf::BtfSample s;
            s.view_theta = dirs[static_cast<std::size_t>(v)].first;
            s.view_phi = dirs[static_cast<std::size_t>(v)].second;
            s.light_theta = dirs[static_cast<std::size_t>(l)].first;
            s.light_phi = dirs[static_cast<std::size_t>(l)].second;
            s.file = lvst::btf::ubo2003_file_name(static_cast<std::size_t>(l), s, args.format);
            samples.push_back(s);
        }
    auto t0 = Clock::now();
    lvst::parallel_for(samples.size(), args.threads, 16, [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k)
            lvst::btf::write_sample_image(
                args.dir / samples[k].file, make_image(args.size, k),
                args.format == "exr" ? lvst::btf::ColorSpace::Linear : lvst::btf::ColorSpace::Srgb);
    });
    const double t_write = seconds_since(t0);
    std::uintmax_t file_bytes = 0;
    for (const auto& s : samples) file_bytes += fs::file_size(args.dir / s.file);
    const double n = static_cast<double>(samples.size());
    const double file_mb = static_cast<double>(file_bytes) / 1e6;
    const double decoded_mb = n * args.size * args.size * 3 / 1e6;
    std::printf("write_sample_image: %.3f s (%.0f images/s), %.1f MB of files\n", t_write,
                n / t_write, file_mb);

    // ----- open (names + header check) -----
    t0 = Clock::now();
    const lvst::btf::BtfDataset set =
        lvst::btf::open_dataset(args.dir, {.check_image_sizes = true, .threads = args.threads});
    const double t_open = seconds_since(t0);
    std::printf("open_dataset (parse names, read %zu headers): %.3f s\n", set.samples.size(),
                t_open);

    // ----- timed loaders, best of `repeat`, interleaved so that cache state is shared -----
    const std::size_t per = static_cast<std::size_t>(set.width) * set.height * 3;
    // EXR sets are stored as half, so the OIIO baseline reads half too; OpenCV is built
    // without OpenEXR in Debian (OPENCV_IO_ENABLE_OPENEXR), so it has no EXR line.
    const bool exr = args.format == "exr";
    const OIIO::TypeDesc oiio_type = exr ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8;
    // Every loader builds its resident buffer from scratch in each repeat, as the store does.
    std::atomic<int> oiio_failures{0}, cv_failures{0};
    double best_store = 1e30, best_oiio = 1e30, best_cv = 1e30, best_expand = 1e30;
    double expand_checksum = 0;
    std::size_t store_bytes = 0;
    double rss_before = 0, peak_before = 0, rss_after = 0, peak_after = 0;
    memory_mib(rss_before, peak_before);
    auto run_store = [&](int r) {
        const auto t = Clock::now();
        const lvst::btf::SampleStore store = lvst::btf::SampleStore::load(set, args.threads);
        best_store = std::min(best_store, seconds_since(t));
        store_bytes = store.bytes();
        if (r == 0) memory_mib(rss_after, peak_after);
        // On-demand expansion to linear floats (what a fitter pays per sample and sweep),
        // single-threaded: every sample once.
        std::vector<float> rgb(per);
        double checksum = 0;
        const auto td = Clock::now();
        for (std::size_t k = 0; k < store.size(); ++k) {
            store.decode_linear(k, rgb);
            checksum += rgb[k % per];
        }
        best_expand = std::min(best_expand, seconds_since(td));
        expand_checksum = checksum;
    };
    auto run_oiio = [&] {
        const auto t = Clock::now();
        std::vector<std::uint8_t> buf(per * set.samples.size() * oiio_type.size());
        lvst::parallel_for(set.samples.size(), args.threads, 8, [&](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) {
                auto in = OIIO::ImageInput::open((set.root / set.samples[k].file).string());
                if (!in || !in->read_image(0, 0, 0, 3, oiio_type,
                                           buf.data() + k * per * oiio_type.size())) {
                    ++oiio_failures;
                    (void)OIIO::geterror();
                }
            }
        });
        best_oiio = std::min(best_oiio, seconds_since(t));
    };
    auto run_cv = [&] {
        if (exr) return;
        const auto t = Clock::now();
        std::vector<std::uint8_t> buf(per * set.samples.size());
        lvst::parallel_for(set.samples.size(), args.threads, 8, [&](std::size_t b, std::size_t e) {
            for (std::size_t k = b; k < e; ++k) {
                cv::Mat m = cv::imread((set.root / set.samples[k].file).string(), cv::IMREAD_COLOR);
                if (m.empty() || !m.isContinuous() || m.total() * 3 != per) {
                    ++cv_failures;
                    continue;
                }
                std::memcpy(buf.data() + k * per, m.data, per);  // BGR; not swapped (baseline)
            }
        });
        best_cv = std::min(best_cv, seconds_since(t));
    };
    // The loader that runs right after a large buffer was freed pays more page faults (measured:
    // ~25% on EXR), so the order rotates every repeat; each loader's best time is kept.
    for (int r = 0; r < args.repeat; ++r) {
        switch (r % 3) {
            case 0:
                run_store(r);
                run_oiio();
                run_cv();
                break;
            case 1:
                run_oiio();
                run_cv();
                run_store(r);
                break;
            default:
                run_cv();
                run_store(r);
                run_oiio();
                break;
        }
    }
    if (oiio_failures || cv_failures)
        std::printf("WARNING: %d OIIO and %d OpenCV decode failures\n", oiio_failures.load(),
                    cv_failures.load());

    auto line = [&](const char* name, double t) {
        std::printf("%-44s %7.3f s  %8.0f images/s  %7.1f MB/s files  %7.1f MB/s decoded\n", name,
                    t, n / t, file_mb / t, decoded_mb / t);
    };
    line(exr ? "SampleStore::load (OIIO half + finite check)"
             : "SampleStore::load (cv::imdecode + checks)",
         best_store);
    line("baseline: OIIO::ImageInput loop", best_oiio);
    if (!exr) line("reference: plain cv::imread loop", best_cv);
    std::printf("ratio SampleStore / OIIO speed: %.2fx (>1: the store is faster)\n",
                best_oiio / best_store);
    if (!exr)
        std::printf(
            "ratio SampleStore / plain cv::imread speed: %.2fx (cost of the structure checks)\n",
            best_cv / best_store);
    std::printf(
        "decode_linear (1 thread, all samples): %.3f s, %.0f images/s, %.2f GB/s of floats"
        " (checksum %.3f)\n",
        best_expand, n / best_expand, n * static_cast<double>(per) * 4 / best_expand / 1e9,
        expand_checksum);
    std::printf(
        "store memory: %.2f MiB for %zu images (%.3f bytes per texel channel); "
        "RSS +%.1f MiB while held\n",
        static_cast<double>(store_bytes) / (1024.0 * 1024.0), set.samples.size(),
        static_cast<double>(store_bytes) / (n * static_cast<double>(per)), rss_after - rss_before);
    // Bytes per texel channel measured here, scaled to the paper's set.
    const double paper = 192.0 * 192.0 * 3.0 * 10000.0;
    std::printf(
        "paper-scale set (192x192, 10,000 images) at this rate: %.2f GB resident "
        "(float would be %.2f GB)\n",
        paper * static_cast<double>(store_bytes) / (n * static_cast<double>(per)) / 1e9,
        paper * 4 / 1e9);

    if (!args.keep)
        fs::remove_all(args.dir);
    else
        std::printf("kept %s\n", args.dir.string().c_str());
    return 0;
}
