#pragma once
// Meshes for LVST rendering: indexed triangles with a per-vertex tangent frame (T = dP/du
// direction, B = tangent.w * cross(N, T) = dP/dv direction), which is the tangent frame of
// docs/model.md, Conventions (X = +column = u, Y = +row = v, Z = normal). Texture coordinates count
// tiles: uv = 1 is one copy of the material, so a tileable material repeats by plain texture wrap.
// Procedural primitives, shell and fin geometry. No GL needed.
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace lvst::gl {

struct Vertex {
    glm::vec3 position{0.f};
    glm::vec3 normal{0.f, 0.f, 1.f};
    glm::vec4 tangent{1.f, 0.f, 0.f, 1.f};  // xyz unit, w = +-1 handedness
    glm::vec2 uv{0.f};
};

struct MeshData {
    std::vector<Vertex> vertices;
    std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

// The square [-1, 1]^2 in the plane z = 0, normal +Z, u along +X, v along +Y.
MeshData make_plane(glm::vec2 tiles = {1.f, 1.f}, int subdivisions = 1);
// Unit sphere; u around +Z from +X (longitude), v from the north pole (+Z) to the south pole.
MeshData make_sphere(glm::vec2 tiles = {4.f, 2.f}, int segments = 64, int rings = 32);
// Open cylinder of radius 1 around +Z, z in [-1, 1]; u around the axis, v along +Z.
MeshData make_cylinder(glm::vec2 tiles = {6.f, 2.f}, int segments = 96, int stacks = 8);
// Torus around +Z with radii `major`, `minor`; u around the axis, v around the tube.
MeshData make_torus(glm::vec2 tiles = {8.f, 2.f}, int segments = 96, int sides = 32,
                    float major = 1.f, float minor = 0.4f);
// "plane" | "sphere" | "cylinder" | "torus" with `tiles` (or, for (0, 0), each one's default
// tiling); nullopt for any other name (OBJ files: lvst/gl_tools/obj_mesh.hpp).
std::optional<MeshData> make_primitive_mesh(std::string_view name, glm::vec2 tiles = {0.f, 0.f});

// Per-vertex tangents from positions, normals and uvs (per-triangle dP/du, dP/dv accumulated,
// Gram-Schmidt against N, handedness from dP/dv). Vertices without a usable gradient get any
// unit vector perpendicular to N.
void compute_tangents(MeshData& mesh);

// The side of one texture tile in object units, sqrt(surface area / uv area): converts texel
// heights into offsets along the normal (object units per texel = this / material width).
float object_units_per_tile(const MeshData& mesh);

// Centre and radius of the bounding sphere of the vertices (for framing a camera).
glm::vec4 bounding_sphere(const MeshData& mesh);

// One fin vertex: a point of the base surface, its normal and (x: coordinate along the slice
// in tiles, y: 0 bottom / 1 top, z: slice index in the fin slice array, w: 0).
struct FinVertex {
    glm::vec3 position{0.f};
    glm::vec3 normal{0.f, 0.f, 1.f};
    glm::vec4 fin{0.f};
};
struct FinGeometry {
    std::vector<FinVertex> vertices;
    std::vector<std::uint32_t> indices;
};

// One quad per distinct mesh edge (edges shared by two triangles, including across uv seams,
// count once), standing on the edge and spanning y = 0..1 along the normal. An edge that runs
// mostly along u (in texels: |du| * width >= |dv| * height) shows one of the
// `slices_per_axis` slices across rows (index floor(frac(v) * K)), otherwise one across columns
// (K + floor(frac(u) * K)); see fin_slices.hpp.
FinGeometry build_fins(const MeshData& mesh, int material_width, int material_height,
                       int slices_per_axis);

}  // namespace lvst::gl
