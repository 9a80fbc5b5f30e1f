// `lvst export M.lvst --format ktx2|gltf|glb [--compress auto|none|unorm8|bc|astc4x4|astc6x6|
// astc8x8|auto-hdr|astc4x4hdr|astc6x6hdr|astc8x8hdr] [--mesh plane|sphere|cylinder|torus|FILE.obj]
// [--tiles U,V] -o DIR`: the material as KTX2 texture arrays in GPU formats (docs/format.md, KTX2
// containers), alone or in a glTF 2.0 asset on a mesh (glTF 2.0 asset), and what each format costs:
// bytes, and the RMSE and largest error of every format measured against the material's planes.
// cmd_export.cpp then compares the renders and the data set's PSNR of what the files decode to, as
// for the other formats.
#include "export_ktx2.hpp"

#include <cerrno>
#include <cmath>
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
#if LVST_HAVE_ASSET && LVST_HAVE_GL
#include <glm/geometric.hpp>

#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#endif

#include "tool_common.hpp"

namespace fs = std::filesystem;

namespace lvst::tool {

#if LVST_HAVE_ASSET

namespace {

constexpr const char* kCompressions =
    "auto, none, unorm8, bc, astc4x4, astc6x6, astc8x8, auto-hdr, astc4x4hdr, astc6x6hdr or "
    "astc8x8hdr";

double kib(std::size_t bytes) { return double(bytes) / 1024.0; }

// A kind's render PSNR against the material's (FormatMeasurement::render_psnr).
std::string render_text(double psnr) {
    if (std::isinf(psnr)) return "identical";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f dB", psnr);
    return buf;
}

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

std::vector<std::uint8_t> read_file(const fs::path& path, const fs::path& shown) {
    std::vector<std::uint8_t> bytes;
    std::FILE* f = std::fopen(path.string().c_str(), "rb");
    if (!f) throw InputError(shown, "cannot read back " + path.filename().string());
    std::uint8_t buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
    std::fclose(f);
    return bytes;
}

#if LVST_HAVE_GL
// The renderer's mesh in glTF's conventions (material_gltf.hpp, GltfMesh): the same uv (both
// put v = 0 at the material's row 0, the image's top), the tangent's handedness negated (the
// renderer's w * cross(N, T) is dP/dv, down the texture; glTF's bitangent points up it), normal
// and tangent renormalised in double (the validator checks unit length).
asset::GltfMesh to_gltf(const gl::MeshData& mesh, const std::string& name) {
    asset::GltfMesh g;
    g.name = name;
    for (const gl::Vertex& v : mesh.vertices) {
        const glm::dvec3 n = glm::normalize(glm::dvec3(v.normal));
        const glm::dvec3 t = glm::normalize(glm::dvec3(v.tangent));
        g.positions.insert(g.positions.end(), {v.position.x, v.position.y, v.position.z});
        g.normals.insert(g.normals.end(), {float(n.x), float(n.y), float(n.z)});
        g.tangents.insert(g.tangents.end(),
                          {float(t.x), float(t.y), float(t.z), v.tangent.w < 0.f ? 1.f : -1.f});
        g.uvs.insert(g.uvs.end(), {v.uv.x, v.uv.y});
    }
    g.indices = mesh.indices;
    return g;
}
#endif

// The asset's mesh as `options` names it; checked before the export's long work.
asset::GltfMesh asset_mesh(const Material& m, const AssetOptions& options) {
    glm::vec2 tiles{0.f, 0.f};
    if (!options.tiles.empty()) {
        tiles = parse_pair(options.tiles, "--tiles");
        if (!(tiles.x > 0.f && tiles.y > 0.f))
            throw InputError("--tiles '" + options.tiles + "': both counts must be positive");
    }
    // The plane keeps the window's aspect (square texels), unlike the renderer's square plane.
    if (options.mesh == "plane")
        return tiles.x > 0.f ? asset::gltf_plane(m, tiles.x, tiles.y) : asset::gltf_plane(m);
#if LVST_HAVE_GL
    const std::string name = "lvst " + fs::path(options.mesh).filename().string();
    return to_gltf(gl::make_named_mesh(options.mesh, tiles), name);
#else
    throw InputError("--mesh " + options.mesh +
                     ": this lvst was built without the GL libraries (only the plane)");
#endif
}

}  // namespace

Material export_ktx2(const Material& m, const fs::path& in, const fs::path& out,
                     const std::string& compress, const AssetOptions& options) {
    using namespace lvst::asset;
    const auto compression = compression_from_name(compress);
    if (!compression) throw InputError("--compress '" + compress + "': expected " + kCompressions);
    const bool gltf = options.container == AssetContainer::Gltf,
               glb = options.container == AssetContainer::Glb;
    if (!gltf && !glb && (options.mesh != "plane" || !options.tiles.empty()))
        throw InputError("--mesh, --tiles: only --format gltf and glb have a mesh");
    const GltfMesh mesh = gltf || glb ? asset_mesh(m, options) : GltfMesh{};
    // The caller checked `out` against the output rule (io::check_output, AssetFolder).
    std::error_code ec;
    validate(m, in.string());
    if (options.kind_psnr && *compression != Compression::Auto &&
        *compression != Compression::AutoHdr)
        throw InputError("--kind-psnr: only --compress auto and auto-hdr choose by the renders");
    const MaterialKtx2 result =
        export_material_ktx2(m, *compression, options.kind_psnr.value_or(kKindRenderPsnr));

    const fs::path temp = io::sibling_temp(fs::absolute(out), "ktx2");
    try {
        fs::create_directory(temp, ec);
        if (ec) throw InputError(out, "cannot be written: " + ec.message());
        if (!glb)
            for (std::size_t i = 0; i < result.files.size(); ++i)
                write_file(temp / result.names[i], result.files[i], out);
        if (gltf || glb) write_image(temp / "baseline.png", gl::baseline_color(m));
        if (gltf) {
            const std::string json = material_gltf(m, result, "baseline.png", mesh);
            write_file(temp / "material.gltf", std::vector<std::uint8_t>(json.begin(), json.end()),
                       out);
        }
        if (glb) {
            // The PNG goes into the .glb: encoded by write_image(), read back, not kept.
            const std::vector<std::uint8_t> png = read_file(temp / "baseline.png", out);
            fs::remove(temp / "baseline.png", ec);
            write_file(temp / "material.glb", material_glb(m, result, png, mesh), out);
        }
    } catch (...) {
        fs::remove_all(temp, ec);
        throw;
    }
    io::replace_folder_with(temp, fs::absolute(out), out);

    std::size_t gpu = 0, disk = 0;
    for (const KindExport& k : result.kinds) gpu += k.level_bytes, disk += k.file_bytes;
    const std::size_t triangles = mesh.indices.size() / 3, vertices = mesh.positions.size() / 3;
    if (gltf)
        std::printf(
            "export: %s -> %s, glTF 2.0: material.gltf (%s, %zu triangles, the %s extension, "
            "baseline.png as the fallback base colour) and the KTX2 arrays:\n",
            in.string().c_str(), out.string().c_str(), mesh.name.c_str(), triangles,
            std::string(kGltfExtension).c_str());
    if (glb)
        std::printf(
            "export: %s -> %s, binary glTF 2.0: material.glb (%s, %zu triangles, %zu vertices, "
            "the %s extension, the fallback PNG and the KTX2 arrays in its binary chunk), "
            "%.1f KiB:\n",
            in.string().c_str(), out.string().c_str(), mesh.name.c_str(), triangles, vertices,
            std::string(kGltfExtension).c_str(),
            kib(std::size_t(fs::file_size(out / "material.glb", ec))));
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
            "max %.3g  renders %s\n",
            (std::string(info.name) + ":").c_str(), std::string(format_info(k.format).name).c_str(),
            bits_per_texel(k.format), kib(k.level_bytes),
            double(k.level_bytes) / double(k.half_level_bytes), k.chosen.rmse, k.chosen.max_error,
            render_text(k.chosen.render_psnr).c_str());
        if (k.measured.size() > 1) {
            std::string tried;
            for (const FormatMeasurement& f : k.measured) {
                char buf[160];
                std::snprintf(buf, sizeof buf, "%s%s %.2f bits rmse %.3g max %.3g renders %s%s",
                              tried.empty() ? "" : "; ",
                              std::string(format_info(f.format).name).c_str(),
                              bits_per_texel(f.format), f.rmse, f.max_error,
                              render_text(f.render_psnr).c_str(), f.within ? "" : " (under)");
                tried += buf;
            }
            std::printf("      measured: %s\n", tried.c_str());
        }
    }
    std::fflush(stdout);
    return decoded_material(m, result);
}

#else

Material export_ktx2(const Material&, const fs::path&, const fs::path&, const std::string&,
                     const AssetOptions&) {
    throw InputError("--format ktx2: this lvst was built without lvst::asset (LVST_BUILD_GL=OFF)");
}

#endif

}  // namespace lvst::tool
