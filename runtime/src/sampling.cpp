#include <lvst/runtime/sampling.hpp>

namespace lvst {

namespace {
inline const float* plane_ptr(const Layer& layer, Channel c) {
    return layer.planes[static_cast<int>(c)].data();
}
}  // namespace

TexelParams sample_layer(const Layer& layer, BrdfModel model, const BilinearFootprint& f) {
    TexelParams p;
    p.kd = {sample_plane(plane_ptr(layer, Channel::KdR), f),
            sample_plane(plane_ptr(layer, Channel::KdG), f),
            sample_plane(plane_ptr(layer, Channel::KdB), f)};
    p.a = sample_plane(plane_ptr(layer, Channel::A), f);
    p.ld = sample_plane(plane_ptr(layer, Channel::Ld), f);
    p.nx = sample_plane(plane_ptr(layer, Channel::Nx), f);
    p.ny = sample_plane(plane_ptr(layer, Channel::Ny), f);
    if (model == BrdfModel::Lafortune) {
        p.ks = {sample_plane(plane_ptr(layer, Channel::KsR), f),
                sample_plane(plane_ptr(layer, Channel::KsG), f),
                sample_plane(plane_ptr(layer, Channel::KsB), f)};
        p.cx = sample_plane(plane_ptr(layer, Channel::Cx), f);
        p.cy = sample_plane(plane_ptr(layer, Channel::Cy), f);
        p.cz = sample_plane(plane_ptr(layer, Channel::Cz), f);
        p.k = sample_plane(plane_ptr(layer, Channel::K), f);
    }
    return p;
}

TexelParams texel_params(const Layer& layer, BrdfModel model, std::size_t t) {
    TexelParams p;
    p.kd = {plane_ptr(layer, Channel::KdR)[t], plane_ptr(layer, Channel::KdG)[t],
            plane_ptr(layer, Channel::KdB)[t]};
    p.a = plane_ptr(layer, Channel::A)[t];
    p.ld = plane_ptr(layer, Channel::Ld)[t];
    p.nx = plane_ptr(layer, Channel::Nx)[t];
    p.ny = plane_ptr(layer, Channel::Ny)[t];
    if (model == BrdfModel::Lafortune) {
        p.ks = {plane_ptr(layer, Channel::KsR)[t], plane_ptr(layer, Channel::KsG)[t],
                plane_ptr(layer, Channel::KsB)[t]};
        p.cx = plane_ptr(layer, Channel::Cx)[t];
        p.cy = plane_ptr(layer, Channel::Cy)[t];
        p.cz = plane_ptr(layer, Channel::Cz)[t];
        p.k = plane_ptr(layer, Channel::K)[t];
    }
    return p;
}

void set_texel_params(Layer& layer, BrdfModel model, std::size_t t, const TexelParams& p) {
    auto put = [&](Channel c, float v) { layer.planes[static_cast<int>(c)][t] = v; };
    put(Channel::KdR, p.kd.r);
    put(Channel::KdG, p.kd.g);
    put(Channel::KdB, p.kd.b);
    put(Channel::A, p.a);
    put(Channel::Ld, p.ld);
    put(Channel::Nx, p.nx);
    put(Channel::Ny, p.ny);
    if (model == BrdfModel::Lafortune) {
        put(Channel::KsR, p.ks.r);
        put(Channel::KsG, p.ks.g);
        put(Channel::KsB, p.ks.b);
        put(Channel::Cx, p.cx);
        put(Channel::Cy, p.cy);
        put(Channel::Cz, p.cz);
        put(Channel::K, p.k);
    }
}

}  // namespace lvst
