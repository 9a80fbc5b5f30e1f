#pragma once
// The LVST fitter (the paper's Section 4 and Appendix A; docs/model.md, Fitting).
// docs/fitting.md explains the choices below and where they depart from the paper.
//
// Layers start transparent and black. Each sweep visits the layers from the deepest up:
//   first sweep: the layer is made opaque and its BRDF and normal fitted (incremental
//     Gauss-Newton / EKF, Eq. 11-12), its attenuation given by the 2-unknown linear least
//     squares of Eq. 13, and the BRDF and normal refitted with it (alpha1 becomes redundant);
//   later sweeps: BRDF, normal and attenuation in one EKF solve, under the shadows cast by the
//     layers above (SolverTuning::joint_attenuation, shadowed_from_sweep).
// Last, the diffuse radiance term Ld of every layer by Eq. 14, over shadowed samples only.
//
// Each texel of layer n is paired, per sample, with the measured pixel whose ray meets layer n
// nearest to it (docs/fitting.md, Where this departs from the paper). The residual is formed in observed units,
// r = T_n (Ll_n + a_n Lo_n+1) + Above_n - Lo_measured, from the runtime's evaluate_ray()
// LayerTerms and layer_radiance(), so no transmittance is ever divided by; samples with T_n
// below a threshold get no weight. All texels of a layer are solved at once, in parallel; the
// samples are streamed in a random order and decoded a block at a time, so memory is
// O(texels + samples) and time O(texels x samples used).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/joint_refine.hpp>
#include <lvst/fit/solver_tuning.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::fit {

// The largest slope variance a fit considers: facet slopes of standard deviation 0.57 (30
// degrees). The training views (up to 75 degrees) keep asking for more on the fibre pile,
// which then loses beyond them what it gains below them (docs/fitting.md, Visible normals).
inline constexpr float kMaxFittedSlopeVariance = 0.32f;
// The correlation lengths (texels) a fit chooses among: 0 is the paper's independent lookups.
inline constexpr float kFittedShadowCorrelations[] = {0.f, 4.f, 8.f, 16.f};

// The joint refinement's batch, in rays (pixels of training images), and the most passes over
// the training images its batches may take together (FitOptions::refine_steps).
inline constexpr std::size_t kRefineBatchRays = 49152;
inline constexpr double kRefinePasses = 1.5;

// The reading of the stack the material is fitted in (Material::transmittance, phase_weight,
// slope_variance, shadow_correlation), and which of its constants the fit chooses. The default
// is the fitted reading: discrete layers whose phase weight, slope variance and shadow
// correlation are fitted after every sweep; on captures it gains most at grazing views, for
// more fit time and the same storage (docs/fitting.md, The fitted reading against the paper's
// layers). FitOptions::use_paper_reading() gives the paper's model, for data known to be that
// model, where the fitted reading can fit worse (same section, Where it loses).
struct FitReading {
    Transmittance transmittance = Transmittance::Discrete;
    float phase_weight = 0.f;  // Material::phase_weight (the start value when fitted)
    // Material::slope_variance >= 0: visible normals (the start value when fitted).
    float slope_variance = 0.f;
    float shadow_correlation = 0.f;  // Material::shadow_correlation (the start value when fitted)
    // Fit the phase weight: after every sweep, the w in [0, 1] that minimises the squared
    // error of whole rendered samples (the model's output is linear in w), by least squares.
    bool fit_phase_weight = true;
    // Fit the slope variance: after every sweep, the s in [0, kMaxFittedSlopeVariance] that
    // minimises the same error (with the best w for each s when the phase weight is fitted),
    // by a search over whole renders (docs/fitting.md, Visible normals).
    bool fit_slope_variance = true;
    // Fit the shadow correlation length: after every sweep, the best of
    // kFittedShadowCorrelations by the same error (docs/fitting.md, Visible normals).
    bool fit_shadow_correlation = true;
};

// What a caller chooses of a fit. How the fitter's solvers reach it is `tuning`
// (solver_tuning.hpp), which only tests change.
struct FitOptions {
    BrdfModel brdf = BrdfModel::Diffuse;
    std::vector<float> heights;  // layer heights, top first, strictly decreasing (>= 1 layer)

    // Warm start: refine this material (same size, model and heights) instead of starting from
    // transparent layers. Not owned; may be null.
    const Material* initial = nullptr;

    // Layers beyond the window. A capture that is not tileable is a window onto a larger
    // sample: oblique rays see each layer shifted by h t(wo), so a layer holds every texel a
    // training ray meets (layer_extents()) and the fitter fits them all; the texels few
    // samples saw take the average of their surroundings (SolverTuning::min_texel_samples).
    bool extend_beyond_window = true;  // false: every layer holds the window only
    std::vector<TexelRect> extents;    // one per layer; empty: layer_extents() (or the window)

    FitReading reading;

    int sweeps = 3;  // sweeps over the layer stack (>= 0, deepest layer first; why 3:
                     // docs/fitting.md, What to expect)
    std::size_t min_samples = 192;  // per solve, before the convergence test may stop a texel
    std::size_t max_samples = 384;  // per solve (the stream wraps around if the set is smaller)
    // Joint refinement (joint_refine.hpp) after the sweeps and Eq. 14: every parameter of every
    // layer, and the reading's constants that are fitted, against whole training images with
    // the exact gradient of the model: `refine_steps` Adam steps over batches of about
    // kRefineBatchRays rays (12 images of 64x64), fewer where the steps would take more than
    // kRefinePasses passes over the training images (one image at least); 0 leaves the layers
    // as the sweeps left them. Why 500: docs/fitting.md, Joint refinement.
    int refine_steps = 500;
    // The most passes over the training images the steps may take together (kRefinePasses
    // by default): the budget's other half, for a larger one than the default.
    double refine_passes = kRefinePasses;
    // The refinement moves the layers' heights too (RefineOptions::refine_heights).
    bool refine_heights = true;
    float theta_cap_deg = 85.f;  // parallax cap t(w) (docs/model.md, Parallax; the runtime's
                                 // default); samples beyond it are left out
    int threads = 0;             // <= 0: all hardware threads
    std::uint64_t seed = 1;      // sample order

    SolverTuning tuning;

    // The paper's reading: thin discrete layers, independent shadow lookups, the cosine law
    // on one normal per texel; nothing material-wide is fitted.
    FitOptions& use_paper_reading();
};

struct FitResult {
    Material material;
    double seconds = 0.0;          // the whole fit, refinement included
    double refine_seconds = 0.0;   // of which the joint refinement
    std::size_t samples_used = 0;  // distinct training samples that entered the solver
    std::size_t updates = 0;       // texel-sample updates performed (work done)
    // With the joint refinement: the material the sweeps handed it, the one `--refine off`
    // gives, so that a caller can say what the refinement bought without a second fit.
    std::optional<Material> sweeps;
};

// Fits a material to the samples of `source` listed in `train` (all of them when empty).
// Throws InputError for inconsistent options (no layers, heights not decreasing, no samples).
FitResult fit_material(const btf::SampleSource& source, std::span<const std::size_t> train,
                       const FitOptions& options, Progress* progress = nullptr);

// The samples of `train` (every sample of `source` when empty) that a fit can use: those whose
// light and view lie within the parallax cap (beyond it their shifts would be wrong). Throws
// InputError for an index out of range.
std::vector<std::size_t> usable_training_samples(const btf::SampleSource& source,
                                                 std::span<const std::size_t> train,
                                                 float theta_cap_deg);

// The joint refinement `fit_material` runs after the sweeps for `options`, on `training`
// usable samples of a width x height window: FitOptions::refine_steps batches of about
// kRefineBatchRays rays, fewer images a batch where that would take more than
// FitOptions::refine_passes passes over them (one image at least; below that, fewer steps),
// and the fitted constants.
RefineOptions refine_options(const FitOptions& options, int width, int height,
                             std::size_t training);

// The texels layer n (at heights[n], top first) must hold so that every lookup of a ray with one
// of `dirs` through the window stays inside: view lookups at h_n t(wo) and the light lookups
// of the layers below it, bilinear footprints included. Each extent contains the window. An
// extent that reaches beyond the window is grown by `guard` texels on every side: texels no
// training ray meets, which the fit fills with the average of their surroundings, so that a
// view more oblique than any training view, whose lookups clamp to the extent's edge,
// continues that average instead of repeating the last texels it saw as streaks.
std::vector<TexelRect> layer_extents(int width, int height, std::span<const DirectionPair> dirs,
                                     std::span<const float> heights, float theta_cap_deg,
                                     int guard = 0);
// The guard the fit gives layer extents by default.
inline constexpr int kExtentGuardTexels = 1;

// Layer heights for `layers` layers spread evenly over [bottom, top], top first. One layer sits
// at the middle of the range (the height that minimises the worst parallax error).
std::vector<float> layer_heights(float bottom, float top, int layers);

}  // namespace lvst::fit
