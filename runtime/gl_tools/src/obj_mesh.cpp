#include <lvst/gl_tools/obj_mesh.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <tiny_obj_loader.h>

#include <glm/geometric.hpp>

#include <lvst/runtime/error.hpp>

namespace lvst::gl {

namespace {

// The three lists a face vertex "v/vt/vn" indexes, in that order.
constexpr const char* kListNames[3] = {"positions (v)", "texture coordinates (vt)",
                                       "normals (vn)"};

bool starts_token(std::string_view line, std::string_view word) {
    return line.size() > word.size() && line.substr(0, word.size()) == word &&
           (line[word.size()] == ' ' || line[word.size()] == '\t');
}

// tinyobjloader takes a face's positive indices as they are, and its triangulation of faces
// with four or more corners reads positions through them: an index past the end of its list
// is a crash or an out-of-bounds read. Every index of every face is checked here first, with
// the rules tinyobjloader resolves them by: a positive index counts from 1 in the whole
// file's list, a negative one back from the end of the list as it stands at the face's line,
// 0 is invalid. Throws InputError naming the file, the line and the index.
void check_face_indices(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file, std::string("cannot open: ") + std::strerror(errno));
    std::ostringstream text;
    text << in.rdbuf();
    const std::string all = text.str();
    if (in.bad()) throw InputError(file, std::string("cannot read: ") + std::strerror(errno));
    struct Reference {
        std::size_t line;
        int list;
        long long index;
    };
    long long count[3] = {0, 0, 0};
    std::vector<Reference> ahead;  // positive indices beyond their list at their line
    const auto fail = [&](std::size_t at, const std::string& problem) {
        throw InputError(file, "line " + std::to_string(at) + ": " + problem);
    };
    // Lines end at "\n", "\r\n" or a lone "\r", as tinyobjloader counts them.
    std::size_t line = 0;
    for (std::size_t at = 0; at < all.size();) {
        std::size_t stop = all.find_first_of("\r\n", at);
        if (stop == std::string::npos) stop = all.size();
        std::string_view s(all.data() + at, stop - at);
        at = stop + (all.compare(stop, 2, "\r\n") == 0 ? 2 : 1);
        ++line;
        while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
        if (starts_token(s, "v")) {
            ++count[0];
        } else if (starts_token(s, "vt")) {
            ++count[1];
        } else if (starts_token(s, "vn")) {
            ++count[2];
        } else if (starts_token(s, "f")) {
            s.remove_prefix(2);
            while (!s.empty()) {
                const std::size_t start = s.find_first_not_of(" \t\r");
                if (start == std::string_view::npos) break;
                s.remove_prefix(start);
                const std::size_t length = std::min(s.find_first_of(" \t\r"), s.size());
                std::string_view corner = s.substr(0, length);
                s.remove_prefix(length);
                for (int list = 0; list < 3 && !corner.empty(); ++list) {
                    const std::size_t slash = std::min(corner.find('/'), corner.size());
                    std::string_view part = corner.substr(0, slash);
                    corner.remove_prefix(std::min(slash + 1, corner.size()));
                    if (part.empty()) continue;  // "1//3": no texture coordinate
                    if (part.size() > 1 && part.front() == '+') part.remove_prefix(1);  // atoi's
                    long long index = 0;
                    const std::errc ec =
                        std::from_chars(part.data(), part.data() + part.size(), index).ec;
                    if (ec == std::errc::invalid_argument) continue;  // tinyobjloader's to refuse
                    const std::string shown(part.substr(0, std::min<std::size_t>(part.size(), 24)));
                    if (ec == std::errc::result_out_of_range)
                        fail(line, "face index " + shown + " into the " + kListNames[list] +
                                       " is out of range");
                    if (index == 0)
                        fail(line, "face index 0 into the " + std::string(kListNames[list]) +
                                       " (OBJ indices count from 1)");
                    if (index < 0 && count[list] + index < 0)
                        fail(line, "face index " + shown + " reaches before the first of the " +
                                       std::to_string(count[list]) + " " + kListNames[list] +
                                       " defined so far");
                    if (index > count[list]) ahead.push_back({line, list, index});
                }
            }
        }
    }
    for (const Reference& r : ahead) {
        if (r.index > count[r.list])
            fail(r.line, "face index " + std::to_string(r.index) + " is past the end of the " +
                             std::to_string(count[r.list]) + " " + kListNames[r.list]);
    }
}

}  // namespace

MeshData load_obj(const std::filesystem::path& file, glm::vec2 tiles) {
    check_face_indices(file);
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
            // check_face_indices() has refused every index out of its list; kept as a guard
            // for a line tinyobjloader might read otherwise.
            if (idx.vertex_index < 0 ||
                std::size_t(idx.vertex_index) * 3 + 2 >= attrib.vertices.size() ||
                (idx.texcoord_index >= 0 &&
                 std::size_t(idx.texcoord_index) * 2 + 1 >= attrib.texcoords.size()) ||
                (idx.normal_index >= 0 &&
                 std::size_t(idx.normal_index) * 3 + 2 >= attrib.normals.size()))
                throw InputError(file, "a face index is past the end of its list");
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
        if (!std::isfinite(v.uv.x) || !std::isfinite(v.uv.y))
            throw InputError(file, "OBJ has a non-finite texture coordinate");
    }
    // Normals are summed and normalised in double: a cross product of float positions far
    // from the origin overflows float (1e20 squared), which would leave an infinite or NaN
    // normal behind a finite mesh.
    std::vector<glm::dvec3> normal(m.vertices.size());
    if (has_normals) {
        for (std::size_t i = 0; i < m.vertices.size(); ++i) {
            const glm::vec3 n = m.vertices[i].normal;
            if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z))
                throw InputError(file, "OBJ has a non-finite normal (vn)");
            normal[i] = glm::dvec3(n);
        }
    } else {
        // Smooth normals: area-weighted face normals summed per position.
        std::map<std::tuple<float, float, float>, glm::dvec3> acc;
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            const glm::dvec3 a{m.vertices[m.indices[t]].position};
            const glm::dvec3 b{m.vertices[m.indices[t + 1]].position};
            const glm::dvec3 c{m.vertices[m.indices[t + 2]].position};
            const glm::dvec3 f = glm::cross(b - a, c - a);
            for (const std::uint32_t k : {m.indices[t], m.indices[t + 1], m.indices[t + 2]}) {
                const glm::vec3 p = m.vertices[k].position;
                acc[{p.x, p.y, p.z}] += f;
            }
        }
        for (std::size_t i = 0; i < m.vertices.size(); ++i) {
            const glm::vec3 p = m.vertices[i].position;
            normal[i] = acc[{p.x, p.y, p.z}];
        }
    }
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        const double len = glm::length(normal[i]);
        m.vertices[i].normal = len > 0.0 && std::isfinite(len) ? glm::vec3(normal[i] / len)
                                                              : glm::vec3{0.f, 0.f, 1.f};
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
