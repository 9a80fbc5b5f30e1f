#include <lvst/gl_tools/obj_mesh.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <tuple>

#include <tiny_obj_loader.h>

#include <glm/geometric.hpp>

#include <lvst/runtime/error.hpp>

namespace lvst::gl {

MeshData load_obj(const std::filesystem::path& file, glm::vec2 tiles) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = file.parent_path().string();
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(file.string(), config)) {
        std::string why = reader.Error();
        while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
        std::replace(why.begin(), why.end(), '\n', ' ');
        throw InputError(file, why.empty() ? "cannot read OBJ file" : why);
    }
    const auto& attrib = reader.GetAttrib();
    if (attrib.texcoords.empty()) throw InputError(file, "OBJ has no texture coordinates (vt)");
    MeshData m;
    bool has_normals = !attrib.normals.empty();
    std::map<std::tuple<int, int, int>, std::uint32_t> unique;
    for (const auto& shape : reader.GetShapes()) {
        for (const auto& idx : shape.mesh.indices) {
            if (idx.texcoord_index < 0)
                throw InputError(file, "a face vertex has no texture coordinate");
            if (idx.normal_index < 0) has_normals = false;
            const auto key =
                std::make_tuple(idx.vertex_index, idx.normal_index, idx.texcoord_index);
            auto [it, inserted] =
                unique.emplace(key, static_cast<std::uint32_t>(m.vertices.size()));
            if (inserted) {
                Vertex v;
                const auto vi = static_cast<std::size_t>(idx.vertex_index) * 3;
                v.position = {attrib.vertices[vi], attrib.vertices[vi + 1],
                              attrib.vertices[vi + 2]};
                if (idx.normal_index >= 0) {
                    const auto ni = static_cast<std::size_t>(idx.normal_index) * 3;
                    v.normal = {attrib.normals[ni], attrib.normals[ni + 1], attrib.normals[ni + 2]};
                }
                const auto ti = static_cast<std::size_t>(idx.texcoord_index) * 2;
                // OBJ's v runs up the image; the material's rows run down: flip.
                v.uv = {attrib.texcoords[ti] * tiles.x, (1.f - attrib.texcoords[ti + 1]) * tiles.y};
                m.vertices.push_back(v);
            }
            m.indices.push_back(it->second);
        }
    }
    if (m.indices.size() < 3) throw InputError(file, "OBJ has no triangles");
    for (const Vertex& v : m.vertices) {
        if (!std::isfinite(v.position.x) || !std::isfinite(v.position.y) ||
            !std::isfinite(v.position.z)) {
            throw InputError(file, "OBJ has a non-finite vertex position");
        }
    }
    if (!has_normals) {
        // Smooth normals: area-weighted face normals summed per position.
        std::map<std::tuple<float, float, float>, glm::vec3> acc;
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            const glm::vec3 a = m.vertices[m.indices[t]].position;
            const glm::vec3 b = m.vertices[m.indices[t + 1]].position;
            const glm::vec3 c = m.vertices[m.indices[t + 2]].position;
            const glm::vec3 f = glm::cross(b - a, c - a);
            for (const glm::vec3& p : {a, b, c}) acc[{p.x, p.y, p.z}] += f;
        }
        for (Vertex& v : m.vertices) v.normal = acc[{v.position.x, v.position.y, v.position.z}];
    }
    for (Vertex& v : m.vertices) {
        const float len = glm::length(v.normal);
        v.normal = len > 0.f ? v.normal / len : glm::vec3{0.f, 0.f, 1.f};
    }
    compute_tangents(m);
    return m;
}

MeshData make_named_mesh(std::string_view name, glm::vec2 tiles) {
    if (std::optional<MeshData> primitive = make_primitive_mesh(name, tiles)) return *primitive;
    const bool given = tiles.x > 0.f && tiles.y > 0.f;
    const std::filesystem::path p{std::string(name)};
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext != ".obj") {
        throw InputError(p, "unknown mesh (use plane, sphere, cylinder, torus or an .obj file)");
    }
    if (!std::filesystem::exists(p)) throw InputError(p, "no such file");
    return load_obj(p, given ? tiles : glm::vec2{1.f, 1.f});
}

}  // namespace lvst::gl
