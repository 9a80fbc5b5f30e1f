#pragma once
// What the fitter and the evaluation read: a set of rectified BTF samples (directions plus a way
// to decode one image to linear RGB on demand), whether they come from a data set on disk
// (SampleStore) or from images held in memory (tests, renders of a known material). Decoding on
// demand is what keeps memory linear in texels + samples rather than texels x samples.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <lvst/btf/btf_dataset.hpp>
#include <lvst/runtime/direction.hpp>
#include <lvst/runtime/image.hpp>

namespace lvst::btf {

struct SampleSource {
    int width = 0;
    int height = 0;
    bool tileable = false;
    std::string name;                       // for messages and Material::fit.source
    std::vector<DirectionPair> directions;  // one per sample
    std::vector<float> view_theta_deg;      // one per sample (for per-angle error tables)
    // Writes sample k as linear RGB (width*height*3 floats) into `rgb`. Must be callable from
    // several threads at once.
    std::function<void(std::size_t k, std::span<float> rgb)> decode;
    // Optional: writes samples ids[0], ids[1], ... one image after another into `rgb`
    // (ids.size()*width*height*3 floats), for sources that decode several samples faster than
    // one at a time (a UBO2014 file: one matrix-matrix product per channel instead of one
    // matrix-vector product per sample). Empty: decode_many() calls decode() per sample. Must be
    // callable from several threads at once.
    std::function<void(std::span<const std::size_t> ids, std::span<float> rgb)> decode_batch;
    // Optional per-sample validity of the measured pixels (1 = usable); empty means all valid.
    std::vector<ValidityMask> masks;

    std::size_t size() const { return directions.size(); }
    // decode_batch when the source has one, else decode() per sample.
    void decode_many(std::span<const std::size_t> ids, std::span<float> rgb) const;
};

// A source backed by a loaded data set. `set` and `store` must outlive the source.
SampleSource make_sample_source(const BtfDataset& set, const SampleStore& store);

// The samples `ids` of `all` as a source of their own (sample k of the result is ids[k] of
// `all`, whose images must outlive it), so that a step given the training samples only, the height
// estimate or the outlier screen, never sees a held-out direction.
SampleSource subset_source(const SampleSource& all, const std::vector<std::size_t>& ids);

// A source that owns its images (all of the same size). `masks` may be empty.
SampleSource make_sample_source(std::vector<RgbImage> images, std::vector<DirectionPair> dirs,
                                bool tileable, std::vector<ValidityMask> masks = {},
                                std::string name = "memory");

// A reproducible split of sample indices [0, count) into a training and a held-out part: a
// fraction `holdout` (in [0, 1)) of the (light, view) pairs, chosen at random from `seed`. Both
// lists are sorted. holdout == 0 puts everything in `train`.
struct SampleSplit {
    std::vector<std::size_t> train;
    std::vector<std::size_t> holdout;
};
SampleSplit split_samples(std::size_t count, double holdout, std::uint64_t seed);

}  // namespace lvst::btf
