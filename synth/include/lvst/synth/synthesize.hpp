#pragma once
// Patch-based synthesis of LVST materials, in the spirit of Magda & Kriegman 2003 ("Fast
// texture synthesis on arbitrary meshes") and Efros & Freeman 2001 (image quilting): square
// patches of the exemplar are placed in raster order; each is chosen by nearest-neighbour
// search over feature vectors of its overlap with what is already placed; the overlap is then
// joined with a minimum-error boundary cut. Features are, by default, every non-constant plane
// of every layer scaled by its typical step between neighbouring texels (so that seams match the
// material's own gradient in each plane), or the paper's per-layer attenuation and Kd (Section
// 6 found them sufficient for appearance); either is reduced by PCA as appearance-space
// synthesis does. The result is an exemplar-coordinate map applied to every channel of every
// layer.
#include <cstdint>
#include <vector>

#include <lvst/io/progress.hpp>
#include <lvst/runtime/material.hpp>
#include <lvst/synth/coord_map.hpp>

namespace lvst::synth {

enum class CandidateSearch {
    Flann,       // FLANN k-d tree over PCA-reduced overlap descriptors, exact re-ranking
    BruteForce,  // exact overlap error of every candidate position (the baseline)
};

// What the per-texel features (search, overlap error and boundary cuts) are made of.
enum class FeatureSet {
    // Every non-constant plane of every layer (Kd, a, Ld, normals, Ks, lobe, exponent), each
    // scaled by 1 / its RMS neighbour difference in the exemplar: a seam is then weighed, on
    // every plane, against the steps the material itself has between neighbouring texels,
    // so sparse planes (discs on a flat background) and planes outside a and Kd (normals)
    // get seams like the material's too.
    AllPlanes,
    // The paper's Section 6 choice: a and Kd of every layer (plus normals with normal_weight),
    // each scaled to unit variance.
    AttenuationKd,
};

// What a caller chooses. The search's tuning (shortlist sizes, the choice tolerance, descriptor
// dimensions, the weight of a against Kd) is internal, with its defaults (synth/src/tuning.hpp).
struct SynthOptions {
    int width = 0;            // output size in texels: any, non-square and larger than the exemplar
    int height = 0;
    bool tileable = false;    // toroidal output: the right edge joins the left, bottom joins top
    int patch = 0;            // patch side in texels; 0: half the exemplar's smaller side, 8..32
    int overlap = 0;          // overlap width; 0: patch / 4 (at least 2); must be < patch / 2
    std::uint64_t seed = 1;   // the whole result is a function of (exemplar, options)
    FeatureSet features = FeatureSet::AllPlanes;
    int pca_dims = 16;        // per-texel feature dimensions kept by PCA; 0: no reduction
    // AttenuationKd: weight of the normals (N.x, N.y of every layer) as extra features; 0 leaves
    // them out. The paper found a and Kd sufficient; normals make seams match in shading as well.
    float normal_weight = 0.f;
    CandidateSearch search = CandidateSearch::Flann;
    // Patches that close the torus (placed sides right or below: about nx + ny of them) make
    // the wrap seams and have three or four sides to match. They rank every candidate position
    // by exact overlap error (closing_exhaustive, up to a bound on the work, beyond it FLANN with
    // a wider shortlist; otherwise FLANN with a shortlist widened less), compare the cuts of the
    // best closing_cut_candidates of them and take the cheapest cut.
    bool closing_exhaustive = true;
    int closing_cut_candidates = 128;
    bool measure_recall = false;  // Flann only: also run the brute-force search, for SynthStats
    int threads = 0;          // <= 0: all hardware threads; the result does not depend on it
};

// Where patches were placed: patch column j starts at output column x[j] and overlaps the next
// column (column 0 after the last one, when the output is tileable) over `overlap_x` columns
// starting at x[j + 1]; rows likewise. So seams lie in the bands [x[j], x[j] + overlap_x).
struct PatchGrid {
    std::vector<int> x, y;
    int overlap_x = 0, overlap_y = 0;
};

struct SynthStats {
    int patches = 0;
    int patch = 0;                 // patch and overlap actually used
    int overlap = 0;
    PatchGrid grid;
    int feature_dims = 0;          // per-texel feature dimensions after PCA
    double feature_variance_kept = 1.0;  // fraction of the feature variance PCA kept
    // In the (standardized, PCA-reduced) feature space, summed over its dimensions:
    double mean_overlap_error = 0.0;     // mean per-texel squared error of the chosen patches
    double mean_cut_error = 0.0;         // mean squared difference across the boundary cuts
    // measure_recall: patches whose exact best candidate was among FLANN's, and how many were
    // checked; mean ratio of the best error FLANN found to the exact best error.
    int recall_hits = 0;
    int recall_queries = 0;
    double recall_error_ratio = 1.0;
    double seconds_index = 0.0;    // building features and search structures
    double seconds_place = 0.0;    // placing patches
    double seconds_apply = 0.0;    // gathering the material through the map
};

struct SynthResult {
    Material material;  // exemplar parameters gathered through `map`, options.tileable
    CoordMap map;
    SynthStats stats;
};

// Synthesizes a material of options.width x options.height from `exemplar`. Patches never
// straddle the exemplar's border unless exemplar.tileable. Throws InputError for options that
// do not fit the exemplar (patch larger than the exemplar, overlap >= patch / 2, sizes <= 0).
// Deterministic for given exemplar and options, whatever the thread count.
SynthResult synthesize(const Material& exemplar, const SynthOptions& options, Progress& progress);

// Only the map (no material gathered): for callers that apply it themselves or to many inputs.
CoordMap synthesize_map(const Material& exemplar, const SynthOptions& options, Progress& progress,
                        SynthStats* stats = nullptr);

}  // namespace lvst::synth
