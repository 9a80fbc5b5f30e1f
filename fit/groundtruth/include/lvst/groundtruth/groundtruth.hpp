#pragma once
// Ground truth the toolkit makes for itself (SPEC §8): a small ray tracer of TRUE 3-D materials
// (fibres, stones, woven tubes over a textured base, with real parallax, occlusion and cast
// shadows), rectified to the reference plane exactly as SPEC §2 says. Its images are not made by
// the LVST model, so fitting them is a real test of the fitter; the test scenes `plane` and
// `holes` are exactly representable by the model and hold the two definitions together.
//
// Conventions (SPEC §1-2): heights in texel units along +Z, the reference plane is z = 0 (the
// base of every preset). Pixel (x, y) of a rectified image is the parallel-projection camera ray
// travelling along -wo that meets z = 0 at (x, y) (texel centres at integer positions); it
// crosses height h at (x, y) + h t(wo). Scenes are periodic in x and y with the period of the
// image size, so every data set is tileable.
//
// Radiance: Li = 1 and no 1/pi, the model's convention: a hit of albedo Kd, normal N, lit by wi
// gives Kd max(0, N.wi) (a Lambert plane of albedo Kd reproduces the model's diffuse layer), plus
// a specular Phong lobe Ks max(0, R(wi).wo)^k max(0, N.wi) (R = mirror about N; this equals the
// model's Lafortune lobe with C = (-1, -1, 1)), times the visibility of the light (shadow ray),
// plus an optional constant ambient Kd * ambient that stands in for interreflection.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/image.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/progress.hpp>

namespace lvst::groundtruth {

enum class GroundTruthPreset {
    Carpet,   // tufts of tilted, bent fibres (capsules) on a woven backing
    Pebbles,  // ellipsoidal stones of varied size and height on a sandy base
    Weave,    // plain weave of round threads, over/under, with gaps down to a felt base
    Plane,    // test scene: one opaque plane at a height, bilinear texel-grid texture
    Holes,    // test scene: a top plane with square holes over a bottom plane, both texel grids
};

struct PresetInfo {
    GroundTruthPreset preset;
    std::string_view name;
    std::string_view description;  // one line, including what --height/--thickness/--scale mean
    bool test_scene;               // exactly representable by the LVST model
};
// All presets, in a fixed order (materials first, then the test scenes).
std::span<const PresetInfo> groundtruth_presets();
std::optional<GroundTruthPreset> groundtruth_preset_from_name(std::string_view name);

// Geometry parameters; an empty optional takes the preset's default (see PresetInfo and
// docs/groundtruth.md). make_groundtruth_scene() throws InputError for values out of range and
// for a parameter the preset does not use.
struct SceneOptions {
    int width = 64;   // tile size = period of the scene, in texels
    int height = 64;
    std::uint64_t seed = 1;
    std::optional<float> relief;     // --height: pile height, tallest stone, gap, plane height
    std::optional<float> thickness;  // --thickness: fibre radius, thread radius, plane gap
    std::optional<float> scale;      // --scale: tuft spacing, stone radius, thread spacing, hole size
};

// An immutable traceable scene (geometry, textures, acceleration grid). Cheap to copy.
class GroundTruthScene {
public:
    struct Impl;

    int width() const;
    int height() const;
    float top() const;     // highest point of the geometry (z)
    float bottom() const;  // lowest opaque surface (z)
    std::size_t primitive_count() const;  // solid primitives, planes excluded
    float default_ambient() const;
    const Impl& impl() const { return *impl_; }

    explicit GroundTruthScene(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

private:
    std::shared_ptr<const Impl> impl_;
};

GroundTruthScene make_groundtruth_scene(GroundTruthPreset preset, const SceneOptions& options);

// One opaque plane at height `z` whose albedo is the bilinear interpolation (wrapping) of the
// texel grid `kd_rgb` (width*height*3 linear values, texel (x, y) at position (x, y)), with a
// uniform specular lobe (ks, exponent) -- the LVST layer with the same planes renders the same.
GroundTruthScene make_textured_plane(int width, int height, float z, std::span<const float> kd_rgb,
                                     glm::vec3 ks = glm::vec3{0.f}, float exponent = 1.f);

// Two opaque diffuse planes: the top one at `top_z` with holes where `hole[texel] != 0` (a point
// is in a hole when its NEAREST texel is, i.e. texel (x, y) covers [x-0.5, x+0.5) x [y-0.5, y+0.5)
// wrapping), the bottom one at `bottom_z < top_z`; albedos as in make_textured_plane().
GroundTruthScene make_holed_planes(int width, int height, float top_z,
                                   std::span<const float> top_kd_rgb,
                                   std::span<const std::uint8_t> hole, float bottom_z,
                                   std::span<const float> bottom_kd_rgb);

struct TraceOptions {
    // Samples per pixel: a square number n*n; the pixel footprint [x-1/2, x+1/2]^2 on the
    // reference plane is split into n x n strata, one sample in each (jittered by `seed` when
    // n > 1; spp = 1 is the exact pixel-centre ray the model evaluates).
    int spp = 4;
    std::uint64_t seed = 1;
    bool shadows = true;               // shadow rays toward wi
    std::optional<float> ambient;      // empty: the scene's default
    bool accelerate = true;            // uniform grid; false tests every primitive (a reference)
};
// Throws InputError when spp is not a positive square or ambient is negative/non-finite.
void validate(const TraceOptions& options);

// The rectified image of one direction pair (linear RGB, Li = 1).
RgbImage render_groundtruth(const GroundTruthScene& scene, const DirectionPair& dirs,
                            const TraceOptions& options, int threads = 1);

// The images of one view under many lights; the primary hits are traced once and shared.
std::vector<RgbImage> render_groundtruth_view(const GroundTruthScene& scene, const glm::vec3& wo,
                                              std::span<const glm::vec3> lights,
                                              const TraceOptions& options, int threads = 1);

// ----- direction samplings and data sets -----

// (theta, phi) in degrees.
using DirectionList = std::vector<std::pair<float, float>>;

// Views at grazing angles beyond the UBO2003 sampling: theta 76, 78, 80 with phi 0, 30, ..., 330.
DirectionList grazing_directions();

// Parses a direction-list option:
//   "ubo2003"          the 81 UBO2003 directions
//   "N" (1..81)        N of them spread evenly over the list (index floor(i*81/N)); 81 = all
//   "grazing"          grazing_directions()
//   "T,P;T,P;..."      an explicit list in degrees (theta in [0, 90), phi in [0, 360])
// Throws InputError naming `option` for anything else, and for duplicates.
DirectionList parse_direction_list(std::string_view spec, std::string_view option);

// Keeps the directions with theta <= max_theta_deg.
DirectionList filter_theta(const DirectionList& list, float max_theta_deg);

enum class ImageFormat { Png, Jpg, Exr };
std::optional<ImageFormat> image_format_from_name(std::string_view name);  // png|jpg|exr

struct GenerateOptions {
    DirectionList views;   // empty: btf::ubo2003_directions()
    DirectionList lights;  // empty: btf::ubo2003_directions()
    ImageFormat format = ImageFormat::Png;  // png/jpg: 8-bit sRGB, exr: half linear
    int threads = 0;                        // <= 0: all hardware threads
};

// Renders views x lights into `out` in the UBO2003 layout (a folder per view, 5-digit index
// running over the whole set) with a btf.json manifest ("tileable": true). The set is written
// to a temporary sibling folder and renamed into place at the end, so a failed run leaves an
// existing `out` untouched; an existing `out` is replaced only if it is itself a data set
// (holds a btf.json) or empty, else InputError. Returns the data set as written.
btf::BtfDataset generate_groundtruth_dataset(const GroundTruthScene& scene, const TraceOptions& trace,
                                        const GenerateOptions& options,
                                        const std::filesystem::path& out,
                                        Progress* progress = nullptr);

// The same layout rendered from a known LVST with the model (render_rectified), for solver
// tests; width, height and tileable come from the material.
btf::BtfDataset generate_model_dataset(const Material& material, const EvalOptions& eval,
                                  const GenerateOptions& options, const std::filesystem::path& out,
                                  Progress* progress = nullptr);

}  // namespace lvst::groundtruth
