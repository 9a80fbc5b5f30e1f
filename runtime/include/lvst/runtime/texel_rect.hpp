#pragma once
// A rectangle of texels in the material's window coordinates (texel (x, y) has its centre at
// position (x, y); the window is [0, width) x [0, height)). A layer of a material that is not
// tileable holds the texels its rays meet beyond the window too (docs/model.md, "Layers beyond
// the window"), so its rectangle may start at negative coordinates; it always contains the window.
#include <cstddef>

namespace lvst {

struct TexelRect {
    int x = 0, y = 0;           // the first texel held (top-left)
    int width = 0, height = 0;  // texels along x and y

    int x_end() const { return x + width; }  // one past the last column
    int y_end() const { return y + height; }
    std::size_t count() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
    bool empty() const { return width <= 0 || height <= 0; }
    bool contains(int tx, int ty) const { return tx >= x && ty >= y && tx < x_end() && ty < y_end(); }
    bool contains(const TexelRect& r) const {
        return r.x >= x && r.y >= y && r.x_end() <= x_end() && r.y_end() <= y_end();
    }
    // Row-major index of texel (tx, ty), which must lie inside.
    std::size_t index(int tx, int ty) const {
        return static_cast<std::size_t>(ty - y) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(tx - x);
    }
    friend bool operator==(const TexelRect&, const TexelRect&) = default;
};

// The smallest rectangle that contains both.
inline TexelRect bounding_union(const TexelRect& a, const TexelRect& b) {
    const int x0 = a.x < b.x ? a.x : b.x, y0 = a.y < b.y ? a.y : b.y;
    const int x1 = a.x_end() > b.x_end() ? a.x_end() : b.x_end();
    const int y1 = a.y_end() > b.y_end() ? a.y_end() : b.y_end();
    return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace lvst
