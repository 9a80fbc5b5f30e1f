#include <lvst/asset/material_gltf.hpp>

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

// Appends `count` elements of `bytes` each to buffer 0 as a buffer view and an accessor.
int add_accessor(tinygltf::Model& model, const void* data, std::size_t bytes, int count, int type,
                 int component, int target, std::vector<double> min = {},
                 std::vector<double> max = {}) {
    tinygltf::Buffer& buffer = model.buffers.front();
    while (buffer.data.size() % 4) buffer.data.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.data.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buffer.data.insert(buffer.data.end(), p, p + bytes);
    model.bufferViews.push_back(view);
    tinygltf::Accessor a;
    a.bufferView = int(model.bufferViews.size()) - 1;
    a.componentType = component;
    a.type = type;
    a.count = std::size_t(count);
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    model.accessors.push_back(a);
    return int(model.accessors.size()) - 1;
}

Value extension(const Material& m, const MaterialKtx2& ktx) {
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
        layers.emplace_back(std::move(o));
    }
    e["layers"] = Value(std::move(layers));
    Value::Object planes;
    for (std::size_t i = 0; i < ktx.kinds.size(); ++i) {
        const KindExport& k = ktx.kinds[i];
        const PlaneKindInfo& info = plane_kind_info(k.kind);
        const bool is_float = format_info(k.format).is_float;
        Value::Object p;
        p["uri"] = Value(ktx.names[i]);
        p["format"] = Value(std::string(format_info(k.format).name));
        p["offset"] = number(is_float ? 0.0 : k.offset);
        p["scale"] = number(is_float ? 1.0 : k.scale);
        Value::Array channels;
        for (int c = 0; c < info.components; ++c)
            channels.emplace_back(std::string(channel_name(info.channels[std::size_t(c)])));
        p["channels"] = Value(std::move(channels));
        planes[std::string(info.name)] = Value(std::move(p));
    }
    e["planes"] = Value(std::move(planes));
    return Value(std::move(e));
}

}  // namespace

std::string material_gltf(const Material& m, const MaterialKtx2& ktx,
                          const std::string& baseline_uri) {
    if (m.width < 1 || m.height < 1 || ktx.kinds.empty())
        throw std::invalid_argument("material_gltf: empty material or export");
    tinygltf::Model model;
    model.asset.version = "2.0";
    model.asset.generator = "lvst " LVST_ASSET_VERSION;
    model.extensionsUsed.emplace_back(kGltfExtension);
    model.buffers.emplace_back();

    // The plane: 1 wide, height / width tall, facing +Z; v grows downwards as rows do.
    const float hx = 0.5f, hy = 0.5f * float(m.height) / float(m.width);
    const float positions[] = {-hx, hy, 0, hx, hy, 0, hx, -hy, 0, -hx, -hy, 0};
    const float normals[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    const float tangents[] = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    const float uvs[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const std::uint16_t indices[] = {0, 3, 2, 0, 2, 1};
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = add_accessor(
        model, positions, sizeof positions, 4, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT,
        TINYGLTF_TARGET_ARRAY_BUFFER, {-hx, -hy, 0}, {hx, hy, 0});
    prim.attributes["NORMAL"] =
        add_accessor(model, normals, sizeof normals, 4, TINYGLTF_TYPE_VEC3,
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TANGENT"] =
        add_accessor(model, tangents, sizeof tangents, 4, TINYGLTF_TYPE_VEC4,
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TEXCOORD_0"] =
        add_accessor(model, uvs, sizeof uvs, 4, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_FLOAT,
                     TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.indices =
        add_accessor(model, indices, sizeof indices, 6, TINYGLTF_TYPE_SCALAR,
                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    prim.material = 0;
    tinygltf::Mesh mesh;
    mesh.name = "lvst plane";
    mesh.primitives.push_back(prim);
    model.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    model.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes = {0};
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    // The fallback: the plain diffuse texture, not metallic, fully rough.
    tinygltf::Image image;
    image.uri = baseline_uri;
    image.mimeType = "image/png";
    model.images.push_back(image);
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
    material.extensions[std::string(kGltfExtension)] = extension(m, ktx);
    model.materials.push_back(material);

    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, true, false))
        throw std::runtime_error("material_gltf: tinygltf could not write the asset");
    return out.str();
}

}  // namespace lvst::asset
