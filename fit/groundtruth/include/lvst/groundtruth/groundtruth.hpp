#pragma once
// Ground truth the toolkit makes for itself (docs/groundtruth.md): a small ray tracer of TRUE
// 3-D materials (fibres, stones, woven tubes over a textured base, with real parallax, occlusion
// and cast shadows), rectified to the reference plane exactly as docs/model.md, Parallax, says.
// Its images are not made by the LVST model, so fitting them is a real test of the fitter; the
// test scenes `plane` and `holes` are exactly representable by the model and hold the two
// definitions together.
//
// Conventions (docs/model.md, Conventions and Parallax): heights in texel units along +Z, the
// reference plane is z = 0 (the base of every preset). Pixel (x, y) of a rectified image is the
// parallel-projection camera ray travelling along -wo that meets z = 0 at (x, y) (texel centres
// at integer positions); it crosses height h at (x, y) + h t(wo).
//
// Captures (CaptureMode): a TILE is a scene periodic with the image size, so its data set is
// tileable. A WINDOW is how real samples are photographed: the image is a window onto a larger
// sample that does not repeat within anything a ray of the data set can see. The scene is built
// with a period P >= window + 2 * reach per axis (reach = how far a camera ray plus its shadow
// ray travel sideways between the scene's top and bottom at the most oblique direction of the
// set, capped at 85 degrees, plus a margin) and the window is rendered at an offset inside it.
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
#include <lvst/io/progress.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/evaluate.hpp>
#include <lvst/runtime/image.hpp>
#include <lvst/runtime/material.hpp>

namespace lvst::groundtruth {

enum class GroundTruthPreset {
    Carpet,   // tufts of tilted, bent fibres (capsules) on a woven backing
    Pebbles,  // ellipsoidal stones of varied size and height on a sandy base
    Weave,    // plain weave of round threads, over/under, with gaps down to a felt base
    Pile,     // deep pile: dense thin fibres, slightly tilted and bent, relief ~ window / 4
    Stalks,   // stalks with ellipsoid caps (moss sporophytes, mushrooms) over a mossy ground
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

enum class CaptureMode {
    Tile,    // the scene is periodic with the image size: a tileable data set
    Window,  // the image is a window onto a larger sample that no ray sees repeat
};
std::optional<CaptureMode> capture_mode_from_name(std::string_view name);  // tile|window
std::string_view capture_mode_name(CaptureMode mode);

// The most oblique direction a window's margin is built for: beyond it |t(w)| grows without
// bound (docs/model.md, Parallax, caps it; 85 degrees is the default cap).
inline constexpr float kMaxReachThetaDeg = 85.f;

// Geometry parameters; an empty optional takes the preset's default (see PresetInfo and
// docs/groundtruth.md). make_groundtruth_scene() throws InputError for values out of range and
// for a parameter the preset does not use.
struct SceneOptions {
    int width = 64;   // image (window) size in texels; for a tile also the scene's period
    int height = 64;
    std::uint64_t seed = 1;
    std::optional<float> relief;     // --height: pile height, tallest stone, gap, plane height
    std::optional<float> thickness;  // --thickness: fibre radius, thread radius, plane gap
    std::optional<float> scale;      // --scale: tuft spacing, stone radius, thread spacing, hole size
    CaptureMode capture = CaptureMode::Tile;
    // Window: the most oblique view or light (degrees) the margin is built for, capped at
    // kMaxReachThetaDeg. The sample depends on it (through its period), so data sets meant to
    // show the same sample -- training, held-out, grazing sets generated separately -- must
    // use the same value; the default covers every direction up to the cap. Unused for a tile.
    float max_theta_deg = kMaxReachThetaDeg;
};

// An immutable traceable scene (geometry, textures, acceleration grid). Cheap to copy.
class GroundTruthScene {
public:
    struct Impl;

    int width() const;   // the image (window) size
    int height() const;
    float top() const;     // highest point of the geometry (z)
    float bottom() const;  // lowest opaque surface (z)
    std::size_t primitive_count() const;  // solid primitives, planes excluded
    float default_ambient() const;
    CaptureMode capture() const;
    int period_width() const;   // the scene's period (= width()/height() for a tile)
    int period_height() const;
    // Scene position of the window's texel (0, 0); (0, 0) for a tile.
    int origin_x() const;
    int origin_y() const;
    // Window: the theta (degrees) up to which no ray of a data set sees the sample repeat;
    // 90 for a tile (it repeats by design).
    float reach_theta() const;
    std::string_view preset_name() const;  // "" for scenes made by the functions below
    float relief() const;                  // the --height in effect (default or given)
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
// `hit_heights`, when given, receives z of the first hit of every camera ray (pixel-major, then
// the n x n strata of the pixel; NaN where a ray hits nothing).
std::vector<RgbImage> render_groundtruth_view(const GroundTruthScene& scene, const glm::vec3& wo,
                                              std::span<const glm::vec3> lights,
                                              const TraceOptions& options, int threads = 1,
                                              std::vector<float>* hit_heights = nullptr);

// The first hits of the camera rays of one view, in the order of `hit_heights` above, in
// window coordinates (the window's texel (0, 0) at x = y = 0; a window's rays may hit outside
// [0, width) x [0, height)); NaN where a ray hits nothing.
std::vector<glm::vec3> trace_camera_hits(const GroundTruthScene& scene, const glm::vec3& wo,
                                         const TraceOptions& options, int threads = 1);

// ----- direction samplings and data sets -----

// (theta, phi) in degrees.
using DirectionList = std::vector<std::pair<float, float>>;

// Views at grazing angles beyond the UBO2003 sampling: theta 76, 78, 80 with phi 0, 30, ..., 330.
DirectionList grazing_directions();

// How the "random:N" form draws: from (seed, stream) -- `lvst gen` uses stream 0 for views and
// 1 for lights, so the two lists differ for one seed -- over theta in [0, theta_max_deg].
struct RandomDirections {
    std::uint64_t seed = 1;
    std::uint64_t stream = 0;
    float theta_max_deg = 75.f;
};

// N directions uniform in solid angle over the cap theta <= theta_max_deg (cos theta uniform
// in [cos theta_max, 1], phi uniform in [0, 360)), deterministic for (seed, stream). A draw
// that rounds to the integer degrees of an earlier one (the UBO2003 file names keep integer
// degrees) is replaced by the next draw. Throws InputError naming `option` for N outside
// 1..2000 or theta_max_deg outside (0, 89].
DirectionList random_directions(int count, const RandomDirections& r, std::string_view option);

// Parses a direction-list option:
//   "ubo2003"          the 81 UBO2003 directions
//   "N" (1..81)        N of them spread evenly over the list (index floor(i*81/N)); 81 = all
//   "grazing"          grazing_directions()
//   "random:N"         random_directions(N, random): off-grid directions for held-out sets
//   "T,P;T,P;..."      an explicit list in degrees (theta in [0, 90), phi in [0, 360])
// Throws InputError naming `option` for anything else, and for duplicates.
DirectionList parse_direction_list(std::string_view spec, std::string_view option,
                                   const RandomDirections& random = {});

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
// running over the whole set) with a btf.json manifest ("tileable": true for a tile, false for
// a window) and a "truth" key the fitter never reads (see docs/groundtruth.md):
//   "truth": {"visible_heights": {"quantiles": [101 values, the 0%, 1%, ..., 100% quantiles of
//             z of the first hit of every camera ray of every view], "min", "max", "samples"},
//             "capture": "window"|"tile", "preset": "...", "relief": .., "bottom": .., "top": ..,
//             "period": [Px, Py], "origin": [x0, y0]}
// The set is written to a temporary sibling folder and renamed into place at the end, so a
// failed run leaves an existing `out` untouched; an existing `out` is replaced only if it is
// itself a data set (holds a btf.json) or empty, else InputError. A window whose margin was
// built for a smaller theta than the set's most oblique direction (capped at 85) is an
// InputError. Returns the data set as written.
btf::BtfDataset generate_groundtruth_dataset(const GroundTruthScene& scene, const TraceOptions& trace,
                                        const GenerateOptions& options,
                                        const std::filesystem::path& out,
                                        Progress* progress = nullptr);

// The same layout rendered from a known LVST with the model (render_rectified), for solver
// tests; width, height and tileable come from the material.
btf::BtfDataset generate_model_dataset(const Material& material, const EvalOptions& eval,
                                  const GenerateOptions& options, const std::filesystem::path& out,
                                  Progress* progress = nullptr);

// ----- the recorded truth -----

struct VisibleHeights {
    std::vector<double> quantiles;  // 101: the 0%, 1%, ..., 100% quantiles (linear interpolation)
    double min = 0.0, max = 0.0;
    std::size_t samples = 0;
};
// Quantiles of the finite values of `heights` (NaNs skipped); InputError if none is finite.
VisibleHeights visible_height_quantiles(std::vector<float> heights);

// The "truth"."visible_heights" of a data set written by generate_groundtruth_dataset;
// InputError naming the btf.json if it has none (e.g. a set from --from or a real capture).
VisibleHeights read_truth_visible_heights(const std::filesystem::path& dataset);

// The fraction of the true visible heights of `dataset` inside [bottom, top]: the quantiles
// define a piecewise-linear distribution function F (a run of equal quantiles is a jump, e.g.
// the base plane) and the result is F(top) - F(bottom-) in [0, 1]. For tests such as "the
// estimated height range covers >= 90% of the true visible heights".
double truth_height_coverage(const std::filesystem::path& dataset, float bottom, float top);

}  // namespace lvst::groundtruth
