// Synthesis benchmark: time to synthesize 512x512 and 2048x2048 materials from a 64x64, 5-layer
// exemplar with the FLANN candidate search, against the brute-force search measured in the same
// run (the speed-up), FLANN's recall of the exact best candidate, and the patch energy of the
// results (mean distance of each output neighbourhood to its nearest exemplar neighbourhood)
// next to two baselines: the exemplar itself (0) and randomly placed patches.
//
//   lvst_bench_synth [--threads T] [--sizes 512,2048] [--no-brute] [--lafortune] [--a-kd]
//   lvst_bench_synth --figure OUT.png --exemplar M.lvst [--size 256] [--seed S]
//       renders an exemplar and a tileable synthesis from it side by side (docs/images/).
//   lvst_bench_synth --seam-survey [--outputs N] [--seed S] [--a-kd]
//       the tileable-output seam figures per parameter plane (wrap / interior seams, interior
//       seams / exemplar gradient) over exemplar seeds 21..28 (48x48, 3 Lafortune layers,
//       120x104 outputs, patch 16, overlap 4), each pooled over N outputs from seed S on.
//   --a-kd: the earlier defaults (a and Kd features, PCA 8, FLANN for torus-closing patches).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include <lvst/io/material_folder.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/synth/coord_map.hpp>
#include <lvst/synth/quality.hpp>
#include <lvst/synth/synthesize.hpp>

#include "../tests/synth/procedural_exemplar.hpp"
#include "../tests/synth/seam_measure.hpp"

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::synth;

namespace {

// Process CPU time (all threads): on a shared machine wall time depends on the load, CPU time
// much less so.
double cpu_s() { return double(std::clock()) / CLOCKS_PER_SEC; }

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Randomly placed patches on the same grid, no search and no cut: the baseline for patch energy.
CoordMap random_patches(const Material& ex, int w, int h, int patch, std::uint64_t seed) {
    CoordMap m;
    m.width = w;
    m.height = h;
    m.exemplar_width = ex.width;
    m.exemplar_height = ex.height;
    m.x.resize(m.texel_count());
    m.y.resize(m.texel_count());
    std::mt19937_64 rng(seed);
    for (int py = 0; py < h; py += patch)
        for (int px = 0; px < w; px += patch) {
            const int u = int(rng() % std::uint64_t(ex.width - patch + 1));
            const int v = int(rng() % std::uint64_t(ex.height - patch + 1));
            for (int y = py; y < std::min(h, py + patch); ++y)
                for (int x = px; x < std::min(w, px + patch); ++x) {
                    m.x[m.index(x, y)] = u + x - px;
                    m.y[m.index(x, y)] = v + y - py;
                }
        }
    return m;
}

struct Run {
    double seconds = 0.0;
    double cpu = 0.0;
    SynthStats stats;
    PatchEnergy energy;
};

std::string energy_text(const PatchEnergy& e) {
    char b[160];
    std::snprintf(b, sizeof b, "patch energy mean %.5f (p90 %.4f, p99 %.4f, max %.4f)", e.mean,
                  e.p90, e.p99, e.max);
    return b;
}

Run run_synthesis(const Material& ex, SynthOptions o, bool energy) {
    NullProgress quiet;
    Run r;
    const double t0 = now_s(), c0 = cpu_s();
    SynthResult res = synthesize(ex, o, quiet);
    r.seconds = now_s() - t0;
    r.cpu = cpu_s() - c0;
    r.stats = res.stats;
    if (energy) r.energy = patch_energy_summary(ex, res.material, {.threads = o.threads});
    return r;
}

// --a-kd: the earlier defaults, for comparison in the same run conditions: a and Kd features
// (unit variance, PCA 8), and torus-closing patches searched with FLANN (4x the candidates,
// 8 cuts) instead of exhaustively.
bool g_a_kd = false;
void apply_variant(SynthOptions& o) {
    if (!g_a_kd) return;
    o.features = FeatureSet::AttenuationKd;
    o.pca_dims = 8;
    o.closing_exhaustive = false;
    o.closing_cut_candidates = 8;
}

int bench(int threads, const std::vector<int>& sizes, bool brute, bool lafortune) {
    testing::ExemplarSpec spec;
    spec.width = spec.height = 64;
    spec.layers = 5;
    spec.tileable = false;
    spec.brdf = lafortune ? BrdfModel::Lafortune : BrdfModel::Diffuse;
    spec.seed = 2026;
    const Material ex = testing::make_exemplar(spec);
    std::printf("exemplar: %dx%d, %d layers, %s, not tileable; threads %d; %d hardware threads\n",
                ex.width, ex.height, ex.layer_count(), std::string(brdf_model_name(ex.brdf)).c_str(),
                threads, default_thread_count());
    std::printf("patch energy of the exemplar itself: %.5f\n",
                patch_energy(ex, ex, {.threads = threads}));
    for (int size : sizes) {
        SynthOptions o;
        o.width = o.height = size;
        o.tileable = true;
        o.seed = 1;
        o.threads = threads;
        apply_variant(o);
        std::printf("\n== %dx%d, tileable\n", size, size);
        const Run f = run_synthesis(ex, o, true);
        std::printf("FLANN       %7.2f s wall, %7.2f s CPU  (wall: index %.2f, place %.2f, gather %.2f)  "
                    "%d patches of %d, overlap %d, %d feature dims (%.1f%% variance)\n            %s\n",
                    f.seconds, f.cpu, f.stats.seconds_index, f.stats.seconds_place, f.stats.seconds_apply,
                    f.stats.patches, f.stats.patch, f.stats.overlap, f.stats.feature_dims,
                    100.0 * f.stats.feature_variance_kept, energy_text(f.energy).c_str());
        if (brute) {
            SynthOptions b = o;
            b.search = CandidateSearch::BruteForce;
            const Run r = run_synthesis(ex, b, true);
            std::printf("brute force %7.2f s wall, %7.2f s CPU  (wall: place %.2f)\n            %s\n",
                        r.seconds, r.cpu, r.stats.seconds_place, energy_text(r.energy).c_str());
            std::printf("speed-up    %7.1fx wall, %.1fx CPU, %.1fx search+placement wall (FLANN's "
                        "index build included)\n",
                        r.seconds / f.seconds, r.cpu / f.cpu,
                        r.stats.seconds_place / (f.stats.seconds_place + f.stats.seconds_index));
        }
        SynthOptions m = o;
        m.measure_recall = true;
        NullProgress quiet;
        SynthStats st;
        synthesize_map(ex, m, quiet, &st);
        std::printf("recall      %.3f of %d placements found the exact best candidate; best error "
                    "found / exact best %.4f\n",
                    double(st.recall_hits) / std::max(1, st.recall_queries), st.recall_queries,
                    st.recall_error_ratio);
        const Material rnd = apply_coord_map(ex, random_patches(ex, size, size, f.stats.patch, 1), true, threads);
        std::printf("random patches (no search, no cut): %s\n",
                    energy_text(patch_energy_summary(ex, rnd, {.threads = threads})).c_str());
    }
    return 0;
}

void write_png(const RgbImage& img, const fs::path& file) {
    std::vector<unsigned char> px(img.rgb.size());
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = linear_to_srgb8(img.rgb[i]);
    std::string name(1, '.');  // appended: GCC 12 warns falsely (-Wrestrict) on "." + string
    name.append(file.stem().string()).append(".tmp.png");
    const fs::path temp = file.parent_path() / name;
    auto out = OIIO::ImageOutput::create(file.string());
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
    if (!out || !out->open(temp.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, px.data()) || !out->close())
        throw std::runtime_error(file.string() + ": cannot write");
    fs::rename(temp, file);
}

// Upscales by pixel replication so that small exemplars stay legible next to the output.
void blit(RgbImage& dst, const RgbImage& src, int x0, int y0, int scale) {
    for (int y = 0; y < src.height * scale; ++y)
        for (int x = 0; x < src.width * scale; ++x) {
            const float* s = src.pixel(x / scale, y / scale);
            float* d = dst.pixel(x0 + x, y0 + y);
            d[0] = s[0], d[1] = s[1], d[2] = s[2];
        }
}

int figure(const fs::path& out, const fs::path& exemplar_path, int size, std::uint64_t seed,
           int threads) {
    const Material ex = read_material(exemplar_path);
    SynthOptions o;
    o.width = o.height = size;
    o.tileable = true;
    o.seed = seed;
    o.threads = threads;
    StderrProgress progress;
    const SynthResult r = synthesize(ex, o, progress);
    // Two direction pairs (rows); exemplar left, synthesized output right.
    const DirectionPair dirs[] = {DirectionPair::from_degrees(45, 30, 0, 0),
                                  DirectionPair::from_degrees(60, 200, 30, 90)};
    // Both at the same magnification, so that a texel is as large on either side.
    const int scale = 2, gap = 8;
    const int w = (ex.width + size) * scale + gap, row_h = std::max(ex.height, size) * scale;
    RgbImage canvas(w, 2 * row_h + gap);
    std::fill(canvas.rgb.begin(), canvas.rgb.end(), 1.f);
    for (int i = 0; i < 2; ++i) {
        const RgbImage a = render_rectified(ex, dirs[i], {}, lvst::parallel_over(threads));
        const RgbImage b = render_rectified(r.material, dirs[i], {}, lvst::parallel_over(threads));
        blit(canvas, a, 0, i * (row_h + gap), scale);
        blit(canvas, b, ex.width * scale + gap, i * (row_h + gap), scale);
    }
    write_png(canvas, out);
    std::printf("figure %s: exemplar %s (%dx%d) and a %dx%d tileable synthesis, seed %llu, "
                "rendered with the model under two lightings; patch energy %.5f\n",
                out.string().c_str(), exemplar_path.string().c_str(), ex.width, ex.height, size, size, static_cast<unsigned long long>(seed), patch_energy(ex, r.material));
    return 0;
}

int seam_survey(int outputs, std::uint64_t seed, int threads) {
    int planes = 0, over_wrap = 0, over_interior = 0;
    double worst_wrap = 0.0, worst_interior = 0.0, sum_wrap = 0.0, sum_interior = 0.0;
    std::printf("seam survey: %d outputs pooled per exemplar, seeds %llu..%llu; thresholds 1.25 and 1.5\n",
                outputs, static_cast<unsigned long long>(seed),
                static_cast<unsigned long long>(seed + static_cast<std::uint64_t>(outputs) - 1));
    for (std::uint32_t es = 21; es <= 28; ++es) {
        const Material ex = lvst::synth::testing::make_exemplar({48, 48, 3, false, BrdfModel::Lafortune, es});
        SynthOptions o;
        o.width = 120;
        o.height = 104;
        o.patch = 16;
        o.overlap = 4;
        o.seed = seed;
        o.threads = threads;
        apply_variant(o);
        double ew = 0.0, ei = 0.0;
        for (const auto& p : lvst::synth::testing::pooled_plane_seams(ex, o, outputs)) {
            if (p.exemplar <= 0.0) continue;
            const double rw = p.wrap / p.interior, ri = p.interior / p.exemplar;
            ++planes;
            sum_wrap += rw;
            sum_interior += ri;
            ew = std::max(ew, rw);
            ei = std::max(ei, ri);
            const std::string name(channel_name(p.channel));
            if (rw > 1.25) ++over_wrap, std::printf("  exemplar %u layer %d %s: wrap / interior %.3f\n", es, p.layer, name.c_str(), rw);
            if (ri > 1.5) ++over_interior, std::printf("  exemplar %u layer %d %s: interior / exemplar %.3f\n", es, p.layer, name.c_str(), ri);
        }
        std::printf("exemplar %u: worst wrap / interior %.3f, worst interior / exemplar %.3f\n", es, ew, ei);
        worst_wrap = std::max(worst_wrap, ew);
        worst_interior = std::max(worst_interior, ei);
    }
    std::printf("%d planes: wrap / interior mean %.3f worst %.3f (%d over 1.25); interior / exemplar mean %.3f worst %.3f (%d over 1.5)\n",
                planes, sum_wrap / planes, worst_wrap, over_wrap, sum_interior / planes, worst_interior, over_interior);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    int threads = 2, size = 256;
    std::uint64_t seed = 1;
    bool brute = true, lafortune = false;
    std::vector<int> sizes{512, 2048};
    std::string fig, exemplar;
    bool survey = false;
    int outputs = 8;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--threads") threads = std::atoi(next().c_str());
        else if (a == "--no-brute") brute = false;
        else if (a == "--lafortune") lafortune = true;
        else if (a == "--seam-survey") survey = true;
        else if (a == "--a-kd") g_a_kd = true;
        else if (a == "--outputs") outputs = std::max(1, std::atoi(next().c_str()));
        else if (a == "--figure") fig = next();
        else if (a == "--exemplar") exemplar = next();
        else if (a == "--size") size = std::atoi(next().c_str());
        else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
        else if (a == "--sizes") {
            sizes.clear();
            std::string s = next();
            for (std::size_t p = 0; p < s.size();) {
                const std::size_t c = s.find(',', p);
                sizes.push_back(std::atoi(s.substr(p, c - p).c_str()));
                p = c == std::string::npos ? s.size() : c + 1;
            }
        } else {
            std::fprintf(stderr, "unknown argument %s\n", a.c_str());
            return 2;
        }
    }
    try {
        if (survey) return seam_survey(outputs, seed, threads);
        if (!fig.empty()) {
            if (exemplar.empty()) {
                std::fprintf(stderr, "--figure needs --exemplar M.lvst\n");
                return 2;
            }
            return figure(fig, exemplar, size, seed, threads);
        }
        return bench(threads, sizes, brute, lafortune);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lvst_bench_synth: %s\n", e.what());
        return 1;
    }
}
