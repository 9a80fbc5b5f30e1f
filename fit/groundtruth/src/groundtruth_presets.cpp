// The ground-truth presets: procedural 3-D materials built from capsules, ellipsoids and planes
// over one periodic tile, and the two test scenes the LVST model represents exactly.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include <lvst/runtime/error.hpp>

#include "groundtruth_scene.hpp"

namespace lvst::groundtruth {
namespace {

using namespace gt;
constexpr float kPi = std::numbers::pi_v<float>;

constexpr std::array<PresetInfo, 7> kPresets{{
    {GroundTruthPreset::Carpet, "carpet",
     "tufts of tilted, bent fibres on a woven backing; --height pile height (6), --thickness "
     "fibre radius (0.5), --scale tuft spacing (5)",
     false},
    {GroundTruthPreset::Pebbles, "pebbles",
     "stones of varied size and height on sand; --height tallest stone (5), --scale mean stone "
     "radius (4)",
     false},
    {GroundTruthPreset::Weave, "weave",
     "plain weave of round twisted threads with gaps down to a felt base; --height gap below the "
     "threads (1), --thickness thread radius (0.3 x spacing), --scale thread spacing (8)",
     false},
    {GroundTruthPreset::Pile, "pile",
     "deep pile of thin, slightly tilted and bent fibres, ground seen only in gaps; --height "
     "fibre length (window / 4), --thickness fibre radius (0.4), --scale root spacing (1.25)",
     false},
    {GroundTruthPreset::Stalks, "stalks",
     "stalks with ellipsoid caps (mushrooms, moss sporophytes) of varied height over moss; "
     "--height tallest cap (window / 4), --thickness stalk radius (0.45), --scale stalk "
     "spacing (5)",
     false},
    {GroundTruthPreset::Plane, "plane",
     "test scene: one opaque plane with a random texel-grid texture; --height its height (2)",
     true},
    {GroundTruthPreset::Holes, "holes",
     "test scene: a plane with square holes over a second plane; --height top plane (2), "
     "--thickness gap between the planes (3), --scale hole size in texels (4)",
     true},
}};

std::string num(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(v));
    return buf;
}

void check_positive(const std::optional<float>& v, const char* option, float max_value) {
    if (v && !(std::isfinite(*v) && *v > 0.f && *v <= max_value))
        throw InputError(std::string(option) + " " + num(*v) + ": expected a value in (0, " +
                         num(max_value) + "]");
}
void reject(const std::optional<float>& v, const char* option, std::string_view preset) {
    if (v) throw InputError(std::string(option) + ": not used by preset '" + std::string(preset) + "'");
}

std::uint16_t add_material(GroundTruthScene::Impl& s, SurfaceMaterial m) {
    s.materials.push_back(std::move(m));
    return std::uint16_t(s.materials.size() - 1);
}

Primitive capsule(glm::vec3 a, glm::vec3 b, float r, std::uint16_t mat) {
    Primitive p;
    p.shape = Shape::Capsule;
    p.a = a;
    p.b = b;
    p.radius = r;
    p.material = mat;
    return p;
}

// Shortest periodic distance between two points of the tile.
float periodic_distance(glm::vec2 a, glm::vec2 b, float w, float h) {
    float dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
    dx = std::min(dx, w - dx);
    dy = std::min(dy, h - dy);
    return std::sqrt(dx * dx + dy * dy);
}

// ----- carpet -----
void build_carpet(GroundTruthScene::Impl& s, const SceneOptions& o) {
    const float pile = o.relief.value_or(6.f);
    const float radius = o.thickness.value_or(0.5f);
    const float spacing = o.scale.value_or(5.f);
    Rng rng(o.seed * 0x1234567ull + 11);
    s.ambient = 0.04f;

    SurfaceMaterial backing;
    backing.texture = TextureKind::Backing;
    backing.color_a = {0.32f, 0.27f, 0.2f};
    backing.color_b = {0.16f, 0.13f, 0.1f};
    backing.ks = glm::vec3{0.02f};
    backing.exponent = 4.f;
    backing.frequency = 0.5f;
    backing.seed = std::uint32_t(o.seed * 31 + 1);
    const auto base_mat = add_material(s, backing);
    s.planes.push_back({0.f, base_mat, {}});

    // Wool: a broad, dim sheen.
    SurfaceMaterial wool;
    wool.texture = TextureKind::Fibre;
    wool.color_a = glm::vec3{1.f};
    wool.ks = glm::vec3{0.12f};
    wool.exponent = 12.f;
    wool.frequency = 1.f / pile;
    wool.seed = std::uint32_t(o.seed * 31 + 2);
    const auto fibre_mat = add_material(s, wool);

    // A carpet pattern: tuft colours from a palette laid out as diamonds over the tuft grid.
    const std::array<glm::vec3, 4> palette{{{0.5f, 0.07f, 0.06f},
                                            {0.78f, 0.7f, 0.5f},
                                            {0.09f, 0.12f, 0.35f},
                                            {0.62f, 0.42f, 0.1f}}};
    const int nx = std::max(1, int(std::lround(float(s.width) / spacing)));
    const int ny = std::max(1, int(std::lround(float(s.height) / spacing)));
    const float cw = float(s.width) / float(nx), ch = float(s.height) / float(ny);
    for (int ty = 0; ty < ny; ++ty)
        for (int tx = 0; tx < nx; ++tx) {
            const glm::vec2 centre{(float(tx) + 0.5f + rng.uniform(-0.2f, 0.2f)) * cw,
                                   (float(ty) + 0.5f + rng.uniform(-0.2f, 0.2f)) * ch};
            const int dx = std::min(tx, nx - tx), dy = std::min(ty, ny - ty);  // periodic diamond
            const glm::vec3 tuft_color = palette[std::size_t((dx + dy) / 2 % 4)];
            const int fibres = rng.integer(12, 17);
            const float splay = rng.uniform(0.15f, 0.35f);  // radians of outward tilt
            for (int f = 0; f < fibres; ++f) {
                const float ang = 2.f * kPi * (float(f) + rng.uniform()) / float(fibres);
                const glm::vec2 dir{std::cos(ang), std::sin(ang)};
                const float root_r = rng.uniform(0.f, 0.9f) * radius * 1.5f;
                const float len = pile * rng.uniform(0.78f, 1.f);
                const float tilt = splay * rng.uniform(0.6f, 1.4f);
                const float bend = rng.uniform(0.1f, 0.35f);  // extra tilt of the upper half
                const glm::vec3 root{centre + dir * root_r, 0.f};
                const glm::vec3 mid = root + glm::vec3{dir * std::sin(tilt), std::cos(tilt)} * (0.5f * len);
                const glm::vec3 tip = mid + glm::vec3{dir * std::sin(tilt + bend), std::cos(tilt + bend)} *
                                                (0.5f * len - radius);
                const glm::vec3 tint = tuft_color * rng.uniform(0.85f, 1.15f);
                const float seed = rng.uniform();
                for (const auto& [a, b] : {std::pair{root, mid}, std::pair{mid, tip}}) {
                    Primitive p = capsule(a, b, radius, fibre_mat);
                    p.tint = tint;
                    p.tex_seed = seed;
                    s.prims.push_back(p);
                }
            }
        }
}

// ----- pebbles -----
// `window_area`: the image's area in texels; a window's larger sample gets proportionally more
// placement attempts, so stones are as dense as on a tile of the image size.
void build_pebbles(GroundTruthScene::Impl& s, const SceneOptions& o, double window_area) {
    reject(o.thickness, "--thickness", "pebbles");
    const float tallest = o.relief.value_or(5.f);
    const float mean_r = o.scale.value_or(4.f);
    Rng rng(o.seed * 0x9876543ull + 23);
    s.ambient = 0.04f;

    SurfaceMaterial sand;
    sand.texture = TextureKind::Sand;
    sand.color_a = {0.42f, 0.36f, 0.27f};
    sand.color_b = {0.66f, 0.58f, 0.45f};
    sand.ks = glm::vec3{0.03f};
    sand.exponent = 8.f;
    sand.frequency = 0.25f;
    sand.seed = std::uint32_t(o.seed * 31 + 3);
    s.planes.push_back({0.f, add_material(s, sand), {}});

    // Polished, slightly wet stones: a moderately sharp highlight.
    SurfaceMaterial stone;
    stone.texture = TextureKind::Stone;
    stone.color_a = glm::vec3{1.f};
    stone.color_b = {0.9f, 0.88f, 0.82f};
    stone.ks = glm::vec3{0.25f};
    stone.exponent = 35.f;
    stone.frequency = 0.6f;
    stone.seed = std::uint32_t(o.seed * 31 + 4);
    const auto stone_mat = add_material(s, stone);

    const std::array<glm::vec3, 5> colours{{{0.45f, 0.44f, 0.42f},
                                            {0.52f, 0.38f, 0.26f},
                                            {0.6f, 0.3f, 0.22f},
                                            {0.7f, 0.66f, 0.58f},
                                            {0.25f, 0.26f, 0.28f}}};
    struct Placed {
        glm::vec2 c;
        float r;
    };
    std::vector<Placed> placed;
    const int attempts =
        int(std::lround(4000.0 * double(s.width) * double(s.height) / window_area));
    for (int k = 0; k < attempts; ++k) {
        const glm::vec2 c{rng.uniform() * float(s.width), rng.uniform() * float(s.height)};
        const float a = mean_r * rng.uniform(0.55f, 1.4f);
        const float b = a * rng.uniform(0.6f, 1.f);
        const float rot = rng.uniform(0.f, kPi);
        const float height = tallest * rng.uniform(0.35f, 1.f);
        const float sink = rng.uniform(0.05f, 0.3f);  // fraction of the stone below the sand
        const int colour = rng.integer(0, int(colours.size()) - 1);
        const float tint_var = rng.uniform(0.85f, 1.15f);
        const float seed = rng.uniform();
        // Stones may touch but not overlap much (a stone on top of another would float).
        bool free = true;
        for (const Placed& p : placed)
            if (periodic_distance(c, p.c, float(s.width), float(s.height)) < 0.85f * (a + p.r)) {
                free = false;
                break;
            }
        if (!free) continue;
        placed.push_back({c, a});
        Primitive p;
        p.shape = Shape::Ellipsoid;
        p.material = stone_mat;
        const float c_axis = height / (1.f - sink);
        p.a = {c.x, c.y, height - c_axis};
        p.inv_axes = {1.f / a, 1.f / b, 1.f / c_axis};
        p.cos_rot = std::cos(rot);
        p.sin_rot = std::sin(rot);
        p.tint = colours[std::size_t(colour)] * tint_var;
        p.tex_seed = seed;
        s.prims.push_back(p);
    }
}

// ----- weave -----
void build_weave(GroundTruthScene::Impl& s, const SceneOptions& o) {
    const float gap = o.relief.value_or(1.f);
    const float spacing = o.scale.value_or(8.f);
    const float radius = o.thickness.value_or(0.3f * spacing);
    if (radius >= 0.5f * spacing)
        throw InputError("--thickness " + num(radius) +
                         ": threads must be thinner than half the spacing (--scale) to leave gaps");
    Rng rng(o.seed * 0x5555555ull + 37);
    s.ambient = 0.04f;

    SurfaceMaterial felt;
    felt.texture = TextureKind::Felt;
    felt.color_a = {0.25f, 0.07f, 0.05f};
    felt.color_b = {0.45f, 0.16f, 0.1f};
    felt.ks = glm::vec3{0.02f};
    felt.exponent = 4.f;
    felt.frequency = 0.125f;
    felt.seed = std::uint32_t(o.seed * 31 + 5);
    s.planes.push_back({0.f, add_material(s, felt), {}});

    // Silk-like threads: a strong, fairly sharp sheen.
    SurfaceMaterial warp;
    warp.texture = TextureKind::Thread;
    warp.color_a = {0.8f, 0.62f, 0.22f};
    warp.color_b = {0.45f, 0.32f, 0.1f};
    warp.ks = glm::vec3{0.35f};
    warp.exponent = 25.f;
    warp.frequency = 1.f / (1.5f * spacing);
    warp.seed = std::uint32_t(o.seed * 31 + 6);
    const auto warp_mat = add_material(s, warp);
    SurfaceMaterial weft = warp;
    weft.color_a = {0.2f, 0.36f, 0.62f};
    weft.color_b = {0.08f, 0.14f, 0.3f};
    const auto weft_mat = add_material(s, weft);

    // Over/under alternation only tiles with an even number of threads each way.
    auto even_count = [&](int size) { return std::max(2, 2 * int(std::lround(float(size) / (2.f * spacing)))); };
    const int n_warp = even_count(s.height);  // threads along x, stacked in y
    const int n_weft = even_count(s.width);   // threads along y, stacked in x
    const float py = float(s.height) / float(n_warp), px = float(s.width) / float(n_weft);
    // Threads just clear each other at a crossing: centre lines 2A apart with A a bit over r.
    const float amp = 1.03f * radius;
    const float zc = gap + radius + amp;

    auto add_thread = [&](bool along_x, int index, std::uint16_t mat) {
        const float length = along_x ? float(s.width) : float(s.height);
        const float pos = (float(index) + 0.5f) * (along_x ? py : px);
        const float pitch = along_x ? px : py;  // distance between crossings
        const float sign = (index % 2 == 0 ? 1.f : -1.f) * (along_x ? 1.f : -1.f);
        const int segments = std::max(8, int(std::ceil(length)));  // ~1 texel chords
        const glm::vec3 tint{rng.uniform(0.9f, 1.1f)};
        const float seed = rng.uniform();
        auto centre = [&](float u) {
            // Crossing k sits at u = (k + 0.5) pitch; over when (k + index) is even.
            const float z = zc + sign * amp * std::cos(kPi * (u - 0.5f * pitch) / pitch);
            return along_x ? glm::vec3{u, pos, z} : glm::vec3{pos, u, z};
        };
        float arc = 0.f;
        for (int k = 0; k < segments; ++k) {
            const glm::vec3 a = centre(length * float(k) / float(segments));
            const glm::vec3 b = centre(length * float(k + 1) / float(segments));
            Primitive p = capsule(a, b, radius, mat);
            p.tint = tint;
            p.tex_u0 = arc;
            p.tex_seed = seed;
            s.prims.push_back(p);
            arc += glm::length(b - a);
        }
    };
    for (int j = 0; j < n_warp; ++j) add_thread(true, j, warp_mat);
    for (int i = 0; i < n_weft; ++i) add_thread(false, i, weft_mat);
}

// A smooth field in [0, 1] over the scene with features about `feature` texels wide, periodic
// with the scene (lattice cells per period rounded to an integer).
struct PeriodicField {
    glm::vec2 k{1.f};
    glm::ivec2 cells{1};
    std::uint32_t seed = 0;
    PeriodicField(const GroundTruthScene::Impl& s, float feature, std::uint32_t sd) : seed(sd) {
        cells = {std::max(1, int(std::lround(float(s.width) / feature))),
                 std::max(1, int(std::lround(float(s.height) / feature)))};
        k = {float(cells.x) / float(s.width), float(cells.y) / float(s.height)};
    }
    float operator()(glm::vec2 q, int octaves = 2) const {
        return fbm({q.x * k.x, q.y * k.y, 0.f}, seed, octaves, cells);
    }
};

// Piecewise-linear walk through a palette by t in [0, 1].
glm::vec3 palette_at(std::span<const glm::vec3> palette, float t) {
    const float u = std::clamp(t, 0.f, 1.f) * float(palette.size() - 1);
    const std::size_t i = std::min(std::size_t(u), palette.size() - 2);
    return glm::mix(palette[i], palette[i + 1], u - float(i));
}

// Jittered-grid cell counts for a feature spacing, with a cap that keeps a mistyped --scale
// from asking for millions of primitives.
glm::ivec2 jittered_grid(const GroundTruthScene::Impl& s, float spacing, const char* what) {
    const int nx = std::max(1, int(std::lround(float(s.width) / spacing)));
    const int ny = std::max(1, int(std::lround(float(s.height) / spacing)));
    if (double(nx) * double(ny) > 2.0e6)
        throw InputError("--scale " + num(spacing) + ": " + std::to_string(nx) + "x" +
                         std::to_string(ny) + " " + what +
                         " over the sample is too many (at most 2 million); raise --scale");
    return {nx, ny};
}

// ----- pile -----
// Fur, velvet or deep shag: one thin fibre per cell of a jittered grid, leaning mostly along a
// slowly turning "lay" direction (as combed pile does) and bending further near the tip.
// Colours follow a smooth field through a palette, so neighbouring fibres match and patches
// differ; the Fibre texture darkens toward the root, where little light reaches anyway.
void build_pile(GroundTruthScene::Impl& s, const SceneOptions& o, float length) {
    const float radius = o.thickness.value_or(0.4f);
    const float spacing = o.scale.value_or(1.25f);
    Rng rng(o.seed * 0x2545f491ull + 41);
    s.ambient = 0.04f;

    SurfaceMaterial skin;
    skin.texture = TextureKind::Felt;
    skin.color_a = {0.09f, 0.06f, 0.04f};
    skin.color_b = {0.2f, 0.14f, 0.09f};
    skin.ks = glm::vec3{0.02f};
    skin.exponent = 4.f;
    skin.frequency = 0.25f;
    skin.seed = std::uint32_t(o.seed * 31 + 7);
    s.planes.push_back({0.f, add_material(s, skin), {}});

    SurfaceMaterial hair;
    hair.texture = TextureKind::Fibre;
    hair.color_a = glm::vec3{1.f};
    hair.ks = glm::vec3{0.1f};
    hair.exponent = 10.f;
    hair.frequency = 1.f / length;
    hair.seed = std::uint32_t(o.seed * 31 + 8);
    const auto hair_mat = add_material(s, hair);

    const std::array<glm::vec3, 5> palette{{{0.2f, 0.12f, 0.06f},
                                            {0.55f, 0.35f, 0.15f},
                                            {0.82f, 0.72f, 0.52f},
                                            {0.46f, 0.44f, 0.4f},
                                            {0.3f, 0.17f, 0.08f}}};
    const PeriodicField colour(s, 12.f, std::uint32_t(o.seed * 31 + 9));
    const PeriodicField lay(s, 24.f, std::uint32_t(o.seed * 31 + 10));
    const glm::ivec2 n = jittered_grid(s, spacing, "fibres");
    const float cw = float(s.width) / float(n.x), ch = float(s.height) / float(n.y);
    for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) {
            const glm::vec2 root2{(float(i) + rng.uniform(0.1f, 0.9f)) * cw,
                                  (float(j) + rng.uniform(0.1f, 0.9f)) * ch};
            const float len = length * rng.uniform(0.65f, 1.f);
            const float r = radius * rng.uniform(0.85f, 1.15f);
            const float tilt = rng.uniform(0.08f, 0.3f);  // radians from vertical
            const float bend = rng.uniform(0.05f, 0.3f);  // extra tilt of the upper half
            const float ang = 4.f * kPi * lay(root2) + rng.uniform(-0.6f, 0.6f);
            const glm::vec2 dir{std::cos(ang), std::sin(ang)};
            const glm::vec3 root{root2, 0.f};
            const glm::vec3 mid = root + glm::vec3{dir * std::sin(tilt), std::cos(tilt)} * (0.5f * len);
            const glm::vec3 tip = mid + glm::vec3{dir * std::sin(tilt + bend), std::cos(tilt + bend)} *
                                            std::max(0.5f * len - r, 0.f);
            const glm::vec3 tint = palette_at(palette, colour(root2) * 1.4f - 0.2f) *
                                   glm::vec3{rng.uniform(0.85f, 1.15f), rng.uniform(0.9f, 1.1f),
                                             rng.uniform(0.9f, 1.1f)} *
                                   rng.uniform(0.8f, 1.2f);
            const float seed = rng.uniform();
            for (const auto& [a, b] : {std::pair{root, mid}, std::pair{mid, tip}}) {
                Primitive p = capsule(a, b, r, hair_mat);
                p.tint = tint;
                p.tex_seed = seed;
                s.prims.push_back(p);
            }
        }
}

// ----- stalks -----
// One stalk per cell of a jittered grid over a mossy ground: mostly mushrooms (a flattened
// ellipsoid cap on a pale stalk) and, one in three, moss sporophytes (a thin dark seta topped by
// an upright capsule). Heights vary over [0.35, 1] x the tallest, so caps shade lower ones.
void build_stalks(GroundTruthScene::Impl& s, const SceneOptions& o, float tallest) {
    const float radius = o.thickness.value_or(0.45f);
    const float spacing = o.scale.value_or(5.f);
    Rng rng(o.seed * 0x7a3f1c9ull + 53);
    s.ambient = 0.04f;

    SurfaceMaterial moss;
    moss.texture = TextureKind::Sand;
    moss.color_a = {0.08f, 0.14f, 0.04f};
    moss.color_b = {0.3f, 0.4f, 0.12f};
    moss.ks = glm::vec3{0.02f};
    moss.exponent = 6.f;
    moss.frequency = 0.3f;
    moss.seed = std::uint32_t(o.seed * 31 + 11);
    s.planes.push_back({0.f, add_material(s, moss), {}});

    SurfaceMaterial stalk;
    stalk.texture = TextureKind::Fibre;  // darker toward the ground, faint streaks
    stalk.color_a = glm::vec3{1.f};
    stalk.ks = glm::vec3{0.05f};
    stalk.exponent = 8.f;
    stalk.frequency = 1.f / tallest;
    stalk.seed = std::uint32_t(o.seed * 31 + 12);
    const auto stalk_mat = add_material(s, stalk);

    SurfaceMaterial cap;
    cap.texture = TextureKind::Stone;  // mottled, with pale speckles (warts, spores)
    cap.color_a = glm::vec3{1.f};
    cap.color_b = {0.93f, 0.9f, 0.8f};
    cap.ks = glm::vec3{0.15f};
    cap.exponent = 20.f;
    cap.frequency = 0.5f;
    cap.seed = std::uint32_t(o.seed * 31 + 13);
    const auto cap_mat = add_material(s, cap);

    const std::array<glm::vec3, 5> mushrooms{{{0.6f, 0.22f, 0.1f},
                                              {0.75f, 0.5f, 0.2f},
                                              {0.35f, 0.22f, 0.12f},
                                              {0.85f, 0.78f, 0.6f},
                                              {0.55f, 0.12f, 0.08f}}};
    const glm::ivec2 n = jittered_grid(s, spacing, "stalks");
    const float cw = float(s.width) / float(n.x), ch = float(s.height) / float(n.y);
    for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) {
            const glm::vec3 root{(float(i) + rng.uniform(0.15f, 0.85f)) * cw,
                                 (float(j) + rng.uniform(0.15f, 0.85f)) * ch, 0.f};
            const bool sporophyte = rng.uniform() < 1.f / 3.f;
            const float top = tallest * rng.uniform(0.35f, 1.f);  // top of the cap
            float a = 0.f, c = 0.f, r = 0.f;                      // cap semi-axes, stalk radius
            if (sporophyte) {
                a = spacing * rng.uniform(0.1f, 0.16f);
                c = std::min(a * rng.uniform(1.5f, 2.5f), 0.3f * top);
                r = 0.6f * radius * rng.uniform(0.8f, 1.2f);
            } else {
                a = spacing * rng.uniform(0.28f, 0.45f);
                c = std::min(a * rng.uniform(0.3f, 0.6f), 0.4f * top);
                r = radius * rng.uniform(0.8f, 1.2f);
            }
            const float b_axis = a * rng.uniform(0.8f, 1.f);
            r = std::min(r, 0.8f * std::min(b_axis, c));  // the stalk ends inside its cap
            const float lean_x = rng.uniform(-0.12f, 0.12f), lean_y = rng.uniform(-0.12f, 0.12f);
            const float zc = top - c;
            const glm::vec3 head = root + glm::vec3{lean_x * zc, lean_y * zc, zc};
            const float rot = rng.uniform(0.f, kPi);
            const glm::vec3 cap_tint = sporophyte ? glm::vec3{0.35f, 0.16f, 0.08f} * rng.uniform(0.8f, 1.2f)
                                                  : mushrooms[std::size_t(rng.integer(0, 4))] *
                                                        rng.uniform(0.85f, 1.15f);
            const glm::vec3 stalk_tint = sporophyte ? glm::vec3{0.45f, 0.25f, 0.12f}
                                                    : glm::vec3{0.85f, 0.8f, 0.66f} * rng.uniform(0.8f, 1.1f);
            const float seed = rng.uniform();

            Primitive st = capsule(root, head, r, stalk_mat);
            st.tint = stalk_tint;
            st.tex_seed = seed;
            s.prims.push_back(st);
            Primitive e;
            e.shape = Shape::Ellipsoid;
            e.material = cap_mat;
            e.a = head;
            e.inv_axes = {1.f / a, 1.f / b_axis, 1.f / c};
            e.cos_rot = std::cos(rot);
            e.sin_rot = std::sin(rot);
            e.tint = cap_tint;
            e.tex_seed = seed;
            s.prims.push_back(e);
        }
}

// ----- test scenes -----
std::vector<float> random_texels(int w, int h, Rng& rng, float lo, float hi) {
    std::vector<float> t(std::size_t(w) * h * 3);
    for (float& v : t) v = rng.uniform(lo, hi);
    return t;
}

void check_size(int width, int height) {
    if (width < 1 || height < 1 || width > 8192 || height > 8192)
        throw InputError("--size " + std::to_string(width) + "x" + std::to_string(height) +
                         ": expected sizes in [1, 8192]");
}

// The planes of make_textured_plane / make_holed_planes over a period of width x height
// (checked by the callers); the scene is finalized by the caller.
std::shared_ptr<GroundTruthScene::Impl> textured_plane_impl(int width, int height, float z,
                                                            std::span<const float> kd_rgb,
                                                            glm::vec3 ks, float exponent) {
    auto s = std::make_shared<GroundTruthScene::Impl>();
    s->width = width;
    s->height = height;
    s->relief = z;
    SurfaceMaterial m;
    m.texture = TextureKind::TexelGrid;
    m.texels.assign(kd_rgb.begin(), kd_rgb.end());
    m.ks = ks;
    m.exponent = exponent;
    s->planes.push_back({z, add_material(*s, std::move(m)), {}});
    return s;
}

std::shared_ptr<GroundTruthScene::Impl> holed_planes_impl(int width, int height, float top_z,
                                                          std::span<const float> top_kd_rgb,
                                                          std::span<const std::uint8_t> hole,
                                                          float bottom_z,
                                                          std::span<const float> bottom_kd_rgb) {
    auto s = std::make_shared<GroundTruthScene::Impl>();
    s->width = width;
    s->height = height;
    s->relief = top_z;
    SurfaceMaterial top;
    top.texture = TextureKind::TexelGrid;
    top.texels.assign(top_kd_rgb.begin(), top_kd_rgb.end());
    SurfaceMaterial bottom = top;
    bottom.texels.assign(bottom_kd_rgb.begin(), bottom_kd_rgb.end());
    const auto tm = add_material(*s, std::move(top));
    const auto bm = add_material(*s, std::move(bottom));
    s->planes.push_back({top_z, tm, std::vector<std::uint8_t>(hole.begin(), hole.end())});
    s->planes.push_back({bottom_z, bm, {}});
    return s;
}

// The relief a preset uses when --height is not given. The deep presets scale it with the
// window, as real deep samples (fur, moss) are photographed with relief a sizeable part of
// the frame.
float default_relief(GroundTruthPreset preset, int width, int height) {
    switch (preset) {
        case GroundTruthPreset::Carpet: return 6.f;
        case GroundTruthPreset::Pebbles: return 5.f;
        case GroundTruthPreset::Weave: return 1.f;
        case GroundTruthPreset::Pile:
        case GroundTruthPreset::Stalks: return std::max(2.f, float(std::min(width, height)) / 4.f);
        case GroundTruthPreset::Plane:
        case GroundTruthPreset::Holes: return 2.f;
    }
    return 1.f;
}

// An upper bound of the highest point each preset builds (the scene's top, box margins
// included), known before building it: a window's period must be fixed first, and the top
// then only depends on the random draws inside these bounds.
float top_bound(GroundTruthPreset preset, const SceneOptions& o, float relief) {
    constexpr float slack = 0.01f;  // the 1e-3 box margins of finalize()
    switch (preset) {
        case GroundTruthPreset::Carpet: return relief + o.thickness.value_or(0.5f) + slack;
        case GroundTruthPreset::Pebbles: return relief + slack;
        case GroundTruthPreset::Weave: {
            const float spacing = o.scale.value_or(8.f);
            const float r = o.thickness.value_or(0.3f * spacing);
            return relief + 4.1f * r + slack;  // gap + r + 2 * 1.03 r + r
        }
        case GroundTruthPreset::Pile: return relief + 1.15f * o.thickness.value_or(0.4f) + slack;
        case GroundTruthPreset::Stalks: return relief + slack;
        case GroundTruthPreset::Plane: return relief;
        case GroundTruthPreset::Holes: return relief;
    }
    return relief;
}

}  // namespace

std::span<const PresetInfo> groundtruth_presets() { return kPresets; }

std::optional<GroundTruthPreset> groundtruth_preset_from_name(std::string_view name) {
    for (const PresetInfo& p : kPresets)
        if (p.name == name) return p.preset;
    return std::nullopt;
}

std::optional<CaptureMode> capture_mode_from_name(std::string_view name) {
    if (name == "tile") return CaptureMode::Tile;
    if (name == "window") return CaptureMode::Window;
    return std::nullopt;
}

std::string_view capture_mode_name(CaptureMode mode) {
    return mode == CaptureMode::Tile ? "tile" : "window";
}

GroundTruthScene make_textured_plane(int width, int height, float z, std::span<const float> kd_rgb,
                                     glm::vec3 ks, float exponent) {
    check_size(width, height);
    if (kd_rgb.size() != std::size_t(width) * height * 3)
        throw InputError("textured plane: texel grid has " + std::to_string(kd_rgb.size()) +
                         " values, expected width*height*3");
    auto s = textured_plane_impl(width, height, z, kd_rgb, ks, exponent);
    s->finalize();
    return GroundTruthScene(std::move(s));
}

GroundTruthScene make_holed_planes(int width, int height, float top_z,
                                   std::span<const float> top_kd_rgb,
                                   std::span<const std::uint8_t> hole, float bottom_z,
                                   std::span<const float> bottom_kd_rgb) {
    check_size(width, height);
    const std::size_t n = std::size_t(width) * height;
    if (top_kd_rgb.size() != n * 3 || bottom_kd_rgb.size() != n * 3 || hole.size() != n)
        throw InputError("holed planes: texel grids must have width*height(*3) values");
    if (!(bottom_z < top_z)) throw InputError("holed planes: the bottom plane must lie below the top one");
    auto s = holed_planes_impl(width, height, top_z, top_kd_rgb, hole, bottom_z, bottom_kd_rgb);
    s->finalize();
    return GroundTruthScene(std::move(s));
}

GroundTruthScene make_groundtruth_scene(GroundTruthPreset preset, const SceneOptions& o) {
    check_size(o.width, o.height);
    check_positive(o.thickness, "--thickness", 1000.f);
    check_positive(o.scale, "--scale", 1000.f);
    if (o.relief && !(std::isfinite(*o.relief) && std::abs(*o.relief) <= 1000.f))
        throw InputError("--height: expected a finite value in [-1000, 1000]");
    const bool test_scene = preset == GroundTruthPreset::Plane || preset == GroundTruthPreset::Holes;
    if (!test_scene && o.relief && !(*o.relief > 0.f))
        throw InputError("--height: expected a positive value");
    const bool window = o.capture == CaptureMode::Window;
    if (window && !(std::isfinite(o.max_theta_deg) && o.max_theta_deg >= 0.f && o.max_theta_deg < 90.f))
        throw InputError("window capture: the largest theta of the views and lights must be in "
                         "[0, 90) degrees, not " + num(o.max_theta_deg));
    const float relief = o.relief.value_or(default_relief(preset, o.width, o.height));

    // The period. A window's sample must not repeat within what any ray of the data set sees:
    // a camera ray meets height h at (x, y) + h t(wo) and its shadow ray climbs from there to
    // the top along t(wi), so both stay within (top + 2 max(0, -bottom)) tan(theta) of the
    // window (theta = the most oblique direction of the set, capped); three texels more cover
    // the pixel footprint and the jitter.
    int pw = o.width, ph = o.height, margin = 0;
    float reach_theta = 90.f;
    float bottom_bound = 0.f;  // lowest plane of each preset
    if (preset == GroundTruthPreset::Holes) bottom_bound = relief - o.thickness.value_or(3.f);
    if (preset == GroundTruthPreset::Plane) bottom_bound = relief;
    const float top = top_bound(preset, o, relief);
    if (window) {
        reach_theta = std::min(o.max_theta_deg, kMaxReachThetaDeg);
        const double reach = (std::max(top, 0.f) + 2.f * std::max(0.f, -bottom_bound)) *
                                 std::tan(double(reach_theta) * std::numbers::pi / 180.0) +
                             3.0;
        margin = int(std::ceil(reach));
        pw = o.width + 2 * margin;
        ph = o.height + 2 * margin;
        if (pw > 8192 || ph > 8192)
            throw InputError("--capture window: the sample around a " + std::to_string(o.width) +
                             "x" + std::to_string(o.height) + " window would be " +
                             std::to_string(pw) + "x" + std::to_string(ph) +
                             " texels (> 8192); lower --height or the theta limits");
    }
    SceneOptions po = o;  // the builders fill one period
    po.width = pw;
    po.height = ph;
    const double window_area = double(o.width) * double(o.height);

    std::shared_ptr<GroundTruthScene::Impl> s;
    if (preset == GroundTruthPreset::Plane) {
        reject(o.thickness, "--thickness", "plane");
        reject(o.scale, "--scale", "plane");
        Rng rng(o.seed * 0x2468aceull + 5);
        const auto kd = random_texels(pw, ph, rng, 0.05f, 0.9f);
        s = textured_plane_impl(pw, ph, relief, kd, glm::vec3{0.f}, 1.f);
    } else if (preset == GroundTruthPreset::Holes) {
        Rng rng(o.seed * 0x13579bdull + 7);
        const float gap = o.thickness.value_or(3.f);
        const int side = std::max(1, int(std::lround(o.scale.value_or(4.f))));
        const auto top_kd = random_texels(pw, ph, rng, 0.3f, 0.9f);
        const auto bottom_kd = random_texels(pw, ph, rng, 0.05f, 0.6f);
        // Square holes of `side` texels, every 2*side texels in both directions.
        std::vector<std::uint8_t> hole(std::size_t(pw) * ph, 0);
        for (int y = 0; y < ph; ++y)
            for (int x = 0; x < pw; ++x)
                hole[std::size_t(y) * pw + x] = (x % (2 * side) < side && y % (2 * side) < side) ? 1 : 0;
        s = holed_planes_impl(pw, ph, relief, top_kd, hole, relief - gap, bottom_kd);
    } else {
        s = std::make_shared<GroundTruthScene::Impl>();
        s->width = pw;
        s->height = ph;
        s->relief = relief;
        switch (preset) {
            case GroundTruthPreset::Carpet: build_carpet(*s, po); break;
            case GroundTruthPreset::Pebbles: build_pebbles(*s, po, window_area); break;
            case GroundTruthPreset::Weave: build_weave(*s, po); break;
            case GroundTruthPreset::Pile: build_pile(*s, po, relief); break;
            case GroundTruthPreset::Stalks: build_stalks(*s, po, relief); break;
            default: break;
        }
    }
    s->preset = std::string(groundtruth_presets()[std::size_t(preset)].name);
    s->capture = o.capture;
    s->reach_theta = reach_theta;
    s->image_w = o.width;
    s->image_h = o.height;
    // The window sits in the middle of its sample (any offset would do: the sample is periodic,
    // but not within the margin).
    s->origin_x = margin;
    s->origin_y = margin;
    s->finalize();
    if (window && s->top > top + 1e-4f)
        throw std::logic_error("groundtruth: preset '" + s->preset + "' rose to " + num(s->top) +
                               ", above the bound " + num(top) + " its window margin assumed");
    return GroundTruthScene(std::move(s));
}

}  // namespace lvst::groundtruth
