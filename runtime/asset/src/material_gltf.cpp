#include <lvst/asset/material_gltf.hpp>

#include <algorithm>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <tiny_gltf.h>

#include <lvst/runtime/gl/texture_layout.hpp>

namespace lvst::asset {

namespace {

using tinygltf::Value;

Value number(double v) { return Value(v); }

Value array_of(const std::vector<double>& v) {
    Value::Array a;
    for (const double x : v) a.emplace_back(x);
    return Value(std::move(a));
}

// A kind's offsets or scales: one number when its components share it, else one per component
// (the Lafortune kinds), as the KTX2 files' LVSTmaterial entries write them.
Value component_values(const ComponentValues& v, int components) {
    if (std::all_of(v.begin(), v.begin() + components, [&](float x) { return x == v[0]; }))
        return number(v[0]);
    std::vector<double> d;
    for (int c = 0; c < components; ++c) d.push_back(double(v[std::size_t(c)]));
    return array_of(d);
}

// Pads buffer 0 to a multiple of `alignment` and appends `bytes` to it as a buffer view;
// gives the view's index.
int add_view(tinygltf::Model& model, const void* data, std::size_t bytes, int target,
             std::size_t alignment) {
    tinygltf::Buffer& buffer = model.buffers.front();
    while (buffer.data.size() % alignment) buffer.data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.data.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buffer.data.insert(buffer.data.end(), p, p + bytes);
    model.bufferViews.push_back(view);
    return int(model.bufferViews.size()) - 1;
}

// Appends `count` elements of `bytes` each to buffer 0 as a buffer view and an accessor
// (4-byte aligned: glTF requires accessor offsets aligned to their component size).
int add_accessor(tinygltf::Model& model, const void* data, std::size_t bytes, int count, int type,
                 int component, int target, std::vector<double> min = {},
                 std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = add_view(model, data, bytes, target, 4);
    a.componentType = component;
    a.type = type;
    a.count = std::size_t(count);
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model.accessors.push_back(a);
    return int(model.accessors.size()) - 1;
}

// Throws when the arrays of `mesh` disagree with each other (docs in material_gltf.hpp).
void check_mesh(const GltfMesh& mesh) {
    const std::size_t n = mesh.positions.size() / 3;
    const bool sizes = n >= 3 && mesh.positions.size() == 3 * n && mesh.normals.size() == 3 * n &&
                       mesh.tangents.size() == 4 * n && mesh.uvs.size() == 2 * n &&
                       !mesh.indices.empty() && mesh.indices.size() % 3 == 0 &&
                       n <= std::size_t(std::numeric_limits<std::uint32_t>::max());
    if (!sizes) throw std::invalid_argument("material_gltf: mesh arrays of inconsistent sizes");
    for (const std::uint32_t i : mesh.indices)
        if (i >= n) throw std::invalid_argument("material_gltf: mesh index out of range");
}

// The mesh's primitive (material 0), its node and the scene.
void add_mesh(tinygltf::Model& model, const GltfMesh& mesh) {
    check_mesh(mesh);
    const int n = int(mesh.positions.size() / 3);
    // POSITION needs min and max (glTF 2.0, 3.7.2.1): the box of the vertices.
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()),
        hi(3, -std::numeric_limits<double>::infinity());
    for (std::size_t v = 0; v < std::size_t(n); ++v)
        for (std::size_t c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], double(mesh.positions[3 * v + c]));
            hi[c] = std::max(hi[c], double(mesh.positions[3 * v + c]));
        }
    const auto floats = [](const std::vector<float>& v) { return v.size() * sizeof(float); };
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = add_accessor(
        model, mesh.positions.data(), floats(mesh.positions), n, TINYGLTF_TYPE_VEC3,
        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER, std::move(lo), std::move(hi));
    prim.attributes["NORMAL"] =
        add_accessor(model, mesh.normals.data(), floats(mesh.normals), n, TINYGLTF_TYPE_VEC3,
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TANGENT"] =
        add_accessor(model, mesh.tangents.data(), floats(mesh.tangents), n, TINYGLTF_TYPE_VEC4,
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TEXCOORD_0"] =
        add_accessor(model, mesh.uvs.data(), floats(mesh.uvs), n, TINYGLTF_TYPE_VEC2,
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
    // 16-bit indices where they reach every vertex (half the bytes), else 32-bit; 65535 is
    // the primitive restart value, which glTF forbids in an index accessor.
    const int count = int(mesh.indices.size());
    if (n <= 65535) {
        const std::vector<std::uint16_t> narrow(mesh.indices.begin(), mesh.indices.end());
        prim.indices = add_accessor(model, narrow.data(), narrow.size() * 2, count,
                                    TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    } else {
        prim.indices = add_accessor(model, mesh.indices.data(), mesh.indices.size() * 4, count,
                                    TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                    TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    prim.material = 0;
    tinygltf::Mesh out;
    out.name = mesh.name;
    out.primitives.push_back(prim);
    model.meshes.push_back(out);
    tinygltf::Node node;
    node.mesh = 0;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    model.defaultScene = 0;
}

// The extension object; each plane names ktx.names[i] or, where `views` is given, the buffer
// view views[i].
Value extension(const Material& m, const MaterialKtx2& ktx, const std::vector<int>* views) {
    Value::Object e;
    e["version"] = Value(1);
    e["brdf"] = Value(std::string(brdf_model_name(m.brdf)));
    e["transmittance"] = Value(std::string(transmittance_name(m.transmittance)));
    e["window"] = array_of({double(m.width), double(m.height)});
    // Where the arrays' texel (0, 0) lies in window coordinates, and their size.
    const TexelRect ext = gl::texture_extent(m);
    e["extent"] = array_of({double(ext.x), double(ext.y), double(ext.width), double(ext.height)});
    e["tileable"] = Value(m.tileable);
    e["surface_height"] = number(mesh_surface_height(m));
    e["shadow_correlation"] = number(m.shadow_correlation);
    e["phase_weight"] = number(m.phase_weight);
    e["slope_variance"] = number(m.slope_variance);
    Value::Array layers;
    for (const Layer& l : m.layers) {
        Value::Object o;
        o["height"] = number(l.height);
        // The texels the layer holds: beyond them the arrays repeat its edge, which a GL draw
        // reads alike, but the CPU model counts a lookup there as leaving the layer.
        const TexelRect& x = l.extent;
        o["extent"] = array_of({double(x.x), double(x.y), double(x.width), double(x.height)});
        layers.emplace_back(std::move(o));
    }
    e["layers"] = Value(std::move(layers));
    Value::Object planes;
    for (std::size_t i = 0; i < ktx.kinds.size(); ++i) {
        const KindExport& k = ktx.kinds[i];
        const PlaneKindInfo& info = plane_kind_info(k.kind);
        const bool is_float = format_info(k.format).is_float;
        Value::Object p;
        if (views)
            p["bufferView"] = Value((*views)[i]);
        else
            p["uri"] = Value(ktx.names[i]);
        p["format"] = Value(std::string(format_info(k.format).name));
        p["offset"] = is_float ? number(0.0) : component_values(k.offset, info.components);
        p["scale"] = is_float ? number(1.0) : component_values(k.scale, info.components);
        Value::Array channels;
        for (int c = 0; c < info.components; ++c)
            channels.emplace_back(std::string(channel_name(info.channels[std::size_t(c)])));
        p["channels"] = Value(std::move(channels));
        planes[std::string(info.name)] = Value(std::move(p));
    }
    e["planes"] = Value(std::move(planes));
    return Value(std::move(e));
}

// The whole asset. For a .gltf (`binary` false) the image is `baseline_uri` and the planes
// name ktx.names; for a .glb the image is `baseline_png`, and it and every KTX2 file follow the
// mesh in buffer 0.
tinygltf::Model build_model(const Material& m, const MaterialKtx2& ktx, const GltfMesh& mesh,
                            bool binary, const std::string& baseline_uri,
                            const std::vector<std::uint8_t>& baseline_png) {
    if (m.width < 1 || m.height < 1 || ktx.kinds.empty() || ktx.files.size() != ktx.kinds.size())
        throw std::invalid_argument("material_gltf: empty material or export");
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "lvst " LVST_ASSET_VERSION;
    model.extensionsUsed.emplace_back(kGltfExtension);
    model.buffers.emplace_back();
    add_mesh(model, mesh);

    // The fallback: the plain diffuse texture, not metallic, fully rough.
    tinygltf::Image image;
    image.mimeType = "image/png";
    if (binary) {
        if (baseline_png.empty()) throw std::invalid_argument("material_glb: no baseline PNG");
        image.bufferView = add_view(model, baseline_png.data(), baseline_png.size(), 0, 4);
    } else {
        image.uri = baseline_uri;
    }
    model.images.push_back(image);
    // The KTX2 files after it, each at a multiple of 16 bytes: a loader that uploads their
    // levels straight from the buffer finds them aligned as in a file of their own (KTX 2.0
    // aligns levels to lcm(block bytes, 4), which divides 16).
    std::vector<int> views;
    if (binary)
        for (const std::vector<std::uint8_t>& f : ktx.files)
            views.push_back(add_view(model, f.data(), f.size(), 0, 16));
    // The binary chunk's length must be a multiple of 4; tinygltf pads the chunk but not the
    // buffer, padded here so that the buffer's byteLength and the chunk agree exactly.
    while (model.buffers.front().data.size() % 4) model.buffers.front().data.push_back(0);

    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
    sampler.wrapS = sampler.wrapT =
        m.tileable ? TINYGLTF_TEXTURE_WRAP_REPEAT : TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = 0;
    texture.sampler = 0;
    model.textures.push_back(texture);
    tinygltf::Material material;
    material.name = "lvst material";
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 1.0;
    material.extensions[std::string(kGltfExtension)] = extension(m, ktx, binary ? &views : nullptr);
    model.materials.push_back(material);
    return model;
}

std::string write_model(const tinygltf::Model& model, bool binary) {
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, !binary, binary))
        throw std::runtime_error("material_gltf: tinygltf could not write the asset");
    return out.str();
}

}  // namespace

GltfMesh gltf_plane(const Material& m, float tiles_u, float tiles_v) {
    if (m.width < 1 || m.height < 1 || !(tiles_u > 0.f) || !(tiles_v > 0.f))
        throw std::invalid_argument("gltf_plane: empty material or tiles not positive");
    // tiles_u wide, tiles_v * height / width tall, facing +Z; v grows downwards as rows do.
    const float hx = 0.5f * tiles_u, hy = 0.5f * tiles_v * float(m.height) / float(m.width);
    GltfMesh p;
    p.name = "lvst plane";
    p.positions = {-hx, hy, 0, hx, hy, 0, hx, -hy, 0, -hx, -hy, 0};
    p.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    // T = +X = +u; w = 1: the bitangent cross(N, T) = +Y points up the texture.
    p.tangents = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    p.uvs = {0, 0, tiles_u, 0, tiles_u, tiles_v, 0, tiles_v};
    p.indices = {0, 3, 2, 0, 2, 1};
    return p;
}

std::string material_gltf(const Material& m, const MaterialKtx2& ktx,
                          const std::string& baseline_uri) {
    return material_gltf(m, ktx, baseline_uri, gltf_plane(m));
}

std::string material_gltf(const Material& m, const MaterialKtx2& ktx,
                          const std::string& baseline_uri, const GltfMesh& mesh) {
    return write_model(build_model(m, ktx, mesh, false, baseline_uri, {}), false);
}

std::vector<std::uint8_t> material_glb(const Material& m, const MaterialKtx2& ktx,
                                       const std::vector<std::uint8_t>& baseline_png) {
    return material_glb(m, ktx, baseline_png, gltf_plane(m));
}

std::vector<std::uint8_t> material_glb(const Material& m, const MaterialKtx2& ktx,
                                       const std::vector<std::uint8_t>& baseline_png,
                                       const GltfMesh& mesh) {
    const std::string bytes = write_model(build_model(m, ktx, mesh, true, {}, baseline_png), true);
    // GLB lengths are 32-bit (glTF 2.0, 4.4.3).
    if (bytes.size() > std::numeric_limits<std::uint32_t>::max())
        throw std::invalid_argument("material_glb: the asset exceeds the 4 GiB a .glb holds");
    return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
}

}  // namespace lvst::asset
