// The ground-truth ray tracer: ray/primitive intersection, traversal of the periodic uniform
// grid, procedural textures and shading (see groundtruth.hpp for the radiance convention).
//
// Cost structure: for a data set every view is traced once per pixel sample (the primary hits
// do not depend on the light), and every (view, light) pair costs one shading plus one shadow
// ray per sample. Shadow rays dominate, so they are any-hit, start at the surface and stop as
// soon as they rise above the scene's top.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

#include <lvst/io/parallel.hpp>
#include <lvst/runtime/brdf.hpp>
#include <lvst/runtime/error.hpp>
#include <lvst/runtime/sampling.hpp>

#include "groundtruth_scene.hpp"

namespace lvst::groundtruth {
namespace gt {
namespace {

inline float fade(float t) { return t * t * t * (t * (t * 6.f - 15.f) + 10.f); }
inline int wrap_mod(int i, int n) {
    const int r = i % n;
    return r < 0 ? r + n : r;
}
inline int floor_div(int i, int n) { return (i - wrap_mod(i, n)) / n; }

}  // namespace

float value_noise(glm::vec3 p, std::uint32_t seed, glm::ivec2 period) {
    const float fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
    const int ix = int(fx), iy = int(fy), iz = int(fz);
    const float ux = fade(p.x - fx), uy = fade(p.y - fy), uz = fade(p.z - fz);
    auto lattice = [&](int x, int y, int z) {
        if (period.x > 0) x = wrap_mod(x, period.x);
        if (period.y > 0) y = wrap_mod(y, period.y);
        return hash_unit(x, y, z, seed);
    };
    float c[2][2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) c[dz][dy][dx] = lattice(ix + dx, iy + dy, iz + dz);
    auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
    const float x00 = lerp(c[0][0][0], c[0][0][1], ux), x10 = lerp(c[0][1][0], c[0][1][1], ux);
    const float x01 = lerp(c[1][0][0], c[1][0][1], ux), x11 = lerp(c[1][1][0], c[1][1][1], ux);
    return lerp(lerp(x00, x10, uy), lerp(x01, x11, uy), uz);
}

float fbm(glm::vec3 p, std::uint32_t seed, int octaves, glm::ivec2 period) {
    float sum = 0.f, amp = 1.f, norm = 0.f;
    for (int o = 0; o < octaves; ++o) {
        sum += amp * value_noise(p, seed + std::uint32_t(o) * 7919u, period);
        norm += amp;
        amp *= 0.5f;
        p *= 2.f;
        period *= 2;
    }
    return sum / norm;
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kShadowOffset = 1e-3f;  // texels along the normal: clears the surface's own
                                        // rounding yet is far below any feature size

struct Ray {
    glm::vec3 o;
    glm::vec3 d;
    glm::vec3 inv_d;
};

Ray make_ray(const glm::vec3& o, const glm::vec3& d) {
    auto inv = [](float v) { return v != 0.f ? 1.f / v : (std::signbit(v) ? -kInf : kInf); };
    return {o, d, {inv(d.x), inv(d.y), inv(d.z)}};
}

// Slab test of the box [bmin, bmax] translated by `off` for the ray; true if [t0, t1] meets it.
inline bool box_overlaps(const Ray& r, const glm::vec3& off, const glm::vec3& bmin,
                         const glm::vec3& bmax, float t0, float t1) {
    for (int k = 0; k < 3; ++k) {
        const float o = r.o[k] - off[k];
        float ta = (bmin[k] - o) * r.inv_d[k];
        float tb = (bmax[k] - o) * r.inv_d[k];
        if (ta > tb) std::swap(ta, tb);
        // NaN (0 * inf on a slab plane) leaves the interval as it was.
        if (ta > t0) t0 = ta;
        if (tb < t1) t1 = tb;
        if (t0 > t1) return false;
    }
    return true;
}

// First entry t (> tmin) of the ray o + t d into the sphere (c, r); kInf if none.
inline float sphere_entry(const glm::vec3& o, const glm::vec3& d, const glm::vec3& c, float r,
                          float tmin) {
    const glm::vec3 oc = o - c;
    const float b = glm::dot(oc, d);
    const float cc = glm::dot(oc, oc) - r * r;
    const float h = b * b - cc;
    if (h < 0.f) return kInf;
    const float t = -b - std::sqrt(h);
    return t > tmin ? t : kInf;
}

// The capsule is the union of its cylinder body and two end spheres. Every end sphere lies
// inside the infinite cylinder, so (after Inigo Quilez's capsule intersector) a ray that misses
// the infinite cylinder misses the capsule, a cylinder entry within the segment is the capsule
// entry, and an entry beyond an end can only continue into that end's sphere. A ray starting
// inside the infinite cylinder (or running along the axis) enters through one of the spheres.
inline float capsule_entry(const glm::vec3& o, const glm::vec3& d, const Primitive& p, float tmin) {
    const glm::vec3 ba = p.b - p.a;
    const glm::vec3 oa = o - p.a;
    const float baba = glm::dot(ba, ba), bard = glm::dot(ba, d), baoa = glm::dot(ba, oa);
    const float rdoa = glm::dot(d, oa), oaoa = glm::dot(oa, oa);
    const float a = baba - bard * bard;
    if (a > 1e-7f * baba) {
        const float b = baba * rdoa - baoa * bard;
        const float c = baba * oaoa - baoa * baoa - p.radius * p.radius * baba;
        const float h = b * b - a * c;
        if (h < 0.f) return kInf;
        const float t = (-b - std::sqrt(h)) / a;
        if (t > tmin) {
            const float y = baoa + t * bard;
            if (y > 0.f && y < baba) return t;
            return sphere_entry(o, d, y <= 0.f ? p.a : p.b, p.radius, tmin);
        }
    }
    return std::min(sphere_entry(o, d, p.a, p.radius, tmin), sphere_entry(o, d, p.b, p.radius, tmin));
}

inline glm::vec3 rotate_to_local(const Primitive& p, const glm::vec3& v) {
    return {p.cos_rot * v.x + p.sin_rot * v.y, -p.sin_rot * v.x + p.cos_rot * v.y, v.z};
}
inline glm::vec3 rotate_to_world(const Primitive& p, const glm::vec3& v) {
    return {p.cos_rot * v.x - p.sin_rot * v.y, p.sin_rot * v.x + p.cos_rot * v.y, v.z};
}

inline float ellipsoid_entry(const glm::vec3& o, const glm::vec3& d, const Primitive& p,
                             float tmin) {
    const glm::vec3 lo = rotate_to_local(p, o - p.a) * p.inv_axes;
    const glm::vec3 ld = rotate_to_local(p, d) * p.inv_axes;
    const float a = glm::dot(ld, ld), b = glm::dot(lo, ld), c = glm::dot(lo, lo) - 1.f;
    const float h = b * b - a * c;
    if (h < 0.f) return kInf;
    const float t = (-b - std::sqrt(h)) / a;
    return t > tmin ? t : kInf;
}

inline float primitive_entry(const glm::vec3& o, const glm::vec3& d, const Primitive& p,
                             float tmin) {
    return p.shape == Shape::Capsule ? capsule_entry(o, d, p, tmin) : ellipsoid_entry(o, d, p, tmin);
}

// Outward unit normal at a point `q` on the primitive (canonical position).
glm::vec3 primitive_normal(const Primitive& p, const glm::vec3& q) {
    if (p.shape == Shape::Capsule) {
        const glm::vec3 ba = p.b - p.a;
        const float s = std::clamp(glm::dot(q - p.a, ba) / glm::dot(ba, ba), 0.f, 1.f);
        const glm::vec3 n = q - (p.a + s * ba);
        const float len = glm::length(n);
        return len > 0.f ? n / len : glm::vec3{0.f, 0.f, 1.f};
    }
    const glm::vec3 l = rotate_to_local(p, q - p.a) * (p.inv_axes * p.inv_axes);
    return glm::normalize(rotate_to_world(p, l));
}

struct Hit {
    float t = kInf;
    int prim = -1;         // >= 0: primitive index
    int plane = -1;        // >= 0: plane index
    glm::vec3 offset{0.f}; // translation of the primitive instance that was hit
};

bool plane_solid_at(const GroundTruthScene::Impl& s, const Plane& pl, float x, float y) {
    if (pl.hole.empty()) return true;
    const int ix = wrap_mod(int(std::floor(x + 0.5f)), s.width);
    const int iy = wrap_mod(int(std::floor(y + 0.5f)), s.height);
    return pl.hole[std::size_t(iy) * s.width + ix] == 0;
}

// Tests every cell entry along the ray's projection onto the xy plane, cell by cell in order of
// increasing t (2-D DDA over the unwrapped, periodically repeated grid), between t0 and t1.
// `visit(prim, offset)` returns true to stop at once; `cell_done(cell_exit_t)` after each cell
// returns true to stop there.
template <class Visit, class CellDone>
void traverse_grid(const GroundTruthScene::Impl& s, const Ray& r, float t0, float t1,
                   Visit&& visit, CellDone&& cell_done) {
    const Grid& g = s.grid;
    const float px = r.o.x + t0 * r.d.x, py = r.o.y + t0 * r.d.y;
    int ix = int(std::floor(px / g.cell_w)), iy = int(std::floor(py / g.cell_h));
    const int sx = r.d.x > 0.f ? 1 : -1, sy = r.d.y > 0.f ? 1 : -1;
    const bool move_x = r.d.x != 0.f, move_y = r.d.y != 0.f;
    auto next_boundary = [](int i, int step, float cell, float o, float inv_d) {
        const float edge = float(step > 0 ? i + 1 : i) * cell;
        return (edge - o) * inv_d;
    };
    float tx = move_x ? next_boundary(ix, sx, g.cell_w, r.o.x, r.inv_d.x) : kInf;
    float ty = move_y ? next_boundary(iy, sy, g.cell_h, r.o.y, r.inv_d.y) : kInf;
    const float dtx = move_x ? g.cell_w * std::abs(r.inv_d.x) : kInf;
    const float dty = move_y ? g.cell_h * std::abs(r.inv_d.y) : kInf;
    const float tile_w = float(s.width), tile_h = float(s.height);
    // Wrapped cell and tile offset, stepped along with (ix, iy) instead of divided each time.
    int wx = wrap_mod(ix, g.nx), wy = wrap_mod(iy, g.ny);
    float tile_x = float(floor_div(ix, g.nx)) * tile_w;
    float tile_y = float(floor_div(iy, g.ny)) * tile_h;
    float cell_enter = t0;
    for (int guard = 0; guard < 1 << 20; ++guard) {
        const float cell_exit = std::min({tx, ty, t1});
        const std::size_t cell = std::size_t(wy) * g.nx + wx;
        // Skip the cell when the ray passes above (or below) everything in it: shadow rays
        // soon rise above the nearby geometry, primary rays start above it.
        const float za = r.o.z + cell_enter * r.d.z, zb = r.o.z + cell_exit * r.d.z;
        const bool skip = std::min(za, zb) > g.cell_top[cell] || std::max(za, zb) < g.cell_bottom[cell];
        cell_enter = cell_exit;
        bool stop = false;
        const float zlo = std::min(za, zb), zhi = std::max(za, zb);
        for (std::uint32_t e = skip ? g.start[cell + 1] : g.start[cell]; e < g.start[cell + 1] && !stop; ++e) {
            const CellEntry& ce = g.entries[e];
            // The entry's own z range, kept in the cell so most rejections touch no primitive.
            if (ce.zmax < zlo || ce.zmin > zhi) continue;
            const glm::vec3 off{tile_x + ce.shift_x, tile_y + ce.shift_y, 0.f};
            stop = visit(ce.prim, off);
        }
        if (stop || cell_done(cell_exit) || cell_exit >= t1) return;
        if (tx < ty) {
            tx += dtx;
            wx += sx;
            if (wx == g.nx) wx = 0, tile_x += tile_w;
            if (wx < 0) wx = g.nx - 1, tile_x -= tile_w;
        } else {
            ty += dty;
            wy += sy;
            if (wy == g.ny) wy = 0, tile_y += tile_h;
            if (wy < 0) wy = g.ny - 1, tile_y -= tile_h;
        }
    }
}

// Every primitive instance whose box can meet the ray's xy extent over [t0, t1]: the reference
// the grid is checked against.
template <class Visit>
void traverse_all(const GroundTruthScene::Impl& s, const Ray& r, float t0, float t1,
                  Visit&& visit) {
    if (s.prims.empty()) return;
    glm::vec3 lo{kInf}, hi{-kInf};
    for (const Primitive& p : s.prims) {
        lo = glm::min(lo, p.bmin);
        hi = glm::max(hi, p.bmax);
    }
    const glm::vec3 a = r.o + t0 * r.d, b = r.o + t1 * r.d;
    const float xmin = std::min(a.x, b.x), xmax = std::max(a.x, b.x);
    const float ymin = std::min(a.y, b.y), ymax = std::max(a.y, b.y);
    const int kx0 = int(std::ceil((xmin - hi.x) / float(s.width))) - 1;
    const int kx1 = int(std::floor((xmax - lo.x) / float(s.width))) + 1;
    const int ky0 = int(std::ceil((ymin - hi.y) / float(s.height))) - 1;
    const int ky1 = int(std::floor((ymax - lo.y) / float(s.height))) + 1;
    for (int ky = ky0; ky <= ky1; ++ky)
        for (int kx = kx0; kx <= kx1; ++kx) {
            const glm::vec3 off{float(kx) * float(s.width), float(ky) * float(s.height), 0.f};
            for (std::uint32_t i = 0; i < s.prims.size(); ++i)
                if (visit(i, off)) return;
        }
}

// The t interval over which the ray is inside the slab [bottom, top] of the scene.
bool slab_interval(const GroundTruthScene::Impl& s, const Ray& r, float tmin, float& t0,
                   float& t1) {
    if (r.d.z == 0.f) {
        if (r.o.z < s.bottom || r.o.z > s.top) return false;
        t0 = tmin;
        t1 = tmin + 4.f * float(s.width + s.height);
        return true;
    }
    const float ta = (s.bottom - r.o.z) * r.inv_d.z, tb = (s.top - r.o.z) * r.inv_d.z;
    t0 = std::max(tmin, std::min(ta, tb));
    t1 = std::max(ta, tb);
    return t0 <= t1;
}

Hit closest_hit(const GroundTruthScene::Impl& s, const Ray& r, bool accelerate) {
    Hit hit;
    for (std::size_t i = 0; i < s.planes.size(); ++i) {
        const Plane& pl = s.planes[i];
        if (r.d.z == 0.f) continue;
        const float t = (pl.z - r.o.z) * r.inv_d.z;
        if (!(t > 0.f) || t >= hit.t) continue;
        const glm::vec3 p = r.o + t * r.d;
        if (!plane_solid_at(s, pl, p.x, p.y)) continue;
        hit.t = t;
        hit.plane = int(i);
    }
    float t0 = 0.f, t1 = 0.f;
    if (!slab_interval(s, r, 0.f, t0, t1)) return hit;
    t1 = std::min(t1, hit.t);
    auto visit = [&](std::uint32_t prim, const glm::vec3& off) {
        const Primitive& p = s.prims[prim];
        if (box_overlaps(r, off, p.bmin, p.bmax, t0, std::min(t1, hit.t))) {
            const float t = primitive_entry(r.o - off, r.d, p, 0.f);
            // Ties go to the lower index, so the result does not depend on the visiting order.
            if (t < hit.t || (t == hit.t && hit.prim >= 0 && int(prim) < hit.prim)) {
                hit.t = t;
                hit.prim = int(prim);
                hit.plane = -1;
                hit.offset = off;
            }
        }
        return false;
    };
    if (accelerate) {
        // Cells come in order of t: once the best hit lies before the end of the cell just
        // finished, no later cell can hold a closer one.
        traverse_grid(s, r, t0, t1, visit, [&](float cell_exit) { return hit.t <= cell_exit; });
    } else {
        traverse_all(s, r, t0, t1, visit);
    }
    return hit;
}

bool occluded(const GroundTruthScene::Impl& s, const Ray& r, bool accelerate) {
    if (r.d.z <= 1e-6f) return true;  // below the horizon the base plane blocks the light
    for (const Plane& pl : s.planes) {
        if (pl.z <= r.o.z) continue;
        const float t = (pl.z - r.o.z) * r.inv_d.z;
        const glm::vec3 p = r.o + t * r.d;
        if (plane_solid_at(s, pl, p.x, p.y)) return true;
    }
    float t0 = 0.f, t1 = 0.f;
    if (!slab_interval(s, r, 0.f, t0, t1)) return false;
    bool blocked = false;
    auto visit = [&](std::uint32_t prim, const glm::vec3& off) {
        const Primitive& p = s.prims[prim];
        if (box_overlaps(r, off, p.bmin, p.bmax, t0, t1) &&
            primitive_entry(r.o - off, r.d, p, 0.f) < t1)
            blocked = true;
        return blocked;
    };
    if (accelerate)
        traverse_grid(s, r, t0, t1, visit, [](float) { return false; });
    else
        traverse_all(s, r, t0, t1, visit);
    return blocked;
}

}  // namespace
}  // namespace gt

// ----- scene finalization -----

void GroundTruthScene::Impl::finalize() {
    using namespace gt;
    if (image_w <= 0 || image_h <= 0) {  // a tile: the image is one period
        image_w = width;
        image_h = height;
    }
    float lo = kInf, hi = -kInf;
    for (const Plane& pl : planes) {
        lo = std::min(lo, pl.z);
        hi = std::max(hi, pl.z);
    }
    for (Primitive& p : prims) {
        if (p.shape == Shape::Capsule) {
            p.bmin = glm::min(p.a, p.b) - glm::vec3{p.radius};
            p.bmax = glm::max(p.a, p.b) + glm::vec3{p.radius};
        } else {
            // Extent of a z-rotated ellipsoid: the semi-axes projected on x and y.
            const glm::vec3 ax = 1.f / p.inv_axes;
            const float ex = std::sqrt(ax.x * ax.x * p.cos_rot * p.cos_rot +
                                       ax.y * ax.y * p.sin_rot * p.sin_rot);
            const float ey = std::sqrt(ax.x * ax.x * p.sin_rot * p.sin_rot +
                                       ax.y * ax.y * p.cos_rot * p.cos_rot);
            p.bmin = p.a - glm::vec3{ex, ey, ax.z};
            p.bmax = p.a + glm::vec3{ex, ey, ax.z};
        }
        // A small margin keeps rays that graze a box edge from being culled by rounding.
        p.bmin -= glm::vec3{1e-3f};
        p.bmax += glm::vec3{1e-3f};
        lo = std::min(lo, p.bmin.z);
        hi = std::max(hi, p.bmax.z);
    }
    // The scene lies above its lowest opaque plane (the base); nothing below it is visible.
    float base = -kInf;
    for (const Plane& pl : planes)
        if (pl.hole.empty()) base = std::max(base, pl.z);
    bottom = std::isfinite(base) ? base : lo;
    top = hi;

    // Cells of about two texels: a few primitive references each for the presets (measured on
    // the carpet: one-texel cells are 5% slower, the extra steps cost more than they save).
    grid.nx = std::max(1, width / 2);
    grid.ny = std::max(1, height / 2);
    grid.cell_w = float(width) / float(grid.nx);
    grid.cell_h = float(height) / float(grid.ny);
    std::vector<std::uint32_t> counts(std::size_t(grid.nx) * grid.ny + 1, 0);
    auto for_each_cell = [&](const Primitive& p, auto&& fn) {
        const int i0 = int(std::floor(p.bmin.x / grid.cell_w));
        const int i1 = int(std::floor(p.bmax.x / grid.cell_w));
        const int j0 = int(std::floor(p.bmin.y / grid.cell_h));
        const int j1 = int(std::floor(p.bmax.y / grid.cell_h));
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) {
                const int wi = wrap_mod(i, grid.nx), wj = wrap_mod(j, grid.ny);
                // Seen from canonical cell (wi, wj), the instance sits one tile back per wrap.
                const float shx = -float(floor_div(i, grid.nx)) * float(width);
                const float shy = -float(floor_div(j, grid.ny)) * float(height);
                fn(std::size_t(wj) * grid.nx + wi, shx, shy);
            }
    };
    for (const Primitive& p : prims)
        for_each_cell(p, [&](std::size_t c, float, float) { ++counts[c + 1]; });
    for (std::size_t c = 1; c < counts.size(); ++c) counts[c] += counts[c - 1];
    grid.start = counts;
    grid.entries.assign(counts.back(), CellEntry{0, 0.f, 0.f, 0.f, 0.f});
    std::vector<std::uint32_t> fill(counts.begin(), counts.end() - 1);
    grid.cell_top.assign(counts.size() - 1, -kInf);
    grid.cell_bottom.assign(counts.size() - 1, kInf);
    for (std::uint32_t i = 0; i < prims.size(); ++i)
        for_each_cell(prims[i], [&](std::size_t c, float shx, float shy) {
            grid.entries[fill[c]++] = CellEntry{i, shx, shy, prims[i].bmin.z, prims[i].bmax.z};
            grid.cell_top[c] = std::max(grid.cell_top[c], prims[i].bmax.z);
            grid.cell_bottom[c] = std::min(grid.cell_bottom[c], prims[i].bmin.z);
        });
}

int GroundTruthScene::width() const { return impl_->image_w; }
int GroundTruthScene::height() const { return impl_->image_h; }
CaptureMode GroundTruthScene::capture() const { return impl_->capture; }
int GroundTruthScene::period_width() const { return impl_->width; }
int GroundTruthScene::period_height() const { return impl_->height; }
int GroundTruthScene::origin_x() const { return impl_->origin_x; }
int GroundTruthScene::origin_y() const { return impl_->origin_y; }
float GroundTruthScene::reach_theta() const { return impl_->reach_theta; }
std::string_view GroundTruthScene::preset_name() const { return impl_->preset; }
float GroundTruthScene::relief() const { return impl_->relief; }
float GroundTruthScene::top() const { return impl_->top; }
float GroundTruthScene::bottom() const { return impl_->bottom; }
std::size_t GroundTruthScene::primitive_count() const { return impl_->prims.size(); }
float GroundTruthScene::default_ambient() const { return impl_->ambient; }

void validate(const TraceOptions& options) {
    const int n = int(std::lround(std::sqrt(double(std::max(options.spp, 0)))));
    if (options.spp < 1 || n * n != options.spp || options.spp > 1024)
        throw InputError("--spp " + std::to_string(options.spp) +
                         (n * n == options.spp && options.spp > 1024
                              ? ": at most 1024 samples per pixel"
                              : ": expected a square number of samples per pixel from 1 to 1024 "
                                "(1, 4, 9, 16, ...)"));
    if (options.ambient && !(*options.ambient >= 0.f && std::isfinite(*options.ambient)))
        throw InputError("--ambient: expected a finite value >= 0");
}

namespace {
using namespace gt;

// Albedo of the surface at a hit; `q` is the position in the primitive's canonical frame (for
// planes: the world position, textures wrap with the tile).
glm::vec3 albedo(const GroundTruthScene::Impl& s, const SurfaceMaterial& m, const Primitive* prim,
                 const glm::vec3& q, const glm::vec3& n) {
    const glm::ivec2 tile{s.width, s.height};
    switch (m.texture) {
        case TextureKind::TexelGrid: {
            const BilinearFootprint f = bilinear_footprint(s.width, s.height, true, {q.x, q.y});
            const float* t = m.texels.data();
            glm::vec3 c{0.f};
            for (int k = 0; k < 3; ++k) {
                // The same nested lerps as the model's sample_plane().
                const float a = t[f.i00 * 3 + k], b = t[f.i10 * 3 + k];
                const float cc = t[f.i01 * 3 + k], d = t[f.i11 * 3 + k];
                const float top = a + f.fx * (b - a), bottom = cc + f.fx * (d - cc);
                c[k] = top + f.fy * (bottom - top);
            }
            return c;
        }
        case TextureKind::Backing: {
            // A coarse basket weave: `frequency` yarns per texel in each direction.
            const int nx = std::max(1, int(std::lround(s.width * m.frequency)));
            const int ny = std::max(1, int(std::lround(s.height * m.frequency)));
            const float u = q.x * float(nx) / float(s.width), v = q.y * float(ny) / float(s.height);
            const float cu = std::floor(u), cv = std::floor(v);
            const bool warp_up = (int(cu) + int(cv)) % 2 == 0;
            const float across = warp_up ? v - cv : u - cu;
            const float profile = std::sin(std::numbers::pi_v<float> * across);
            const float noise = fbm({u * 2.f, v * 2.f, 0.f}, m.seed, 2, {2 * nx, 2 * ny});
            const float mixv = std::clamp((warp_up ? 0.25f : 0.75f) + 0.25f * (noise - 0.5f), 0.f, 1.f);
            return glm::mix(m.color_a, m.color_b, mixv) * (0.6f + 0.4f * profile);
        }
        case TextureKind::Sand:
        case TextureKind::Felt: {
            const int cells = std::max(1, int(std::lround(s.width * m.frequency)));
            const float k = float(cells) / float(s.width);
            const int cy = std::max(1, int(std::lround(s.height * k)));
            const float ky = float(cy) / float(s.height);
            const glm::vec3 p{q.x * k, q.y * ky, 0.f};
            const float broad = fbm(p, m.seed, 4, {cells, cy});
            float c = broad;
            if (m.texture == TextureKind::Sand) {
                // Grains: per-grain brightness on a lattice four times finer.
                const float grain = value_noise(p * 4.f, m.seed + 101u, {4 * cells, 4 * cy});
                c = std::clamp(0.65f * broad + 0.35f * grain, 0.f, 1.f);
                c = c * c * (3.f - 2.f * c);
            }
            return glm::mix(m.color_a, m.color_b, c);
        }
        case TextureKind::Fibre: {
            // Darker toward the root (dye and dirt gather there), faint lengthwise streaks.
            const float along = std::clamp(q.z * m.frequency, 0.f, 1.f);
            const glm::vec3 axis = glm::normalize(prim->b - prim->a);
            const float around = std::atan2(n.y, n.x);
            const float streak = value_noise({around * 1.5f, glm::dot(q - prim->a, axis) * 0.4f,
                                              prim->tex_seed * 37.f},
                                             m.seed, {0, 0});
            const float shade = (0.45f + 0.55f * along) * (0.85f + 0.3f * streak);
            return prim->tint * m.color_a * shade;
        }
        case TextureKind::Stone: {
            const glm::vec3 l = rotate_to_local(*prim, q - prim->a) * m.frequency +
                                glm::vec3{prim->tex_seed * 17.f};
            const float mottle = fbm(l, m.seed, 3);
            const float speck = value_noise(l * 5.f, m.seed + 55u);
            glm::vec3 c = prim->tint * m.color_a * (0.65f + 0.6f * mottle);
            if (speck > 0.72f) c = glm::mix(c, m.color_b, std::min(1.f, (speck - 0.72f) * 6.f));
            return c;
        }
        case TextureKind::Thread: {
            // Plies twisted around the axis: helical stripes of pitch 1/frequency.
            const glm::vec3 axis = glm::normalize(prim->b - prim->a);
            const float along = prim->tex_u0 + glm::dot(q - prim->a, axis);
            glm::vec3 side = glm::cross(axis, glm::vec3{0.f, 0.f, 1.f});
            side = glm::length(side) > 1e-6f ? glm::normalize(side) : glm::vec3{1.f, 0.f, 0.f};
            const glm::vec3 up = glm::cross(side, axis);
            const float around = std::atan2(glm::dot(n, up), glm::dot(n, side));
            const float phase = 3.f * around + 2.f * std::numbers::pi_v<float> * along * m.frequency;
            const float stripe = 0.5f + 0.5f * std::cos(phase);
            return prim->tint * glm::mix(m.color_b, m.color_a, 0.35f + 0.65f * stripe);
        }
    }
    return m.color_a;
}

// What the primary ray of one pixel sample found; shared by all lights of a view.
struct PrimarySample {
    glm::vec3 p{0.f};   // world (unwrapped) hit position
    glm::vec3 n{0.f, 0.f, 1.f};
    glm::vec3 kd{0.f};
    glm::vec3 ks{0.f};
    float exponent = 1.f;
    bool hit = false;
};

PrimarySample trace_primary(const GroundTruthScene::Impl& s, glm::vec2 pos, const glm::vec3& wo,
                            bool accelerate) {
    // The camera ray meets z = 0 at `pos`; start it just above the top of the scene.
    const float start = std::max(s.top, 0.f) + 0.01f;
    const glm::vec3 base{pos.x, pos.y, 0.f};
    const float wz = std::max(wo.z, 1e-6f);
    const Ray r = make_ray(base + (start / wz) * wo, -wo);
    const Hit h = closest_hit(s, r, accelerate);
    PrimarySample out;
    if (!std::isfinite(h.t)) return out;
    out.hit = true;
    out.p = r.o + h.t * r.d;
    if (h.plane >= 0) {
        // Planes are hit from above at exactly their height (keeps the parallax exact).
        const Plane& pl = s.planes[std::size_t(h.plane)];
        out.p = base + (pl.z / wz) * wo;
        out.p.z = pl.z;
        const SurfaceMaterial& m = s.materials[pl.material];
        out.n = {0.f, 0.f, 1.f};
        out.kd = albedo(s, m, nullptr, out.p, out.n);
        out.ks = m.ks;
        out.exponent = m.exponent;
    } else {
        const Primitive& p = s.prims[std::size_t(h.prim)];
        const glm::vec3 q = out.p - h.offset;
        out.n = primitive_normal(p, q);
        const SurfaceMaterial& m = s.materials[p.material];
        out.kd = albedo(s, m, &p, q, out.n);
        out.ks = m.ks;
        out.exponent = m.exponent;
    }
    return out;
}

glm::vec3 shade(const GroundTruthScene::Impl& s, const PrimarySample& ps, const glm::vec3& wi,
                const glm::vec3& wo, bool shadows, float ambient, bool accelerate) {
    if (!ps.hit) return glm::vec3{0.f};
    glm::vec3 c = ambient * ps.kd;
    const float cos_i = glm::dot(ps.n, wi);
    if (cos_i <= 0.f) return c;
    if (shadows && occluded(s, make_ray(ps.p + kShadowOffset * ps.n, wi), accelerate)) return c;
    // Phong lobe about the mirror direction of wi == Lafortune C = (-1, -1, 1) in N's frame.
    const glm::vec3 mirror = 2.f * cos_i * ps.n - wi;
    const float lobe = lafortune_lobe_power(glm::dot(mirror, wo), ps.exponent);
    return c + (ps.kd + ps.ks * lobe) * cos_i;
}

glm::vec2 sample_offset(int x, int y, int i, int j, int n, std::uint64_t seed) {
    if (n == 1) return {0.f, 0.f};
    const auto sd = std::uint32_t(seed ^ (seed >> 32));
    const int k = j * n + i;
    const float jx = hash_unit(x, y, 2 * k, sd), jy = hash_unit(x, y, 2 * k + 1, sd);
    return {(float(i) + jx) / float(n) - 0.5f, (float(j) + jy) / float(n) - 0.5f};
}

// The camera rays of every pixel sample of the image (pixel-major, then strata). Pixel (x, y)
// of a window is the ray through scene position origin + (x, y); the jitter hashes the image
// pixel, so a tile (origin 0) renders exactly as before windows existed.
std::vector<PrimarySample> trace_primaries(const GroundTruthScene::Impl& s, const glm::vec3& wo,
                                           const TraceOptions& options, int threads) {
    const int w = s.image_w, h = s.image_h;
    const int n = int(std::lround(std::sqrt(double(options.spp))));
    const int spp = n * n;
    const float ox = float(s.origin_x), oy = float(s.origin_y);
    std::vector<PrimarySample> primary(std::size_t(w) * h * spp);
    parallel_for(std::size_t(h), threads, 1, [&](std::size_t y0, std::size_t y1) {
        for (std::size_t y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x)
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) {
                        const glm::vec2 off = sample_offset(x, int(y), i, j, n, options.seed);
                        primary[(y * w + x) * spp + j * n + i] =
                            trace_primary(s, {ox + float(x) + off.x, oy + float(y) + off.y}, wo,
                                          options.accelerate);
                    }
    });
    return primary;
}

}  // namespace

std::vector<glm::vec3> trace_camera_hits(const GroundTruthScene& scene, const glm::vec3& view,
                                         const TraceOptions& options, int threads) {
    validate(options);
    const GroundTruthScene::Impl& s = scene.impl();
    const auto primary = trace_primaries(s, glm::normalize(view), options, threads);
    const glm::vec3 origin{float(s.origin_x), float(s.origin_y), 0.f};
    std::vector<glm::vec3> hits(primary.size());
    for (std::size_t k = 0; k < primary.size(); ++k)
        hits[k] = primary[k].hit ? primary[k].p - origin
                                 : glm::vec3{std::numeric_limits<float>::quiet_NaN()};
    return hits;
}

std::vector<RgbImage> render_groundtruth_view(const GroundTruthScene& scene,
                                              const glm::vec3& view,
                                              std::span<const glm::vec3> lights,
                                              const TraceOptions& options, int threads,
                                              std::vector<float>* hit_heights) {
    validate(options);
    const glm::vec3 wo = glm::normalize(view);
    const GroundTruthScene::Impl& s = scene.impl();
    const int w = s.image_w, h = s.image_h;
    const int n = int(std::lround(std::sqrt(double(options.spp))));
    const int spp = n * n;
    const float ambient = options.ambient.value_or(s.ambient);

    const std::vector<PrimarySample> primary = trace_primaries(s, wo, options, threads);
    if (hit_heights) {
        hit_heights->resize(primary.size());
        for (std::size_t k = 0; k < primary.size(); ++k)
            (*hit_heights)[k] = primary[k].hit ? primary[k].p.z : std::numeric_limits<float>::quiet_NaN();
    }

    std::vector<RgbImage> images(lights.size(), RgbImage(w, h));
    const float inv_spp = 1.f / float(spp);
    // Whole images per chunk when there are enough of them, else rows.
    const std::size_t grain = lights.size() >= 4 ? std::size_t(h) : 1;
    parallel_for(lights.size() * std::size_t(h), threads, grain,
                 [&](std::size_t b, std::size_t e) {
                     for (std::size_t item = b; item < e; ++item) {
                         const std::size_t l = item / std::size_t(h);
                         const int y = int(item % std::size_t(h));
                         const glm::vec3 wi = glm::normalize(lights[l]);
                         for (int x = 0; x < w; ++x) {
                             glm::vec3 sum{0.f};
                             const PrimarySample* ps = &primary[(std::size_t(y) * w + x) * spp];
                             for (int k = 0; k < spp; ++k)
                                 sum += shade(s, ps[k], wi, wo, options.shadows, ambient,
                                              options.accelerate);
                             float* out = images[l].pixel(x, y);
                             out[0] = sum.x * inv_spp;
                             out[1] = sum.y * inv_spp;
                             out[2] = sum.z * inv_spp;
                         }
                     }
                 });
    return images;
}

RgbImage render_groundtruth(const GroundTruthScene& scene, const DirectionPair& dirs,
                            const TraceOptions& options, int threads) {
    const glm::vec3 wi = dirs.wi;
    auto images = render_groundtruth_view(scene, dirs.wo, {&wi, 1}, options, threads);
    return std::move(images.front());
}

}  // namespace lvst::groundtruth
