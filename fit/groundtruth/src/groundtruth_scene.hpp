#pragma once
// Internals of the ground-truth tracer: primitives, surface materials, the periodic uniform grid
// and the deterministic hash noise the procedural textures are made of. Private to lvst::fit.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <lvst/groundtruth/groundtruth.hpp>

namespace lvst::groundtruth::gt {

// ----- deterministic randomness (no std distributions: their output differs between
// standard libraries, and data sets must be identical everywhere for a seed) -----

inline std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

class Rng {
public:
    explicit Rng(std::uint64_t seed) : state_(seed) {}
    float uniform() { return float(splitmix64(state_) >> 40) * (1.f / 16777216.f); }  // [0, 1)
    float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }
    int integer(int lo, int hi_inclusive) {
        return lo + int(splitmix64(state_) % std::uint64_t(hi_inclusive - lo + 1));
    }

private:
    std::uint64_t state_;
};

inline std::uint32_t hash32(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}
inline float hash_unit(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
    std::uint32_t h = hash32(seed ^ 0x9e3779b9u);
    h = hash32(h ^ std::uint32_t(x));
    h = hash32(h ^ std::uint32_t(y));
    h = hash32(h ^ std::uint32_t(z));
    return float(h >> 8) * (1.f / 16777216.f);
}

// Value noise in [0, 1] on an integer lattice, smooth (quintic fade). Lattice indices wrap with
// `period` (x, y) when it is positive, so noise over a tile is tileable.
float value_noise(glm::vec3 p, std::uint32_t seed, glm::ivec2 period = {0, 0});
// Sum of `octaves` value noises, frequency doubling, amplitude halving; result in [0, 1].
float fbm(glm::vec3 p, std::uint32_t seed, int octaves, glm::ivec2 period = {0, 0});

// ----- scene description -----

enum class TextureKind : std::uint8_t {
    TexelGrid,  // bilinear interpolation (wrapping) of an explicit texel grid (test scenes)
    Backing,    // carpet backing: a coarse woven grid of two colours with noise
    Sand,       // fine grainy noise between two colours
    Felt,       // soft noise between two colours
    Fibre,      // colour darkening toward the root, with faint lengthwise streaks
    Stone,      // mottled noise and speckles in the stone's own frame
    Thread,     // twisted plies: helical stripes around the tube
};

struct SurfaceMaterial {
    TextureKind texture = TextureKind::TexelGrid;
    glm::vec3 color_a{0.5f};
    glm::vec3 color_b{0.5f};
    glm::vec3 ks{0.f};
    float exponent = 1.f;
    float frequency = 1.f;   // texture feature frequency (per texel) or lattice cells per tile
    std::uint32_t seed = 0;
    std::vector<float> texels;  // TexelGrid: width*height*3
};

enum class Shape : std::uint8_t { Capsule, Ellipsoid };

struct Primitive {
    Shape shape = Shape::Capsule;
    std::uint16_t material = 0;
    glm::vec3 a{0.f};        // capsule: axis start; ellipsoid: centre
    glm::vec3 b{0.f};        // capsule: axis end
    float radius = 1.f;      // capsule radius
    glm::vec3 inv_axes{1.f}; // ellipsoid: 1 / semi-axes (in its rotated frame)
    float cos_rot = 1.f, sin_rot = 0.f;  // ellipsoid: rotation about z
    glm::vec3 tint{1.f};     // per-primitive colour multiplier
    float tex_u0 = 0.f;      // texture parameter: arc length at `a` (threads), 0 otherwise
    float tex_seed = 0.f;    // per-primitive texture offset
    glm::vec3 bmin{0.f}, bmax{0.f};  // bounding box (canonical tile position)
};

struct Plane {
    float z = 0.f;
    std::uint16_t material = 0;
    std::vector<std::uint8_t> hole;  // empty: solid; else per texel, nearest texel decides
};

// One reference of the uniform grid: primitive `prim` translated by `shift` (a multiple of the
// tile size), so that primitives crossing the tile border appear in the cells they reach.
struct CellEntry {
    std::uint32_t prim;
    float shift_x, shift_y;
    float zmin, zmax;  // the primitive's z extent
};

struct Grid {
    int nx = 1, ny = 1;       // cells per tile
    float cell_w = 1.f, cell_h = 1.f;
    std::vector<std::uint32_t> start;  // nx*ny+1 offsets into entries
    std::vector<CellEntry> entries;
    std::vector<float> cell_top, cell_bottom;  // z extent of each cell's entries
};

}  // namespace lvst::groundtruth::gt

namespace lvst::groundtruth {

struct GroundTruthScene::Impl {
    // The scene's period: everything below (grid, textures, holes) repeats with it. For a tile
    // it is the image size; for a window it is larger than the image by the margin.
    int width = 0, height = 0;
    // The image (window) and where its texel (0, 0) sits in the scene; 0 = the period, origin 0.
    int image_w = 0, image_h = 0;
    int origin_x = 0, origin_y = 0;
    CaptureMode capture = CaptureMode::Tile;
    float reach_theta = 90.f;  // window: theta the margin was built for
    std::string preset;        // "" for the programmatic test scenes
    float relief = 0.f;        // the --height in effect
    float top = 0.f, bottom = 0.f;
    float ambient = 0.f;
    std::vector<gt::SurfaceMaterial> materials;
    std::vector<gt::Primitive> prims;
    std::vector<gt::Plane> planes;
    gt::Grid grid;

    // Computes bounding boxes, top/bottom and the grid; call once after filling the scene.
    void finalize();
};

}  // namespace lvst::groundtruth
