// `lvst export M.lvst -o DIR --format png8|png16|exr-half [--data SET] [--samples N]`: the
// material with its planes in a format engines load as ordinary textures (docs/format.md, Plane
// encodings), and what that format costs: the largest parameter error per channel, the renders
// of the export against those of the material, and, on the material's own data set (the fit's
// source, or --data), the PSNR of both against the measured images. KTX2, glTF and GLB
// (--format ktx2|gltf|glb, --mesh, --tiles): cmd_export_ktx2.cpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/btf/opened_data_set.hpp>
#include <lvst/btf/sample_source.hpp>
#include <lvst/btf/ubo2014.hpp>
#include <lvst/fit/evaluation.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/packed_file.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/io/text_format.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/evaluate.hpp>

#include "commands.hpp"
#include "export_ktx2.hpp"
#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace {

using lvst::io::format_text;

struct ExportArgs {
    std::string input;
    std::string output;
    std::string format;
    std::string data;
    std::string compress = "auto";
    std::optional<double> kind_psnr;  // --kind-psnr DB
    std::string mesh = "plane";
    std::string tiles;
    int samples = 256;
};

// The largest |difference| of each channel over every texel of every layer.
std::vector<double> max_channel_error(const lvst::Material& a, const lvst::Material& b) {
    std::vector<double> worst(static_cast<std::size_t>(a.channels()), 0.0);
    for (std::size_t l = 0; l < a.layers.size(); ++l)
        for (int c = 0; c < a.channels(); ++c) {
            const auto pa = a.layers[l].plane(static_cast<lvst::Channel>(c));
            const auto pb = b.layers[l].plane(static_cast<lvst::Channel>(c));
            for (std::size_t t = 0; t < pa.size() && t < pb.size(); ++t)
                worst[static_cast<std::size_t>(c)] =
                    std::max(worst[static_cast<std::size_t>(c)], double(std::abs(pa[t] - pb[t])));
        }
    return worst;
}

// PSNR (8-bit sRGB) of the export's renders against the material's for the given directions.
double render_psnr(const lvst::Material& original, const lvst::Material& exported,
                   const std::vector<lvst::DirectionPair>& dirs, int threads) {
    const lvst::EvalOptions eo;
    const auto parallel = lvst::parallel_over(threads);
    double sum = 0;
    std::size_t count = 0;
    for (const lvst::DirectionPair& d : dirs) {
        const lvst::RgbImage a = lvst::render_rectified(original, d, eo, parallel);
        const lvst::RgbImage b = lvst::render_rectified(exported, d, eo, parallel);
        for (std::size_t i = 0; i < a.rgb.size(); ++i) {
            const double e =
                double(lvst::linear_to_srgb8(a.rgb[i])) - double(lvst::linear_to_srgb8(b.rgb[i]));
            sum += e * e;
        }
        count += a.rgb.size();
    }
    if (sum == 0 || count == 0) return std::numeric_limits<double>::infinity();
    return 10.0 * std::log10(255.0 * 255.0 / (sum / double(count)));
}

std::uintmax_t folder_bytes(const fs::path& folder) {
    std::uintmax_t total = 0;
    for (const auto& e : fs::directory_iterator(folder))
        if (e.is_regular_file()) total += e.file_size();
    return total;
}

std::string psnr_text(double p) {
    return std::isinf(p) ? std::string("identical") : format_text("%.2f dB", p);
}

void run_export(const ExportArgs& a) {
    using namespace lvst;
    const bool gltf = a.format == "gltf", glb = a.format == "glb",
               ktx2 = gltf || glb || a.format == "ktx2";
    const auto encoding = plane_encoding_from_name(ktx2 ? "exr-half" : a.format);
    if (!encoding)
        throw InputError("--format '" + a.format +
                         "': expected png8, png16, exr-half, ktx2, gltf or glb");
    if (!ktx2 && (a.compress != "auto" || a.kind_psnr))
        throw InputError(std::string(a.kind_psnr ? "--kind-psnr" : "--compress") +
                         ": only --format ktx2, gltf and glb compress planes");
    if (!gltf && !glb && (a.mesh != "plane" || !a.tiles.empty()))
        throw InputError("--mesh, --tiles: only --format gltf and glb have a mesh");
    const fs::path in(a.input), out(a.output);
    std::vector<io::OutputInput> inputs{{in, "material"}};
    if (fs::path(a.mesh).extension() != "") inputs.push_back({a.mesh, "mesh"});
    io::check_output(out, ktx2 ? io::OutputKind::AssetFolder : io::OutputKind::MaterialFolder,
                     inputs);
    const int threads = tool::global_options().threads;
    const bool packed = is_packed_material_file(in);
    const Material m = packed ? read_packed_material(in) : read_material(in);

    if (!ktx2) write_material(m, out, *encoding);
    tool::AssetOptions asset;
    asset.container = gltf  ? tool::AssetContainer::Gltf
                      : glb ? tool::AssetContainer::Glb
                            : tool::AssetContainer::None;
    asset.mesh = a.mesh;
    asset.tiles = a.tiles;
    asset.kind_psnr = a.kind_psnr;
    const Material exported =
        ktx2 ? tool::export_ktx2(m, in, out, a.compress, asset) : read_material(out);

    // What the format costs in the parameters themselves.
    const std::vector<double> worst = max_channel_error(m, exported);
    std::string params;
    for (int c = 0; c < m.channels(); ++c)
        params += (c ? ", " : "") + std::string(channel_name(static_cast<Channel>(c))) + " " +
                  format_text("%.2g", worst[static_cast<std::size_t>(c)]);

    // The directions to compare renders over: the data set's (an even subset), or the 81 x 81
    // UBO2003 directions when there is none.
    fs::path data = a.data;
    if (data.empty() && !m.fit.source.empty() && fs::exists(m.fit.source) &&
        (btf::is_ubo2014_file(m.fit.source) || fs::is_directory(m.fit.source)))
        data = m.fit.source;
    std::unique_ptr<btf::OpenedDataSet> opened;
    if (!data.empty()) {
        auto progress = tool::make_progress();
        opened = btf::open_data_set(data, threads, progress.get(), [&](int width, int height) {
            if (width != m.width || height != m.height)
                throw InputError(data, "is " + std::to_string(width) + "x" +
                                           std::to_string(height) + ", the material " +
                                           std::to_string(m.width) + "x" + std::to_string(m.height));
        });
    }
    const btf::SampleSource empty_source;
    const btf::SampleSource& source = opened ? opened->source : empty_source;
    std::vector<DirectionPair> dirs;
    std::vector<std::size_t> probe;
    const auto wanted = static_cast<std::size_t>(std::max(1, a.samples));
    if (!data.empty()) {
        const std::size_t n = std::min(wanted, source.size());
        for (std::size_t i = 0; i < n; ++i) probe.push_back(i * source.size() / n);
        for (std::size_t k : probe) dirs.push_back(source.directions[k]);
    } else {
        const auto grid = btf::ubo2003_directions();
        const std::size_t total = grid.size() * grid.size(), n = std::min(wanted, total);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t k = i * total / n;
            const auto& l = grid[k % grid.size()];
            const auto& v = grid[k / grid.size()];
            dirs.push_back(DirectionPair::from_degrees(l.first, l.second, v.first, v.second));
        }
    }
    const double against_original = render_psnr(m, exported, dirs, threads);

    const double bytes = double(material_parameter_bytes(m, *encoding));
    const double half_bytes = double(material_parameter_bytes(m, PlaneEncoding::ExrHalf));
    if (!ktx2)  // the KTX2 export printed its own bytes
        std::printf(
            "export: %s -> %s, %s, %.1f KiB of planes uncompressed (%.2fx the half floats), "
            "%.1f KiB on disk\n",
            in.string().c_str(), out.string().c_str(),
            std::string(plane_encoding_name(*encoding)).c_str(), bytes / 1024.0, bytes / half_bytes,
            double(folder_bytes(out)) / 1024.0);
    std::printf("  largest parameter error: %s\n", params.c_str());
    std::printf("  renders against the material's: %s PSNR (8-bit sRGB) over %zu directions%s\n",
                psnr_text(against_original).c_str(), dirs.size(),
                data.empty() ? " (UBO2003 grid; no data set: --data SET compares with one)" : "");
    if (!data.empty()) {
        const fit::EvaluationReport before = fit::evaluate_material(m, source, probe, {}, threads);
        const fit::EvaluationReport after =
            fit::evaluate_material(exported, source, probe, {}, threads);
        const double p0 = before.overall.psnr_srgb(), p1 = after.overall.psnr_srgb();
        std::printf("  on %zu samples of %s: PSNR %.2f dB, the material %.2f dB (%+.3f dB)\n",
                    probe.size(), data.string().c_str(), p1, p0, p1 - p0);
    }
    std::fflush(stdout);
}

}  // namespace

LVST_COMMAND(56, [](CLI::App& app) {
    auto* sub = app.add_subcommand(
        "export", "write a material with its planes as 8- or 16-bit PNGs, half EXRs, KTX2 arrays "
                  "or a glTF asset for engines, and print what the format costs");
    auto a = std::make_shared<ExportArgs>();
    sub->add_option("material", a->input, "the .lvst material folder (or a packed file)")
        ->required();
    sub->add_option("-o,--output", a->output, "the folder to write (a material folder, or the KTX2/glTF asset's)")
        ->required();
    sub->add_option("--format", a->format,
                    "png8 | png16 | exr-half | ktx2 | gltf (material.gltf beside the arrays) | "
                    "glb (material.glb, all in one file)")
        ->required();
    sub->add_option("--compress", a->compress,
                    "ktx2, gltf, glb: auto | none | unorm8 | bc | astc4x4 | astc6x6 | astc8x8 | "
                    "auto-hdr | astc4x4hdr | astc6x6hdr | astc8x8hdr")
        ->capture_default_str();
    sub->add_option("--kind-psnr", a->kind_psnr,
                    "auto, auto-hdr: the PSNR (dB, 8-bit sRGB) the renders must keep with each "
                    "kind alone compressed (default 40; higher keeps more bytes)")
        ->check(lvst::tool::real_in(20.0, 80.0, "dB"));
    sub->add_option("--mesh", a->mesh,
                    "gltf, glb: the asset's mesh, plane | sphere | cylinder | torus | FILE.obj "
                    "(the plane keeps the window's aspect)")
        ->capture_default_str();
    sub->add_option("--tiles", a->tiles,
                    "gltf, glb: texture repeats U,V over the mesh (default: per mesh; the "
                    "plane 1,1)");
    sub->add_option("--data", a->data,
                    "data set to measure the error on (default: the fit's source, if present)");
    sub->add_option("--samples", a->samples, "samples (or directions) compared")
        ->capture_default_str()
        ->check(lvst::tool::integer_in(1, 1 << 20, "samples"));
    sub->callback([a] { run_export(*a); });
});
