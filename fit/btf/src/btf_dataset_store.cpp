// SampleStore: every sample of a data set resident in its compact form. A paper-scale set
// (192x192 texels, 10,000 images) is 1.1 GB as 8-bit RGB and would be 4.4 GB as floats, so
// pixels stay 8-bit (or half for EXR) and are expanded to linear floats on demand, through the
// same functions load_sample_linear uses (the two agree exactly).
#include <atomic>
#include <cassert>
#include <mutex>
#include <stdexcept>
#include <string>

#include <Imath/half.h>

#include <lvst/io/parallel.hpp>
#include <lvst/runtime/color.hpp>
#include <lvst/runtime/error.hpp>

#include "btf_dataset_detail.hpp"

namespace lvst::btf {

SampleStore SampleStore::load(const BtfDataset& set, int threads, Progress* progress) {
    SampleStore store;
    store.width_ = set.width;
    store.height_ = set.height;
    store.count_ = set.samples.size();
    store.half_ = detail::storage_of(set) == detail::Storage::Half;
    store.srgb_ = !store.half_ && set.color_space == ColorSpace::Srgb;
    if (set.width <= 0 || set.height <= 0)
        throw std::invalid_argument("SampleStore::load: data set has no size (use open_dataset)");
    const std::size_t n = store.count_;
    const std::size_t per = static_cast<std::size_t>(set.width) * set.height * 3;
    store.inv_li_.resize(n);
    for (std::size_t k = 0; k < n; ++k)
        store.inv_li_[k] = detail::inverse_radiance(set.samples[k].incident_radiance);
    if (store.half_)
        store.halfs_.resize(per * n);
    else
        store.bytes8_.resize(per * n);

    if (progress) progress->begin("loading images", static_cast<double>(n));
    // Each image lands in its own slot, so the result does not depend on the thread count; the
    // error reported is the lowest-index corrupt image, also independent of the thread count.
    std::atomic<std::size_t> first_bad{n};
    std::atomic<std::size_t> done{0};
    std::mutex mutex;
    std::string message;
    parallel_for(n, threads, 8, [&](std::size_t b, std::size_t e) {
        for (std::size_t k = b; k < e; ++k) {
            if (k > first_bad.load()) break;
            try {
                const std::filesystem::path file = set.root / set.samples[k].file;
                if (store.half_)
                    detail::decode_half(file, set.width, set.height, store.halfs_.data() + k * per);
                else
                    detail::decode_bytes8(file, set.width, set.height,
                                          store.bytes8_.data() + k * per);
            } catch (const InputError& err) {
                std::lock_guard lock(mutex);
                if (k < first_bad.load()) {
                    first_bad = k;
                    message = err.what();
                }
            }
            const std::size_t d = ++done;
            if (progress && (d % 64 == 0 || d == n)) progress->update(static_cast<double>(d));
        }
    });
    if (progress) progress->end();
    if (first_bad.load() < n) throw InputError(message);
    return store;
}

void SampleStore::decode_linear(std::size_t k, std::span<float> rgb) const {
    const std::size_t per = static_cast<std::size_t>(width_) * height_ * 3;
    if (k >= count_ || rgb.size() < per)
        throw std::out_of_range("SampleStore::decode_linear: bad sample index or buffer size");
    if (half_)
        detail::expand_half(halfs_.data() + k * per, per, inv_li_[k], rgb.data());
    else
        detail::expand_bytes8(bytes8_.data() + k * per, per, srgb_, inv_li_[k], rgb.data());
}

void SampleStore::pixel_linear(std::size_t k, int x, int y, float rgb[3]) const {
    assert(k < count_ && x >= 0 && x < width_ && y >= 0 && y < height_);
    const std::size_t per = static_cast<std::size_t>(width_) * height_ * 3;
    const std::size_t at = k * per + (static_cast<std::size_t>(y) * width_ + x) * 3;
    if (half_)
        detail::expand_half(halfs_.data() + at, 3, inv_li_[k], rgb);
    else
        detail::expand_bytes8(bytes8_.data() + at, 3, srgb_, inv_li_[k], rgb);
}

std::size_t SampleStore::bytes() const {
    return bytes8_.capacity() * sizeof(std::uint8_t) + halfs_.capacity() * sizeof(std::uint16_t) +
           inv_li_.capacity() * sizeof(float) + sizeof(*this);
}

}  // namespace lvst::btf
