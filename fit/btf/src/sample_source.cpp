#include <lvst/btf/sample_source.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include <lvst/runtime/error.hpp>

namespace lvst::btf {

SampleSource subset_source(const SampleSource& all, const std::vector<std::size_t>& ids) {
    SampleSource s;
    s.width = all.width;
    s.height = all.height;
    s.tileable = all.tileable;
    s.name = all.name;
    for (std::size_t k : ids) {
        s.directions.push_back(all.directions[k]);
        s.view_theta_deg.push_back(all.view_theta_deg[k]);
        if (!all.masks.empty()) s.masks.push_back(all.masks[k]);
    }
    auto decode = all.decode;
    s.decode = [decode, ids](std::size_t k, std::span<float> rgb) { decode(ids[k], rgb); };
    if (all.decode_batch) {
        auto batch = all.decode_batch;
        s.decode_batch = [batch, ids](std::span<const std::size_t> local, std::span<float> rgb) {
            std::vector<std::size_t> global(local.size());
            for (std::size_t i = 0; i < local.size(); ++i) global[i] = ids[local[i]];
            batch(global, rgb);
        };
    }
    return s;
}

void SampleSource::decode_many(std::span<const std::size_t> ids, std::span<float> rgb) const {
    const std::size_t image = static_cast<std::size_t>(width) * height * 3;
    if (rgb.size() != ids.size() * image)
        throw InputError(name, "decode_many: destination has " + std::to_string(rgb.size()) +
                                   " floats, " + std::to_string(ids.size() * image) + " needed");
    if (decode_batch) {
        decode_batch(ids, rgb);
        return;
    }
    for (std::size_t i = 0; i < ids.size(); ++i) decode(ids[i], rgb.subspan(i * image, image));
}

SampleSource make_sample_source(const BtfDataset& set, const SampleStore& store) {
    SampleSource s;
    s.width = set.width;
    s.height = set.height;
    s.tileable = set.tileable;
    s.name = set.root.string();
    s.directions.reserve(set.samples.size());
    for (const BtfSample& sample : set.samples) {
        s.directions.push_back(sample.directions());
        s.view_theta_deg.push_back(sample.view_theta);
    }
    const SampleStore* st = &store;
    s.decode = [st](std::size_t k, std::span<float> rgb) { st->decode_linear(k, rgb); };
    return s;
}

SampleSource make_sample_source(std::vector<RgbImage> images, std::vector<DirectionPair> dirs,
                                bool tileable, std::vector<ValidityMask> masks, std::string name) {
    if (images.size() != dirs.size())
        throw InputError(name, "number of images and of direction pairs differ");
    if (!masks.empty() && masks.size() != images.size())
        throw InputError(name, "number of masks and of images differ");
    SampleSource s;
    s.name = std::move(name);
    s.tileable = tileable;
    if (!images.empty()) {
        s.width = images.front().width;
        s.height = images.front().height;
    }
    for (const RgbImage& im : images)
        if (im.width != s.width || im.height != s.height)
            throw InputError(s.name, "images of different sizes");
    for (const DirectionPair& d : dirs)
        s.view_theta_deg.push_back(std::acos(std::clamp(d.wo.z, -1.f, 1.f)) / kDegToRad);
    s.directions = std::move(dirs);
    s.masks = std::move(masks);
    auto shared = std::make_shared<const std::vector<RgbImage>>(std::move(images));
    s.decode = [shared](std::size_t k, std::span<float> rgb) {
        const RgbImage& im = (*shared)[k];
        std::memcpy(rgb.data(), im.rgb.data(), std::min(rgb.size(), im.rgb.size()) * sizeof(float));
    };
    return s;
}

SampleSplit split_samples(std::size_t count, double holdout, std::uint64_t seed) {
    if (!(holdout >= 0.0 && holdout < 1.0))
        throw InputError("--holdout", "fraction must be in [0, 1), got " + std::to_string(holdout));
    SampleSplit split;
    std::vector<std::size_t> order(count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    // A fixed-algorithm shuffle (std::shuffle's use of the engine is implementation-defined):
    // Fisher-Yates driven by mt19937_64 and an exact modulo, identical on every platform.
    std::mt19937_64 rng(seed);
    for (std::size_t i = count; i > 1; --i) {
        const std::size_t j = static_cast<std::size_t>(rng() % i);
        std::swap(order[i - 1], order[j]);
    }
    const auto held = static_cast<std::size_t>(std::llround(holdout * static_cast<double>(count)));
    split.holdout.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(held));
    split.train.assign(order.begin() + static_cast<std::ptrdiff_t>(held), order.end());
    std::sort(split.holdout.begin(), split.holdout.end());
    std::sort(split.train.begin(), split.train.end());
    return split;
}

}  // namespace lvst::btf
