#pragma once
// Whole images that do not belong to the capture, found before the fit and left out of it: a
// flash or a light that misfired (the image far brighter or darker than the images of nearby
// directions) and a misregistered frame (the image shifted against the other images of its
// view). The solver weighs every residual alike (least squares); per-residual robust weights
// were measured to cost more on clean data than they win on spoiled data (docs/fitting.md,
// Hard cases), while a whole spoiled image is easy to recognise against its neighbours.
//
// - Brightness: each sample's log mean luminance is compared with the median over its
//   `neighbours` nearest samples in direction space (6-D, light and view; exact k-d tree
//   search). A sample is rejected when its deviation exceeds both `min_brightness_ratio`
//   (as a factor) and `robust_sigmas` robust standard deviations (1.4826 x the median absolute
//   deviation) of all samples' deviations: the second keeps materials whose brightness changes
//   fast between neighbouring directions (sharp highlights, grazing light) from losing images.
// - Registration: within each view (samples whose view directions agree), the sample's
//   luminance is matched (normalised cross correlation, OpenCV's matchTemplate, integer shifts
//   up to `max_search_texels`) with that of each of the `registration_neighbours` samples of
//   the nearest light directions, over a centred crop of at most `crop` texels. It is
//   rejected when the shift exceeds `max_shift_texels`, the shifts against all those
//   neighbours agree within `max_shift_spread` and undoing the shift raises the NCC with each
//   by more than `min_ncc_gain`: a misregistered frame is shifted alike against all its
//   neighbours, while shadows and shading that move with the light give a different shift for
//   each neighbouring light, and a shadow edge that moved pulls the best match off zero for
//   little gain. Views with fewer than 3 samples are not checked. On the presets' captures
//   (64x64, 81 x 81 directions, both seeds) nothing is rejected; on the test's spoiled set the
//   3-texel shifts gained 0.39-0.63 in NCC, clean frames under 75-degree light at most 0.22.
// Every sample is decoded once, view by view, so memory stays at one view's crops per thread.
#include <cstddef>
#include <string>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/io/progress.hpp>

namespace lvst::fit {

struct OutlierScreenOptions {
    int threads = 0;
    int neighbours = 8;                 // direction-space neighbours for the brightness test
    double min_brightness_ratio = 2.5;  // factor beyond which a sample may be an outlier ...
    double robust_sigmas = 5.0;         // ... if also this far out among all samples
    int registration_neighbours = 4;    // nearest lights of the same view for the shift test
    double max_shift_texels = 1.5;      // a frame shifted further is rejected ...
    int max_shift_spread = 1;           // ... when its shifts against those lights agree so
    double min_ncc_gain = 0.25;         // ... and undoing it raises every NCC by this much
    int max_search_texels = 4;          // shifts are searched up to this far
    int crop = 64;                      // side of the centred crop the shift is measured on
};

struct RejectedSample {
    enum class Reason { Brightness, Registration };
    std::size_t index = 0;  // into the source
    Reason reason = Reason::Brightness;
    double value = 0;       // brightness: factor against the neighbours; registration: texels
};

struct OutlierScreen {
    std::vector<std::size_t> kept;         // indices into the source, ascending
    std::vector<RejectedSample> rejected;  // ascending by index
    // The margins of what was kept: the largest brightness factor against the neighbours
    // (>= 1, brighter or darker) and the largest shift.
    double kept_max_brightness_factor = 1.0;
    double kept_max_shift = 0.0;
    std::string explanation;               // one line for the progress notes
    double seconds = 0;
};

// Screens every sample of `source`. Deterministic; independent of the thread count.
OutlierScreen screen_outlier_samples(const btf::SampleSource& source,
                                     const OutlierScreenOptions& options = {},
                                     Progress* progress = nullptr);

}  // namespace lvst::fit
