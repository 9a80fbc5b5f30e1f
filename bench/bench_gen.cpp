// Speed of `lvst gen`: the time to trace and write a full UBO2003 set (81 views x 81 lights) of
// a preset, and, as the ratio this benchmark claims, the speed-up of the periodic uniform grid
// over brute-force tracing (every primitive instance tested), measured in the same run on the
// same small subset of directions (2 views x 9 lights).
//
//   lvst_bench_gen [--threads T (2)] [--size N (64)] [--spp S (4)] [--preset NAME|all (carpet)]
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <lvst/groundtruth/groundtruth.hpp>
#include <lvst/runtime/direction.hpp>

namespace {

using namespace lvst;
using namespace lvst::btf;
using namespace lvst::groundtruth;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Traces `views` x `light_list` in memory (no files), returns seconds.
double trace_subset(const GroundTruthScene& scene, const TraceOptions& t, const DirectionList& views,
                    const DirectionList& light_list, int threads) {
    std::vector<glm::vec3> lights;
    for (const auto& [th, ph] : light_list) lights.push_back(direction_from_degrees(th, ph));
    const auto t0 = Clock::now();
    double checksum = 0.0;
    for (const auto& [th, ph] : views) {
        const auto images = render_groundtruth_view(scene, direction_from_degrees(th, ph), lights, t, threads);
        for (const auto& img : images) checksum += img.rgb[img.rgb.size() / 2];
    }
    const double s = seconds_since(t0);
    if (checksum < 0) std::printf("impossible\n");  // keeps the work observable
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    int threads = 2, size = 64, spp = 4;
    std::string preset_name = "carpet";
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--threads") threads = std::atoi(argv[i + 1]);
        else if (a == "--size") size = std::atoi(argv[i + 1]);
        else if (a == "--spp") spp = std::atoi(argv[i + 1]);
        else if (a == "--preset") preset_name = argv[i + 1];
        else {
            std::fprintf(stderr, "usage: %s [--threads T] [--size N] [--spp S] [--preset NAME|all]\n", argv[0]);
            return 2;
        }
    }
    std::vector<GroundTruthPreset> presets;
    for (const auto& p : groundtruth_presets())
        if (!p.test_scene && (preset_name == "all" || p.name == preset_name)) presets.push_back(p.preset);
    if (presets.empty()) {
        std::fprintf(stderr, "unknown preset %s\n", preset_name.c_str());
        return 2;
    }
    const auto out = std::filesystem::temp_directory_path() /
                     ("lvst_bench_gen_" + std::to_string(::getpid()));
    std::printf("lvst gen benchmark: %dx%d, spp %d, %d threads\n", size, size, spp, threads);
    for (GroundTruthPreset preset : presets) {
        SceneOptions so;
        so.width = so.height = size;
        const GroundTruthScene scene = make_groundtruth_scene(preset, so);
        TraceOptions t;
        t.spp = spp;
        const std::string name(groundtruth_presets()[std::size_t(preset)].name);

        // The full data set, written as the command writes it.
        GenerateOptions g;
        g.threads = threads;
        auto t0 = Clock::now();
        const std::clock_t c0 = std::clock();
        const BtfDataset set = generate_groundtruth_dataset(scene, t, g, out);
        const double full = seconds_since(t0);
        const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;  // all threads
        std::filesystem::remove_all(out);
        const double rays = double(set.samples.size()) * size * size * spp;
        std::printf("%-8s %zu primitives: full set %zu images in %.2f s wall, %.2f s CPU (%.0f "
                    "images/s, %.1f M shaded samples/s)\n",
                    name.c_str(), scene.primitive_count(), set.samples.size(), full, cpu,
                    double(set.samples.size()) / full, rays / full * 1e-6);
        std::fflush(stdout);

        // Grid against brute force on the same 2 views x 9 lights, in memory (brute force tests
        // every primitive instance: thousands per ray, so only a small subset is affordable).
        const DirectionList views{{0.f, 0.f}, {75.f, 225.f}};
        const DirectionList lights = parse_direction_list("9", "--lights");
        const double grid = trace_subset(scene, t, views, lights, threads);
        TraceOptions brute = t;
        brute.accelerate = false;
        const double all = trace_subset(scene, brute, views, lights, threads);
        std::printf("%-8s 2x9 subset: grid %.3f s, brute force %.2f s, speed-up x%.0f\n",
                    name.c_str(), grid, all, all / grid);
        std::fflush(stdout);
    }
    return 0;
}
