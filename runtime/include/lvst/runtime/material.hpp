#pragma once
// The LVST material: a stack of layers, each a set of per-texel parameter planes stored as
// structure-of-arrays (one float plane per parameter, row-major, width*height values), so that
// loops over texels vectorise and every plane exports straight to an image channel (docs/model.md,
// docs/format.md).
#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <lvst/runtime/texel_rect.hpp>

namespace lvst {

enum class BrdfModel { Diffuse, Lafortune };

// How a layer's attenuation a is read along a ray (docs/model.md gives the discrete reading).
//   Discrete: the paper's model, a layer is an infinitely thin sheet that transmits a along
//     every ray.
//   Slab: a layer stands for a slab as thick as the layer spacing with a the transmittance
//     along its normal, so a ray of polar angle theta (capped as the parallax is) crosses it
//     with a^(1/cos theta) (Beer-Lambert), along the view ray for compositing and along the
//     light ray for shadows. a is bilinearly sampled first, then raised to the power.
enum class Transmittance { Discrete, Slab };
std::string_view transmittance_name(Transmittance t);  // "discrete" | "slab"
std::optional<Transmittance> transmittance_from_name(std::string_view name);

// Parameter planes of a layer. The first kDiffuseChannelCount exist for every model; the
// Lafortune lobe adds the rest. Names are the OpenEXR channel names of the `.lvst` format.
enum class Channel : int {
    KdR, KdG, KdB,   // diffuse albedo (linear RGB)
    A,               // attenuation = transmittance: 1 transparent, 0 opaque
    Ld,              // diffuse radiance term (higher-order scattering), scalar
    Nx, Ny,          // unit normal; N.z = sqrt(1 - Nx^2 - Ny^2) > 0
    KsR, KsG, KsB,   // Lafortune specular albedo
    Cx, Cy, Cz,      // Lafortune diagonal lobe coefficients
    K,               // Lafortune exponent
};
inline constexpr int kChannelCount = 14;
inline constexpr int kDiffuseChannelCount = 7;

// Number of channels a layer of `model` stores.
constexpr int channel_count(BrdfModel model) {
    return model == BrdfModel::Lafortune ? kChannelCount : kDiffuseChannelCount;
}
// OpenEXR channel name, e.g. "Kd.R".
std::string_view channel_name(Channel c);
std::optional<Channel> channel_from_name(std::string_view name);
std::string_view brdf_model_name(BrdfModel model);  // "diffuse" | "lafortune"
std::optional<BrdfModel> brdf_model_from_name(std::string_view name);

// Default value of a channel in a freshly created layer: a fully transparent, grey, flat layer
// (Kd 0.5, a 1, Ld 0, N = +Z, Ks 0, C = (-1,-1,1) i.e. a mirror lobe, k 1).
float channel_default(Channel c);

struct Layer {
    float height = 0.f;  // in texel units along +Z; the reference plane is 0
    // The texels the planes hold, in window coordinates: the window itself for a tileable
    // material; for a capture window, the window grown by what the capture's rays saw of this
    // layer beyond it (it always contains the window).
    TexelRect extent;
    std::array<std::vector<float>, kChannelCount> planes;  // unused channels are empty; each
                                                           // holds extent.count() values, row-major
    std::size_t texel_count() const { return extent.count(); }

    std::span<float> plane(Channel c) { return planes[static_cast<int>(c)]; }
    std::span<const float> plane(Channel c) const { return planes[static_cast<int>(c)]; }
    bool has(Channel c) const { return !planes[static_cast<int>(c)].empty(); }
};

// How a material was made; stored in material.json, informational only.
struct FitInfo {
    std::string source;        // data set or tool that produced it
    double rmse = -1.0;        // linear RGB RMSE over the fit's samples (-1: unknown)
    double psnr_srgb = -1.0;   // PSNR in dB on 8-bit sRGB (-1: unknown)
    double seconds = -1.0;     // wall-clock time of the fit (-1: unknown)
    std::size_t samples = 0;   // BTF samples used
};

struct Material {
    int width = 0;   // the window: the capture's image size, or the tile
    int height = 0;
    bool tileable = false;      // sampling wraps; otherwise lookups outside a layer's extent clamp
                                // to its edge and are reported as invalid
    BrdfModel brdf = BrdfModel::Diffuse;
    Transmittance transmittance = Transmittance::Discrete;
    // Correlated shadowing (the hot spot): the light factor of a layer above a point, looked
    // up at y on its way to the light, given that the view ray passed the same layer at x,
    // is a(y) + rho (1 - a(y)) with rho = max(0, 1 - |x - y| / r) (r in texels, a material
    // constant). 0: independent lookups, the paper's model.
    float shadow_correlation = 0.f;
    // Particle phase: the share w of every layer's diffuse reflection that scatters as a cloud
    // of diffuse spheres, Kd (Li_n + Ld) P(g) with P the Lambert-sphere phase function of the
    // angle g between wi and wo (1 at g = 0, backscattering), instead of f (Li_n + Ld) N.wi.
    // 0: the cosine law only, the paper's model.
    float phase_weight = 0.f;
    // Visible normals: within a texel the surface has facets whose slopes vary with variance
    // `slope_variance` (a material constant, in slope units squared). A view sees each facet
    // in proportion to its projected area, so the facets it sees lean towards it: their mean
    // slope is the texel's slope plus slope_variance * t(wo) (t the capped parallax per unit
    // height), and that mean normal is the one the layer is shaded with (visible_normal()).
    // It matters at grazing views, where t(wo) is long: lit flanks brighten when the light is
    // on the viewer's side and the flanks turned from it darken when it is behind the sample.
    // 0: one normal for every view, the paper's model.
    float slope_variance = 0.f;
    std::vector<Layer> layers;  // layers[0] is the top layer (n = 1); heights strictly decrease
    // Where a mesh's surface lies in the stack, in the heights' units (texels above the
    // capture's reference plane); unset: the bottom layer (see mesh_surface_height()).
    std::optional<float> surface_height;
    FitInfo fit;

    // Texels of the window (each layer holds at least these; see Layer::texel_count()).
    std::size_t texel_count() const { return static_cast<std::size_t>(width) * height; }
    TexelRect window() const { return {0, 0, width, height}; }
    int layer_count() const { return static_cast<int>(layers.size()); }
    int channels() const { return channel_count(brdf); }
    // Texels held over all layers, and the floats stored for them (storage figures).
    std::size_t stored_texels() const;
    std::size_t stored_floats() const { return stored_texels() * static_cast<std::size_t>(channels()); }
    // True when some layer holds texels beyond the window.
    bool extends_beyond_window() const;

    // A material with `heights.size()` layers (top first), every plane filled with
    // channel_default() except the bottom layer, which is made opaque (a = 0). Every layer
    // holds the window, or the given extents (one per layer, each containing the window;
    // a tileable material's extents must be its window).
    static Material create(int width, int height, BrdfModel brdf, std::span<const float> heights,
                           bool tileable, std::span<const TexelRect> extents = {});
};

// The height at which renderers put the mesh surface: Material::surface_height if set, else
// the bottom layer's height, so that the whole volume stands on the mesh. Heights are
// measured from the plane the capture was rectified to (a fitted weave may lie 8-10 texels
// above it); drawing them from the mesh instead would shift every lookup by that much.
float mesh_surface_height(const Material& m);

// The same material with every layer cut to the window (what synthesis and tiling use: the
// region every layer holds).
Material crop_to_window(const Material& m);

// The first way the material breaks the model's invariants, in words ("layer 2: channel a
// holds a non-finite value"), or an empty string when it keeps them all: sizes, extents
// (containing the window; equal to it when tileable), plane lengths, heights not strictly
// decreasing, a out of [0, 1], bottom layer not opaque, non-finite values, |N.xy| > 1.
// Never throws (beyond std::bad_alloc for the message).
std::string material_problem(const Material& m);

// Throws InputError "<what>: <material_problem(m)>" when the material breaks an invariant.
void validate(const Material& m, const std::string& what);

// Rounds every parameter to the nearest half float, as stored in `.lvst` files.
void quantize_to_half(Material& m);

}  // namespace lvst
