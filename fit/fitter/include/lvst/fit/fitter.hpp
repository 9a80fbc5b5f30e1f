#pragma once
// The LVST fitter (the paper's Section 4 and Appendix A; docs/model.md, Fitting).
// docs/fitting.md explains the choices below and where they depart from the paper.
//
// Layers start transparent and black. Each sweep visits the layers from the deepest up:
//   first sweep: the layer is made opaque and its BRDF and normal fitted (incremental
//     Gauss-Newton / EKF, Eq. 11-12), its attenuation given by the 2-unknown linear least
//     squares of Eq. 13, and the BRDF and normal refitted with it (alpha1 becomes redundant);
//   later sweeps: BRDF, normal and attenuation in one EKF solve, under the shadows cast by the
//     layers above (FitOptions::joint_attenuation, shadowed_from_sweep).
// Last, the diffuse radiance term Ld of every layer by Eq. 14, over shadowed samples only.
//
// Each texel of layer n is paired, per sample, with the measured pixel whose ray meets layer n
// nearest to it (FitLookup). The residual is formed in observed units,
// r = T_n (Ll_n + a_n Lo_n+1) + Above_n - Lo_measured, from the runtime's evaluate_ray()
// LayerTerms and layer_radiance(), so no transmittance is ever divided by; samples with T_n
// below a threshold get no weight. All texels of a layer are solved at once, in parallel; the
// samples are streamed in a random order and decoded a block at a time, so memory is
// O(texels + samples) and time O(texels x samples used).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/fit/joint_refine.hpp>
#include <lvst/io/progress.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/runtime/texel_rect.hpp>

namespace lvst::fit {

// How a texel of layer n is paired with the measured images. Each pixel of a sample is itself
// a ray through the bilinearly sampled layers, so resampling the images between pixels blurs
// (bilinear: up to a [1/4 1/2 1/4] tent at half-pixel shifts; Catmull-Rom less); what that
// cost on model renders is in docs/fitting.md, Where this departs from the paper.
enum class FitLookup {
    // The pixel whose ray meets layer n nearest to the texel: measured values are used as they
    // are, and the texel's share of the layer's bilinear lookup (>= 1/4) scales its gradient,
    // its neighbours' current values making up the rest (a Jacobi-style coupling).
    NearestPixel,
    // The image resampled at p = q - h_n t(wo), where layer n's lookup lands on the texel
    // exactly (the paper's shear-warp): texels fully independent, texture slightly blurred.
    CatmullRom,
    Bilinear,
};

// The largest slope variance a fit considers: facet slopes of standard deviation 0.57 (30
// degrees). The training views (up to 75 degrees) keep asking for more on the fibre pile
// (0.64 where allowed), which then loses at 76-80 degree views what it gains below them
// (docs/fitting.md, Visible normals).
inline constexpr float kMaxFittedSlopeVariance = 0.32f;
// The correlation lengths (texels) a fit chooses among: 0 is the paper's independent lookups.
inline constexpr float kFittedShadowCorrelations[] = {0.f, 4.f, 8.f, 16.f};

// The joint refinement's batch, in rays (pixels of training images), and the most passes over
// the training images its batches may take together (FitOptions::refine_steps).
inline constexpr std::size_t kRefineBatchRays = 49152;
inline constexpr double kRefinePasses = 1.5;

struct FitOptions {
    BrdfModel brdf = BrdfModel::Diffuse;
    std::vector<float> heights;  // layer heights, top first, strictly decreasing (>= 1 layer)

    // Warm start: refine this material (same size, model and heights) instead of starting from
    // transparent layers. Not owned; may be null.
    const Material* initial = nullptr;

    // Layers beyond the window. A capture that is not tileable is a window onto a larger
    // sample: oblique rays see each layer shifted by h t(wo), so a layer holds every texel a
    // training ray meets (layer_extents()) and the fitter fits them all. Texels whose last
    // solve saw fewer than min_texel_samples samples (the corners of the bounding box, what
    // only the most oblique views meet) take the push-pull average of the well-seen texels
    // around them; texels seen by fewer than confident_sample_share x max_samples are blended
    // with that average in proportion to their samples (a third of the budget: at a full
    // budget the held-out error rose, docs/fitting.md).
    bool extend_beyond_window = true;  // false: every layer holds the window only
    std::vector<TexelRect> extents;    // one per layer; empty: layer_extents() (or the window)
    std::uint32_t min_texel_samples = 8;
    double confident_sample_share = 1.0 / 3.0;  // in [0, 1]; 0: only the rare texels change

    int threads = 0;         // <= 0: all hardware threads
    std::uint64_t seed = 1;  // sample order

    int sweeps = 3;               // sweeps over the layer stack (>= 0, deepest layer first;
                                  // why 3: docs/fitting.md, What to expect)
    int shadowed_from_sweep = 2;  // sweeps from this one (1-based) on fit under shadows;
                                  // > sweeps gives the paper's unshadowed sweeps
    // Eq. 13 blends the layer's radiance against what the layers below send. The first sweep
    // takes that radiance from a fit with the layer made opaque (the paper's Sec. 4.3). Later
    // sweeps take the current (non-opaque) fit instead, unless this is set: the blend of an
    // opaque refit is biased wherever Lo_n+1 is not in the span of the layer's BRDF, so a
    // correct model would not be a fixed point of the sweep.
    bool opaque_every_sweep = false;
    // After the first sweep, solve a_n inside the EKF together with the BRDF and normal
    // (it is linear in the residual) instead of alternating with Eq. 13: the alternation
    // converges slowly where a layer's radiance and its attenuation trade off.
    bool joint_attenuation = true;
    bool lafortune_diffuse_first = true;  // Lafortune: the first sweep solves Kd and N only
    bool shadowed_refit = true;           // after unshadowed sweeps only: refit every BRDF with
                                          // shadows on before Eq. 14
    float theta_cap_deg = 85.f;    // parallax cap t(w) (docs/model.md, Parallax; the runtime's
                                   // default); samples beyond it are left out
    float min_visibility = 0.05f;  // samples with T_n below this get no weight (never divided by)
    FitLookup lookup = FitLookup::NearestPixel;
    // The reading of the stack the material is fitted in (Material::transmittance,
    // phase_weight, slope_variance, shadow_correlation). The default is the fitted reading:
    // discrete layers whose phase weight, slope variance and shadow correlation are fitted
    // after every sweep. On windowed captures nothing was tuned on it scored +1.1 to +2.8 dB
    // at 76-80 degree views and +0.3 to +1.7 dB on interpolated directions against the
    // paper's layers, at 1.4-1.7x the fit time and the same storage (docs/fitting.md, The
    // fitted reading against the paper's layers). use_paper_reading() gives the paper's model,
    // for data known to be that model: there the fitted reading's first search, after the
    // unshadowed sweep, can pick a correlation length and fit at twice the paper's error.
    Transmittance transmittance = Transmittance::Discrete;
    float shadow_correlation = 0.f;
    float phase_weight = 0.f;  // Material::phase_weight (the start value when fitted)
    // Material::slope_variance >= 0: visible normals (the start value when fitted).
    float slope_variance = 0.f;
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
    // The paper's reading: thin discrete layers, independent shadow lookups, the cosine law
    // on one normal per texel; nothing material-wide is fitted.
    FitOptions& use_paper_reading() {
        transmittance = Transmittance::Discrete;
        shadow_correlation = phase_weight = slope_variance = 0.f;
        fit_phase_weight = fit_slope_variance = fit_shadow_correlation = false;
        return *this;
    }
    // Joint refinement (joint_refine.hpp) after the sweeps and Eq. 14: every parameter of every
    // layer, and the reading's constants that are fitted, against whole training images with
    // the exact gradient of the model: `refine_steps` Adam steps over batches of about
    // kRefineBatchRays rays (12 images of 64x64), fewer where the steps would take more than
    // kRefinePasses passes over the training images (one image at least); 0 leaves the layers
    // as the sweeps left them. Why 500: docs/fitting.md, Joint refinement.
    int refine_steps = 500;
    bool coupled_curvature = true;  // NearestPixel: curvature of the whole lookup (see fitter.cpp)

    // Incremental Gauss-Newton / EKF (Eq. 11-12).
    int step_every = 8;            // M: parameter update every M valid samples
    double lambda_initial = 0.95;  // forgetting factor at the start of each solve, in (0, 1]...
    // ...approaching 1 as 1 - (1 - l0) exp(-m / lambda_time), m the texel's samples so far, in
    // samples (> 0): larger forgets more of each solve's start. The measurements behind 64
    // (against 256 and 32) are in docs/fitting.md, The algorithm.
    double lambda_time = 64.0;
    // The last sweep's lambda_time (> 0): shorter, so that the last sweep, which starts close
    // to its solution, ends as a nearly plain least squares over all its samples instead of
    // fitting the last ~100 of the stream (docs/fitting.md, The algorithm).
    double final_lambda_time = 32.0;
    std::size_t min_samples = 192;  // per solve, before the convergence test may stop a texel
    std::size_t max_samples = 384;  // per solve (the stream wraps around if the set is smaller)
    double tolerance = 2e-4;        // converged: every step below this (parameter units)...
    int patience = 12;              // ...for this many consecutive steps
    std::size_t attenuation_samples = 384;  // samples for Eq. 13 and Eq. 14
    std::size_t block = 32;                 // samples decoded per block of the stream
};

struct FitResult {
    Material material;
    double seconds = 0.0;          // the whole fit, refinement included
    double refine_seconds = 0.0;   // of which the joint refinement
    std::size_t samples_used = 0;  // distinct training samples that entered the solver
    std::size_t updates = 0;       // texel-sample updates performed (work done)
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
// kRefineBatchRays rays, fewer images a batch where that would take more than kRefinePasses
// passes over them (one image at least; below that, fewer steps), and the fitted constants.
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
