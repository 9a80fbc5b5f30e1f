// load_obj() (lvst/gl_tools/obj_mesh.hpp), the reader of `render --mesh` and `view --mesh`, on
// an arbitrary Wavefront OBJ file. Each input replaces mesh.obj in the scratch folder.
// The contract: InputError for anything bad, never another exception or a crash; an accepted
// mesh is whole triangles whose indices lie in its vertex list, with finite positions and
// texture coordinates and unit normals.
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include <lvst/gl_tools/obj_mesh.hpp>
#include <lvst/runtime/error.hpp>

#include "fuzz_support.hpp"
#include "fuzz_target.hpp"

namespace lvst::fuzz {

const char* const kTargetName = "obj";

namespace fs = std::filesystem;

namespace {

fs::path g_file;  // every input is written here and read back

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

void prepare(const fs::path& scratch) { g_file = scratch / "mesh.obj"; }

bool run_one(std::span<const std::uint8_t> input) {
    write_file(g_file, input);
    try {
        const gl::MeshData m = gl::load_obj(g_file);
        if (m.indices.empty() || m.indices.size() % 3 != 0)
            finding("an accepted mesh is not whole triangles");
        for (const std::uint32_t i : m.indices)
            if (i >= m.vertices.size()) finding("an accepted mesh indexes past its vertices");
        for (const gl::Vertex& v : m.vertices) {
            if (!finite(v.position)) finding("an accepted mesh has a non-finite position");
            if (!std::isfinite(v.uv.x) || !std::isfinite(v.uv.y))
                finding("an accepted mesh has a non-finite texture coordinate");
            if (!finite(v.normal) || std::fabs(glm::length(v.normal) - 1.f) > 1e-3f)
                finding("an accepted mesh has a normal that is not of unit length");
            const glm::vec3 t{v.tangent};
            if (!finite(t) || std::fabs(glm::length(t) - 1.f) > 1e-3f ||
                std::fabs(glm::dot(t, v.normal)) > 1e-3f)
                finding("an accepted mesh has a tangent that is not a unit vector across its normal");
        }
    } catch (const InputError&) {
        return false;
    }
    return true;
}

std::vector<Seed> seeds() {
    const std::string corners = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
    std::vector<Seed> out;
    out.push_back({"quad.obj", to_bytes(corners + "f 1/1 2/2 3/3 4/4\n")});
    out.push_back({"normals.obj", to_bytes(corners + "vn 0 0 1\n"
                                                     "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")});
    out.push_back({"relative.obj", to_bytes(corners + "f -4/-4 -3/-3 -2/-2 -1/-1\n")});
    // Five corners: tinyobjloader's ear clipping, the path that read positions unchecked.
    out.push_back({"pentagon.obj",
                   to_bytes("v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\n"
                            "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 1\nvt 0 1\n"
                            "o shape\r\nusemtl none\r\nf 1/1 2/2 3/3 4/4 5/5\r\n")});
    return out;
}

}  // namespace lvst::fuzz
