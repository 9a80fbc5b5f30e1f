#include <lvst/runtime/gl/mesh.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include <glm/geometric.hpp>

namespace lvst::gl {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// A (segments+1) x (rows+1) grid of vertices with a duplicated seam column/row, so that uv
// runs continuously to `tiles` (the wrap of a tileable material hides the seam).
template <class F>
MeshData make_grid(int segments, int rows, glm::vec2 tiles, F&& vertex_at) {
    MeshData m;
    m.vertices.reserve(static_cast<std::size_t>(segments + 1) * (rows + 1));
    for (int j = 0; j <= rows; ++j) {
        for (int i = 0; i <= segments; ++i) {
            const float s = float(i) / float(segments), t = float(j) / float(rows);
            Vertex v = vertex_at(s, t);
            v.uv = {s * tiles.x, t * tiles.y};
            m.vertices.push_back(v);
        }
    }
    const auto idx = [&](int i, int j) {
        return static_cast<std::uint32_t>(j * (segments + 1) + i);
    };
    for (int j = 0; j < rows; ++j) {
        for (int i = 0; i < segments; ++i) {
            m.indices.insert(m.indices.end(), {idx(i, j), idx(i + 1, j), idx(i + 1, j + 1),
                                               idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
        }
    }
    return m;
}

// Makes the winding of every triangle agree with its vertex normals (counter-clockwise seen
// from the side the normals point to).
void orient_triangles(MeshData& m) {
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const Vertex& a = m.vertices[m.indices[t]];
        const Vertex& b = m.vertices[m.indices[t + 1]];
        const Vertex& c = m.vertices[m.indices[t + 2]];
        const glm::vec3 face = glm::cross(b.position - a.position, c.position - a.position);
        if (glm::dot(face, a.normal + b.normal + c.normal) < 0.f) {
            std::swap(m.indices[t + 1], m.indices[t + 2]);
        }
    }
}

}  // namespace

MeshData make_plane(glm::vec2 tiles, int subdivisions) {
    const int n = std::max(1, subdivisions);
    return make_grid(n, n, tiles, [](float s, float t) {
        Vertex v;
        v.position = {2.f * s - 1.f, 2.f * t - 1.f, 0.f};
        v.normal = {0.f, 0.f, 1.f};
        v.tangent = {1.f, 0.f, 0.f, 1.f};
        return v;
    });
}

MeshData make_sphere(glm::vec2 tiles, int segments, int rings) {
    MeshData m = make_grid(std::max(3, segments), std::max(2, rings), tiles, [](float s, float t) {
        const float phi = 2.f * kPi * s, theta = kPi * t;
        Vertex v;
        v.position = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                      std::cos(theta)};
        v.normal = v.position;
        // dP/du points along +phi; dP/dv (toward the south pole) = -cross(N, T): w = -1.
        v.tangent = {-std::sin(phi), std::cos(phi), 0.f, -1.f};
        return v;
    });
    orient_triangles(m);
    return m;
}

MeshData make_cylinder(glm::vec2 tiles, int segments, int stacks) {
    MeshData m = make_grid(std::max(3, segments), std::max(1, stacks), tiles, [](float s, float t) {
        const float phi = 2.f * kPi * s;
        Vertex v;
        v.position = {std::cos(phi), std::sin(phi), 2.f * t - 1.f};
        v.normal = {std::cos(phi), std::sin(phi), 0.f};
        v.tangent = {-std::sin(phi), std::cos(phi), 0.f, 1.f};  // cross(N, T) = +Z = dP/dv
        return v;
    });
    orient_triangles(m);
    return m;
}

MeshData make_torus(glm::vec2 tiles, int segments, int sides, float major, float minor) {
    MeshData m = make_grid(
        std::max(3, segments), std::max(3, sides), tiles, [major, minor](float s, float t) {
            const float phi = 2.f * kPi * s, psi = 2.f * kPi * t;
            const glm::vec3 radial{std::cos(phi), std::sin(phi), 0.f};
            Vertex v;
            v.normal = std::cos(psi) * radial + glm::vec3{0.f, 0.f, std::sin(psi)};
            v.position = major * radial + minor * v.normal;
            const glm::vec3 tan{-std::sin(phi), std::cos(phi), 0.f};
            const glm::vec3 dv = -std::sin(psi) * radial + glm::vec3{0.f, 0.f, std::cos(psi)};
            v.tangent = {tan, glm::dot(glm::cross(v.normal, tan), dv) < 0.f ? -1.f : 1.f};
            return v;
        });
    orient_triangles(m);
    return m;
}

void compute_tangents(MeshData& mesh) {
    // In double: the differences and products of float positions far from the origin (a mesh
    // read from a file may put them anywhere float reaches) overflow float, and an infinite
    // gradient would normalise to a NaN tangent.
    const std::size_t n = mesh.vertices.size();
    std::vector<glm::dvec3> tu(n, glm::dvec3{0.0}), tv(n, glm::dvec3{0.0});
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const std::uint32_t i[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
        const Vertex& a = mesh.vertices[i[0]];
        const Vertex& b = mesh.vertices[i[1]];
        const Vertex& c = mesh.vertices[i[2]];
        const glm::dvec3 e1 = glm::dvec3(b.position) - glm::dvec3(a.position);
        const glm::dvec3 e2 = glm::dvec3(c.position) - glm::dvec3(a.position);
        const glm::dvec2 d1 = glm::dvec2(b.uv) - glm::dvec2(a.uv);
        const glm::dvec2 d2 = glm::dvec2(c.uv) - glm::dvec2(a.uv);
        const double det = d1.x * d2.y - d2.x * d1.y;
        if (std::fabs(det) < 1e-20) continue;
        const double r = 1.0 / det;
        const glm::dvec3 dpdu = (e1 * d2.y - e2 * d1.y) * r;
        const glm::dvec3 dpdv = (e2 * d1.x - e1 * d2.x) * r;
        for (std::uint32_t k : i) {
            tu[k] += dpdu;
            tv[k] += dpdv;
        }
    }
    for (std::size_t k = 0; k < n; ++k) {
        Vertex& v = mesh.vertices[k];
        const glm::dvec3 nn = glm::normalize(glm::dvec3(v.normal));
        glm::dvec3 t = tu[k] - nn * glm::dot(nn, tu[k]);
        const double len = glm::length(t);
        if (!(len > 1e-12 * (1.0 + glm::length(tu[k]))) || !std::isfinite(len)) {
            // No usable uv gradient here: any perpendicular keeps the frame orthonormal.
            t = std::fabs(nn.x) < 0.9 ? glm::cross(nn, glm::dvec3{1.0, 0.0, 0.0})
                                      : glm::cross(nn, glm::dvec3{0.0, 1.0, 0.0});
            t = glm::cross(t, nn);
        }
        t = glm::normalize(t);
        const float w = glm::dot(glm::cross(nn, t), tv[k]) < 0.0 ? -1.f : 1.f;
        v.tangent = {glm::vec3(t), w};
    }
}

std::optional<MeshData> make_primitive_mesh(std::string_view name, glm::vec2 tiles) {
    const bool given = tiles.x > 0.f && tiles.y > 0.f;
    const auto pick = [&](glm::vec2 fallback) { return given ? tiles : fallback; };
    if (name == "plane") return make_plane(pick({1.f, 1.f}));
    if (name == "sphere") return make_sphere(pick({4.f, 2.f}));
    if (name == "cylinder") return make_cylinder(pick({6.f, 2.f}));
    if (name == "torus") return make_torus(pick({8.f, 2.f}));
    return std::nullopt;
}

float object_units_per_tile(const MeshData& m) {
    double area = 0.0, uv_area = 0.0;
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const Vertex& a = m.vertices[m.indices[t]];
        const Vertex& b = m.vertices[m.indices[t + 1]];
        const Vertex& c = m.vertices[m.indices[t + 2]];
        area += 0.5 * glm::length(glm::cross(b.position - a.position, c.position - a.position));
        const glm::vec2 d1 = b.uv - a.uv, d2 = c.uv - a.uv;
        uv_area += 0.5 * std::fabs(double(d1.x) * d2.y - double(d2.x) * d1.y);
    }
    return uv_area > 0.0 ? static_cast<float>(std::sqrt(area / uv_area)) : 1.f;
}

glm::vec4 bounding_sphere(const MeshData& m) {
    if (m.vertices.empty()) return {0.f, 0.f, 0.f, 0.f};
    glm::vec3 lo = m.vertices[0].position, hi = lo;
    for (const Vertex& v : m.vertices) {
        lo = glm::min(lo, v.position);
        hi = glm::max(hi, v.position);
    }
    const glm::vec3 c = 0.5f * (lo + hi);
    float r = 0.f;
    for (const Vertex& v : m.vertices) r = std::max(r, glm::length(v.position - c));
    return {c, r};
}

FinGeometry build_fins(const MeshData& mesh, int width, int height, int slices_per_axis) {
    FinGeometry g;
    const int k = std::max(1, slices_per_axis);
    // Edges are keyed by their welded end positions, so the duplicated seam vertices of the
    // primitives (and OBJ vertices split by uv or normal) still give one fin per edge.
    // Positions are quantised to 1e-5 (relative to the mesh size) so that seams whose two
    // copies differ by rounding (sin(2 pi) != 0 in float) weld too.
    using Key = std::tuple<long long, long long, long long>;
    const glm::vec4 bounds = bounding_sphere(mesh);
    const float quantum = 1e-5f * std::max(bounds.w, 1e-6f);
    const auto key_of = [quantum](const glm::vec3& p) {
        return Key{std::llround(p.x / quantum), std::llround(p.y / quantum),
                   std::llround(p.z / quantum)};
    };
    std::map<std::pair<Key, Key>, bool> seen;
    const auto frac = [](float x) { return x - std::floor(x); };
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        for (int e = 0; e < 3; ++e) {
            const Vertex& a = mesh.vertices[mesh.indices[t + e]];
            const Vertex& b = mesh.vertices[mesh.indices[t + (e + 1) % 3]];
            Key ka = key_of(a.position), kb = key_of(b.position);
            if (ka == kb) continue;  // degenerate edge (e.g. at a sphere pole)
            if (kb < ka) std::swap(ka, kb);
            if (!seen.emplace(std::make_pair(ka, kb), true).second) continue;
            const glm::vec2 d = b.uv - a.uv;
            const glm::vec2 mid = 0.5f * (a.uv + b.uv);
            const bool along_u = std::fabs(d.x) * float(width) >= std::fabs(d.y) * float(height);
            float slice;
            float sa, sb;
            if (along_u) {
                slice = std::min(float(k - 1), std::floor(frac(mid.y) * float(k)));
                sa = a.uv.x;
                sb = b.uv.x;
            } else {
                slice = float(k) + std::min(float(k - 1), std::floor(frac(mid.x) * float(k)));
                sa = a.uv.y;
                sb = b.uv.y;
            }
            const auto base = static_cast<std::uint32_t>(g.vertices.size());
            g.vertices.push_back({a.position, a.normal, {sa, 0.f, slice, 0.f}});
            g.vertices.push_back({b.position, b.normal, {sb, 0.f, slice, 0.f}});
            g.vertices.push_back({b.position, b.normal, {sb, 1.f, slice, 0.f}});
            g.vertices.push_back({a.position, a.normal, {sa, 1.f, slice, 0.f}});
            g.indices.insert(g.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
        }
    }
    return g;
}

}  // namespace lvst::gl
