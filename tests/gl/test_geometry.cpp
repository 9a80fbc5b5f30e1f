// Mesh, tangent-frame and fin-slice construction (no GL context needed).
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include <glm/geometric.hpp>

#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/gl/fin_slices.hpp>
#include <lvst/runtime/gl/mesh.hpp>

#include "gl/gl_test_support.hpp"

using namespace lvst;
using namespace lvst::gl;

namespace {

// For every triangle, the analytic tangent T must point along dP/du and B = w cross(N, T)
// along dP/dv (the frame of docs/model.md, Conventions: X = +column, Y = +row).
void check_frames_follow_uv(const MeshData& m, const char* name) {
    int checked = 0;
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const Vertex& a = m.vertices[m.indices[t]];
        const Vertex& b = m.vertices[m.indices[t + 1]];
        const Vertex& c = m.vertices[m.indices[t + 2]];
        const glm::vec3 e1 = b.position - a.position, e2 = c.position - a.position;
        const glm::vec2 d1 = b.uv - a.uv, d2 = c.uv - a.uv;
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (std::fabs(det) < 1e-9f || glm::length(glm::cross(e1, e2)) < 1e-7f) continue;
        const glm::vec3 dpdu = glm::normalize((e1 * d2.y - e2 * d1.y) / det);
        const glm::vec3 dpdv = glm::normalize((e2 * d1.x - e1 * d2.x) / det);
        const glm::vec3 n = glm::normalize(a.normal);
        const glm::vec3 tan{a.tangent};
        const glm::vec3 bit = a.tangent.w * glm::cross(n, tan);
        INFO(name << " triangle " << t / 3);
        // Finite triangles of a tessellated surface: the frame at a vertex is within a few
        // degrees of the triangle's gradient directions (cos > 0.9).
        CHECK(glm::dot(tan, dpdu) > 0.9f);
        CHECK(glm::dot(bit, dpdv) > 0.9f);
        CHECK(std::fabs(glm::dot(n, tan)) < 1e-4f);
        ++checked;
    }
    CHECK(checked > 10);
}

}  // namespace

TEST_CASE("procedural meshes carry tangent frames that follow their texture coordinates",
          "[gl][geometry]") {
    check_frames_follow_uv(make_plane({2.f, 2.f}, 4), "plane");
    check_frames_follow_uv(make_sphere({4.f, 2.f}, 32, 16), "sphere");
    check_frames_follow_uv(make_cylinder({6.f, 2.f}, 48, 4), "cylinder");
    check_frames_follow_uv(make_torus({8.f, 2.f}, 48, 16), "torus");
    MeshData recomputed = make_torus({8.f, 2.f}, 48, 16);
    compute_tangents(recomputed);
    check_frames_follow_uv(recomputed, "torus with computed tangents");
}

TEST_CASE("object units per tile follow the tiling", "[gl][geometry]") {
    // The plane is 2 units wide: one tile spans 2 units, three tiles 2/3 each.
    CHECK(object_units_per_tile(make_plane({1.f, 1.f})) == Approx(2.f).epsilon(1e-5));
    CHECK(object_units_per_tile(make_plane({3.f, 3.f})) == Approx(2.f / 3.f).epsilon(1e-5));
    // Cylinder: area 2 pi * 2 over 6 x 2 tiles.
    CHECK(object_units_per_tile(make_cylinder({6.f, 2.f}, 256, 4)) ==
          Approx(std::sqrt(4.f * 3.14159265f / 12.f)).epsilon(1e-3));
}

TEST_CASE("an OBJ file loads with its uvs and gets tangents, bad files are InputError",
          "[gl][geometry]") {
    const std::filesystem::path dir = std::filesystem::path(LVST_TEST_TMP) / "obj";
    std::filesystem::create_directories(dir);
    const auto quad = dir / "quad.obj";
    {
        std::ofstream f(quad);
        f << "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
             "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nf 1/1 2/2 3/3 4/4\n";
    }
    const MeshData m = load_obj(quad);
    REQUIRE(m.indices.size() == 6);
    for (const Vertex& v : m.vertices) {
        CHECK(v.normal.z == Approx(1.f));
        // OBJ v runs up, material rows run down: v is flipped, so u along +X, v along +Y.
        CHECK(v.tangent.x == Approx(1.f).margin(1e-5));
        CHECK(v.tangent.w == 1.f);
    }
    const auto no_uv = dir / "no_uv.obj";
    {
        std::ofstream f(no_uv);
        f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    }
    CHECK_THROWS_AS(load_obj(no_uv), InputError);
    CHECK_THROWS_AS(make_named_mesh((dir / "missing.obj").string()), InputError);
    CHECK_THROWS_AS(make_named_mesh("cube"), InputError);
}

TEST_CASE("an OBJ face index outside its list is refused naming the file and the line",
          "[gl][geometry]") {
    const std::filesystem::path dir = std::filesystem::path(LVST_TEST_TMP) / "obj";
    std::filesystem::create_directories(dir);
    const std::string triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
    struct Case {
        const char* name;
        std::string text;
        const char* line;  // the line the message must name
    };
    const Case cases[] = {
        // A crash before: the position read through an index far past the end.
        {"far", triangle + "f 1/1 2/2 99999999/3\n", "line 7"},
        // Read one texture coordinate past the end and rendered.
        {"one_past_vt", triangle + "f 1/1 2/2 3/4\n", "line 7"},
        {"one_past_v", triangle + "f 1/1 2/2 4/3\n", "line 7"},
        {"one_past_vn", triangle + "vn 0 0 1\nf 1/1/1 2/2/1 3/3/2\n", "line 8"},
        // Five corners go through tinyobjloader's ear clipping, which reads positions itself.
        {"pentagon", triangle + "v 1 1 0\nv 2 1 0\nf 1/1 2/1 3/1 4/1 9/1\n", "line 9"},
        {"relative", triangle + "f -1/1 -2/1 -4/1\n", "line 7"},
        {"zero", triangle + "f 0/1 2/2 3/3\n", "line 7"},
        {"beyond_int", triangle + "f 1/1 2/2 3000000000/3\n", "line 7"},
        {"second_face", triangle + "f 1/1 2/2 3/3\n\nf 1/1 2/2 5/3\n", "line 9"},
    };
    for (const Case& c : cases) {
        const auto file = dir / (std::string("bad_index_") + c.name + ".obj");
        {
            std::ofstream f(file);
            f << c.text;
        }
        INFO(c.name);
        try {
            load_obj(file);
            FAIL("accepted");
        } catch (const InputError& e) {
            const std::string what = e.what();
            INFO(what);
            CHECK(what.find(file.string()) != std::string::npos);
            CHECK(what.find(std::string(c.line) + ":") != std::string::npos);
            CHECK(what.find('\n') == std::string::npos);
        }
    }
    // Every form of a valid index still loads: relative, "v//vn", CRLF line ends.
    const auto good = dir / "good_indices.obj";
    {
        std::ofstream f(good, std::ios::binary);
        f << "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nvt 0 0\r\nvt 1 0\r\nvt 0 1\r\nvn 0 0 1\r\n"
             "f -3/-3/-1 -2/-2/-1 -1/-1/-1\r\nf 1/1/1 2/2/1 3/3/1\r\n";
    }
    CHECK(load_obj(good).indices.size() == 6);
}

TEST_CASE("fins: one quad per distinct edge, slices chosen by the edge's texture axis",
          "[gl][geometry]") {
    const MeshData plane = make_plane({1.f, 1.f}, 2);  // 3x3 vertices, 8 triangles, 16 edges
    const FinGeometry f = build_fins(plane, 16, 16, 4);
    CHECK(f.vertices.size() == 16 * 4);
    CHECK(f.indices.size() == 16 * 6);
    for (std::size_t q = 0; q < f.vertices.size(); q += 4) {
        const glm::vec3 edge = f.vertices[q + 1].position - f.vertices[q].position;
        const float slice = f.vertices[q].fin.z;
        if (std::fabs(edge.y) < 1e-6f) {
            CHECK(slice < 4.f);  // along u: a slice across rows
        } else if (std::fabs(edge.x) < 1e-6f) {
            CHECK(slice >= 4.f);  // along v: a slice across columns
        }
        CHECK(f.vertices[q].fin.y == 0.f);
        CHECK(f.vertices[q + 2].fin.y == 1.f);
    }
    // The sphere's seam column is duplicated in the mesh but gives no second fin.
    const MeshData sphere = make_sphere({4.f, 2.f}, 16, 8);
    const FinGeometry fs = build_fins(sphere, 16, 16, 4);
    // A closed triangulated sphere with V distinct points has 3V - 6 edges: V = 16 * 7 + 2.
    CHECK(fs.vertices.size() / 4 == 3 * (16 * 7 + 2) - 6);
}

TEST_CASE("fin slices: transparent layers leave them empty, opaque ones fill their slab",
          "[gl][geometry]") {
    Material m =
        Material::create(8, 8, BrdfModel::Diffuse, std::vector<float>{2.f, 1.f, 0.f}, true);
    FinSliceOptions o;
    o.slices_per_axis = 2;
    o.depth = 8;
    {
        const FinSlices s = compute_fin_slices(m, o);  // layers 1, 2 fully transparent
        float max_alpha = 0.f;
        for (std::size_t i = 3; i < s.rgba.size(); i += 4)
            max_alpha = std::max(max_alpha, s.rgba[i]);
        CHECK(max_alpha == 0.f);
    }
    // Layer 1 (slab 1.5..2, the top quarter of the 0..2 range) opaque and red.
    for (std::size_t t = 0; t < m.layers[0].texel_count(); ++t) {
        m.layers[0].plane(Channel::A)[t] = 0.f;
        m.layers[0].plane(Channel::KdR)[t] = 0.8f;
    }
    const FinSlices s = compute_fin_slices(m, o);
    REQUIRE(s.slices_per_axis == 2);
    for (int slice = 0; slice < 4; ++slice) {
        for (int j = 0; j < s.depth; ++j) {
            const float* p = s.texel(slice, 3, j);
            INFO("slice " << slice << " row " << j);
            if (j >= 6) {  // heights 1.625, 1.875
                CHECK(p[3] == Approx(1.f));
                CHECK(p[0] == Approx(0.8f));  // premultiplied: 0.8 * 1
            } else {
                CHECK(p[3] == 0.f);
            }
        }
    }
}
