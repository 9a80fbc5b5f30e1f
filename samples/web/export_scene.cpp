// Writes what samples/web/index.html loads to draw an .lvst material in WebGL2, all of it made
// by the runtime so that the page re-implements none of it:
//
//   lvst_sample_web_export M.lvst|material.gltf|material.glb -o DIR
//       [--mesh plane|sphere|cylinder|torus] [--tiles U,V] [--no-shadows] [--no-lod]
//
// From the material.gltf or material.glb of `lvst export --format gltf|glb`, the page draws the
// asset's KTX2 arrays as stored (LVST_PLANES): the export copies the asset (material.gltf, its
// KTX2 files and baseline.png; or the one .glb) into DIR unchanged instead of writing
// layers.bin, and the page reads the planes, their formats, offsets and scales from the glTF's
// LVST_layered_material extension (a .glb's from its JSON chunk, the files from its buffer
// views).
//
//   DIR/parallax.vert, parallax.frag  the library's parallax entry point assembled for GLSL ES
//                                     3.00 (GlslDialect::Essl300) with the material's switches
//   DIR/layers.bin                    the lvst_layers texels, RGBA float32, every mip level in
//                                     turn (layer_lod_levels, as the GL renderer uploads them)
//   DIR/vertices.bin, indices.bin     the mesh (lvst::gl::Vertex, uint32 indices)
//   DIR/object.bin, material.bin      the LvstObject and LvstMaterial blocks' std140 bytes
//   DIR/scene.json                    sizes and offsets of the above, the View block's member
//                                     offsets, the mesh's bounding sphere, sampler state
//
// The page fills only the LvstView block (camera and light change with the controls), at the
// offsets scene.json gives. Exit status: 0 written, 1 error.
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/gtc/matrix_inverse.hpp>
#include <nlohmann/json.hpp>

#include <lvst/asset/material_gltf_reader.hpp>
#include <lvst/io/material_folder.hpp>
#include <lvst/io/output_policy.hpp>
#include <lvst/io/temporary_names.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/gl/layer_mips.hpp>
#include <lvst/runtime/gl/mesh.hpp>
#include <lvst/runtime/gl/shader_library.hpp>
#include <lvst/runtime/gl/texture_layout.hpp>
#include <lvst/runtime/gl/uniform_blocks.hpp>
#include <lvst/runtime/material.hpp>

namespace fs = std::filesystem;
using namespace lvst;
using namespace lvst::gl;

namespace {

struct Args {
    fs::path material, output;
    std::string mesh = "plane";
    glm::vec2 tiles{0.f, 0.f};
    bool shadows = true, lod = true;
};

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string s = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(s + ": missing value");
            return argv[++i];
        };
        if (s == "-o" || s == "--output") {
            a.output = next();
        } else if (s == "--mesh") {
            a.mesh = next();
        } else if (s == "--tiles") {
            const std::string v = next();
            const std::size_t comma = v.find(',');
            if (comma == std::string::npos) throw std::invalid_argument("--tiles: expected U,V");
            a.tiles = {std::stof(v.substr(0, comma)), std::stof(v.substr(comma + 1))};
            if (!(a.tiles.x > 0.f && a.tiles.y > 0.f))
                throw std::invalid_argument("--tiles: expected two positive counts U,V");
        } else if (s == "--no-shadows") {
            a.shadows = false;
        } else if (s == "--no-lod") {
            a.lod = false;
        } else if (!s.empty() && s[0] != '-' && a.material.empty()) {
            a.material = s;
        } else {
            throw std::invalid_argument("unknown argument '" + s + "'");
        }
    }
    if (a.material.empty() || a.output.empty())
        throw std::invalid_argument("usage: lvst_sample_web_export M.lvst -o DIR [options]");
    return a;
}

void write_file(const fs::path& file, const void* data, std::size_t bytes) {
    std::ofstream out(file, std::ios::binary);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
    // The file's own name: the folder it is in is the export's hidden temporary.
    if (!out)
        throw std::runtime_error("cannot write " + file.filename().string() + ": " +
                                 std::strerror(errno));
}

void write_text(const fs::path& file, const std::string& text) {
    write_file(file, text.data(), text.size());
}

// The glTF asset of `lvst export --format gltf|glb`, by its name as the export writes it (the
// reader then tells the two apart by the GLB magic).
bool is_gltf(const fs::path& p) { return p.extension() == ".gltf" || p.extension() == ".glb"; }

// The scene's files, into the new folder `dir`. With `asset` (the material was read from that
// .gltf or .glb) the asset's own files go into it in place of layers.bin.
void write_scene(const Args& a, const Material& material, const MeshData& mesh, const fs::path& dir,
                 const asset::GltfMaterialInfo* asset) {
    std::error_code ec;
    fs::create_directory(dir, ec);
    if (ec)
        throw std::runtime_error("cannot write into " + dir.parent_path().string() + ": " +
                                 ec.message());

    // The Object and Material blocks, filled as lvst::gl::Renderer fills them (renderer.cpp).
    const float texels = std::sqrt(float(material.width) * float(material.height));
    LvstObjectBlock object;
    object.model = glm::mat4(1.f);
    object.normal_matrix = glm::inverseTranspose(object.model);
    object.params = {object_units_per_tile(mesh) / texels, 0.f, 0.25f, 0.55f};
    const TexelRect extent = texture_extent(material);
    // Level of detail with the mip levels alone, as the GL renderer by default: no collapsed
    // layer (the page fills the planes' offsets and scales from the extension).
    const LvstMaterialBlock mat =
        material_block(material, extent, 85.f, mesh_surface_height(material), 0.f, 0.f);
    const std::size_t material_bytes = LvstMaterialBlock::upload_size(material.layer_count());
    write_file(dir / "object.bin", &object, sizeof object);
    write_file(dir / "material.bin", &mat, material_bytes);

    // The layer texels and mip levels (material_textures.cpp), or the asset as it is.
    std::vector<LayerSliceLevel> levels;
    if (asset) {
        const fs::path from = fs::absolute(a.material).parent_path();
        std::vector<std::string> files{a.material.filename().string(), "baseline.png"};
        // A .glb holds its KTX2 files and baseline in its buffer views: it is the one file.
        for (const asset::GltfKindInfo& k : asset->kinds)
            if (!k.uri.empty()) files.push_back(k.uri);
        for (const std::string& f : files) {
            if (f == "baseline.png" && !fs::exists(from / f)) continue;  // only viewers read it
            fs::copy_file(from / f, dir / f, ec);
            if (ec) throw std::runtime_error("cannot copy " + f + ": " + ec.message());
        }
    } else if (a.lod) {
        levels = layer_lod_levels(material, false);
    } else {
        levels.push_back({extent.width, extent.height, pack_layer_slices(material)});
    }
    nlohmann::json jl = nlohmann::json::array();
    if (!asset) {
        std::ofstream out(dir / "layers.bin", std::ios::binary);
        std::size_t offset = 0;
        for (const LayerSliceLevel& l : levels) {
            const std::size_t bytes = l.rgba.size() * sizeof(float);
            out.write(reinterpret_cast<const char*>(l.rgba.data()),
                      static_cast<std::streamsize>(bytes));
            jl.push_back({{"width", l.width},
                          {"height", l.height},
                          {"slices", l.slice_count()},
                          {"offset", offset},
                          {"bytes", bytes}});
            offset += bytes;
        }
        if (!out) throw std::runtime_error("cannot write layers.bin");
    }

    write_file(dir / "vertices.bin", mesh.vertices.data(), mesh.vertices.size() * sizeof(Vertex));
    write_file(dir / "indices.bin", mesh.indices.data(),
               mesh.indices.size() * sizeof(std::uint32_t));

    ShaderFeatures features = ShaderFeatures::of(material);
    features.shadows = a.shadows;
    features.level_of_detail = a.lod;
    features.planes = asset != nullptr;
    const ShaderStageFiles files = shader_entry_files(ShaderEntry::Parallax);
    write_text(dir / "parallax.vert",
               assemble_shader(files.vertex, GlslDialect::Essl300, features));
    write_text(dir / "parallax.frag",
               assemble_shader(files.fragment, GlslDialect::Essl300, features));

    const glm::vec4 bounds = bounding_sphere(mesh);
    const Bindings bind;
    nlohmann::json scene = {
        {"mesh", a.mesh},
        {"bounds", {bounds.x, bounds.y, bounds.z, bounds.w}},
        {"vertex",
         {{"stride", sizeof(Vertex)},
          {"count", mesh.vertices.size()},
          {"position", offsetof(Vertex, position)},
          {"normal", offsetof(Vertex, normal)},
          {"tangent", offsetof(Vertex, tangent)},
          {"uv", offsetof(Vertex, uv)}}},
        {"index_count", mesh.indices.size()},
        {"layers", {{"levels", jl}, {"repeat", material.tileable}, {"mipmapped", a.lod}}},
        {"blocks",
         {{"LvstView",
           {{"binding", bind.view_block},
            {"size", sizeof(LvstViewBlock)},
            {"view_proj", offsetof(LvstViewBlock, view_proj)},
            {"camera", offsetof(LvstViewBlock, camera)},
            {"light_dir", offsetof(LvstViewBlock, light_dir)},
            {"light_radiance", offsetof(LvstViewBlock, light_radiance)},
            {"ambient", offsetof(LvstViewBlock, ambient)}}},
          {"LvstObject", {{"binding", bind.object_block}, {"file", "object.bin"}}},
          {"LvstMaterial",
           {{"binding", bind.material_block},
            {"file", "material.bin"},
            {"plane_offset", offsetof(LvstMaterialBlock, plane_offset)},
            {"plane_scale", offsetof(LvstMaterialBlock, plane_scale)}}}}},
        {"samplers", {{"lvst_layers", bind.layers_unit}}},
        {"shaders", {{"vertex", "parallax.vert"}, {"fragment", "parallax.frag"}}},
    };
    if (asset) {
        // The asset's planes, named as the extension names its kinds, at units planes_unit + k
        // in the order of lvst_plane_offset (PlaneArray::Kind).
        static const char* const kinds[] = {"colour",   "attenuation", "normal",
                                            "radiance", "specular",    "lobe"};
        nlohmann::json units = nlohmann::json::object();
        nlohmann::json samplers = nlohmann::json::object();
        for (int k = 0; k < (material.brdf == BrdfModel::Lafortune ? 6 : 4); ++k) {
            units[kinds[k]] = k;
            samplers[std::string("lvst_plane_") + kinds[k]] = bind.planes_unit + k;
        }
        scene.erase("layers");
        scene["samplers"] = samplers;
        scene["planes"] = {{"gltf", a.material.filename().string()},
                           {"kinds", units},
                           {"repeat", material.tileable},
                           {"mipmapped", a.lod}};
    }
    // The mark by which a later export knows the folder as its own (output_policy.hpp).
    scene["written_by"] = "lvst_sample_web_export";
    write_text(dir / "scene.json", scene.dump(2) + "\n");
}

int run(const Args& a) {
    // The toolkit's output rule (lvst/io/output_policy.hpp), before any work; the scene is
    // written into a temporary sibling and renamed into place, so a failure leaves an earlier
    // scene as it was.
    io::check_output(a.output, io::OutputKind::WebScene, {{a.material, "material"}});
    // A .gltf or .glb: the asset's planes as stored (its reader checks every file it names).
    asset::GltfMaterialInfo info;
    const bool from_asset = is_gltf(a.material);
    const Material material =
        from_asset ? asset::load_material_gltf(a.material, &info) : read_material(a.material);
    if (material.layer_count() > kMaxShaderLayers)
        throw std::invalid_argument("the GLSL library draws at most 16 layers");
    const auto mesh_or = make_primitive_mesh(a.mesh, a.tiles);
    if (!mesh_or) throw std::invalid_argument("--mesh: expected plane, sphere, cylinder or torus");
    const MeshData& mesh = *mesh_or;
    io::remove_stale_temporaries(a.output);
    const fs::path temp = io::sibling_temp(fs::absolute(a.output), "scene");
    try {
        write_scene(a, material, mesh, temp, from_asset ? &info : nullptr);
    } catch (...) {
        std::error_code ec;
        fs::remove_all(temp, ec);
        throw;
    }
    io::replace_folder_with(temp, fs::absolute(a.output), a.output);
    std::printf("web export: %s on the %s mesh -> %s\n", a.material.string().c_str(),
                a.mesh.c_str(), a.output.string().c_str());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        return run(parse(argc, argv));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "lvst_sample_web_export: %s\n", e.what());
        return 1;
    }
}
