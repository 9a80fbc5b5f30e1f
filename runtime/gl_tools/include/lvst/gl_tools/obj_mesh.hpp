#pragma once
// Meshes from files, for the project's tools: Wavefront OBJ through tinyobjloader.
#include <filesystem>
#include <string_view>

#include <glm/vec2.hpp>

#include <lvst/runtime/gl/mesh.hpp>

namespace lvst::gl {

// A Wavefront OBJ, texture coordinates scaled by `tiles`; normals are computed when the file
// has none, tangents always. Throws InputError naming the file when it cannot be read, has no
// triangles or no texture coordinates.
MeshData load_obj(const std::filesystem::path& file, glm::vec2 tiles = {1.f, 1.f});

// make_primitive_mesh() for "plane" | "sphere" | "cylinder" | "torus", else a path to an .obj;
// `tiles` = (0, 0) keeps each one's default tiling. Throws InputError for anything else.
MeshData make_named_mesh(std::string_view name_or_path, glm::vec2 tiles = {0.f, 0.f});

}  // namespace lvst::gl
