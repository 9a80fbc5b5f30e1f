// `lvst export M.lvst --format ktx2|gltf [--compress auto|none|unorm8|bc|astc4x4|astc6x6|astc8x8]
// -o DIR`: the material as KTX2 texture arrays in GPU formats (docs/format.md, KTX2 containers),
// and what each format costs: bytes, and the RMSE and largest error of every format measured
// against the material's planes. cmd_export.cpp then compares the renders and the data set's
// PSNR of what the files decode to, as for the other formats.
#include "export_ktx2.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <lvst/io/temporary_names.hpp>
#include <lvst/runtime/error.hpp>

#if LVST_HAVE_ASSET
#include <lvst/asset/material_gltf.hpp>
#include <lvst/asset/material_ktx2.hpp>
#include <lvst/io/image_file.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>
#endif

namespace fs = std::filesystem;

namespace lvst::tool {

#if LVST_HAVE_ASSET

namespace {

constexpr const char* kCompressions = "auto, none, unorm8, bc, astc4x4, astc6x6 or astc8x8";

double kib(std::size_t bytes) { return double(bytes) / 1024.0; }

// Writes `bytes` to `path` inside the export's temporary folder; a failure names the output
// folder as the user gave it (`shown`), not the hidden temporary, with the system's reason.
void write_file(const fs::path& path, const std::vector<std::uint8_t>& bytes,
                const fs::path& shown) {
    errno = 0;
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    f.close();
    if (!f)
        throw InputError(shown, "cannot write " + path.filename().string() + ": " +
                                    (errno ? std::strerror(errno) : "write error"));
}

}  // namespace

Material export_ktx2(const Material& m, const fs::path& in, const fs::path& out,
                     const std::string& compress, bool gltf) {
    using namespace lvst::asset;
    const auto compression = compression_from_name(compress);
    if (!compression) throw InputError("--compress '" + compress + "': expected " + kCompressions);
    // The caller checked `out` against the output rule (io::check_output, AssetFolder).
    std::error_code ec;
    validate(m, in.string());
    const MaterialKtx2 result = export_material_ktx2(m, *compression);

    const fs::path temp = io::sibling_temp(fs::absolute(out), "ktx2");
    try {
        fs::create_directory(temp, ec);
        if (ec) throw InputError(out, "cannot be written: " + ec.message());
        for (std::size_t i = 0; i < result.files.size(); ++i)
            write_file(temp / result.names[i], result.files[i], out);
        if (gltf) {
            write_image(temp / "baseline.png", gl::baseline_color(m));
            const std::string json = material_gltf(m, result, "baseline.png");
            write_file(temp / "material.gltf", std::vector<std::uint8_t>(json.begin(), json.end()),
                       out);
        }
    } catch (...) {
        fs::remove_all(temp, ec);
        throw;
    }
    io::replace_folder_with(temp, fs::absolute(out), out);

    std::size_t gpu = 0, disk = 0;
    for (const KindExport& k : result.kinds) gpu += k.level_bytes, disk += k.file_bytes;
    if (gltf)
        std::printf(
            "export: %s -> %s, glTF 2.0: material.gltf (a plane, the %s extension, "
            "baseline.png as the fallback base colour) and the KTX2 arrays:\n",
            in.string().c_str(), out.string().c_str(), std::string(kGltfExtension).c_str());
    std::printf(
        "export: %s -> %s, ktx2 (--compress %s), %zu arrays of %d layers, %dx%d, %d "
        "levels: %.1f KiB on GPU (%.3fx the runtime's RGBA16F layers, %.1f KiB), %.1f KiB "
        "on disk\n",
        in.string().c_str(), out.string().c_str(),
        std::string(compression_name(*compression)).c_str(), result.kinds.size(), result.layers,
        result.width, result.height, result.levels, kib(gpu),
        double(gpu) / double(result.runtime_half_bytes), kib(result.runtime_half_bytes), kib(disk));
    for (const KindExport& k : result.kinds) {
        const PlaneKindInfo& info = plane_kind_info(k.kind);
        std::printf(
            "  %-12s %-8s %5.2f bits/texel %9.1f KiB (%.3fx its half floats)  rmse %.3g  "
            "max %.3g  (tolerance: rmse %.3g)\n",
            (std::string(info.name) + ":").c_str(), std::string(format_info(k.format).name).c_str(),
            bits_per_texel(k.format), kib(k.level_bytes),
            double(k.level_bytes) / double(k.half_level_bytes), k.chosen.rmse, k.chosen.max_error,
            k.tolerance);
        if (k.measured.size() > 1) {
            std::string tried;
            for (const FormatMeasurement& f : k.measured) {
                char buf[160];
                std::snprintf(
                    buf, sizeof buf, "%s%s %.2f bits rmse %.3g max %.3g%s",
                    tried.empty() ? "" : "; ", std::string(format_info(f.format).name).c_str(),
                    bits_per_texel(f.format), f.rmse, f.max_error, f.within ? "" : " (over)");
                tried += buf;
            }
            std::printf("      measured: %s\n", tried.c_str());
        }
    }
    std::fflush(stdout);
    return decoded_material(m, result);
}

#else

Material export_ktx2(const Material&, const fs::path&, const fs::path&, const std::string&, bool) {
    throw InputError("--format ktx2: this lvst was built without lvst::asset (LVST_BUILD_GL=OFF)");
}

#endif

}  // namespace lvst::tool
