#pragma once
// Internal to lvst::fit (fitter.cpp): the order in which a fit draws its training samples.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include <lvst/btf/sample_source.hpp>
#include <lvst/io/parallel.hpp>
#include <lvst/runtime/evaluate.hpp>

namespace lvst::fit::detail {

// The stream of training samples: one random permutation, consumed in blocks that are decoded
// to linear floats on demand and wrap around when exhausted. Every solve continues where the
// previous one stopped, so successive solves see fresh samples.
class SampleStream {
public:
    SampleStream(const btf::SampleSource& source, std::vector<std::size_t> train,
                 std::uint64_t seed, const EvalOptions& eval, int threads)
        : source_(source), order_(std::move(train)), eval_(eval), threads_(threads) {
        std::mt19937_64 rng(seed ^ 0x9E3779B97F4A7C15ull);
        for (std::size_t i = order_.size(); i > 1; --i)
            std::swap(order_[i - 1], order_[static_cast<std::size_t>(rng() % i)]);
        texels_ = static_cast<std::size_t>(source.width) * source.height;
    }

    struct Block {
        std::vector<std::size_t> ids;
        std::vector<RayGeometry> geometry;
        std::vector<float> pixels;  // ids.size() images of texels*3 floats
    };

    // The next `count` samples of the stream.
    const Block& next(std::size_t count) {
        block_.ids.clear();
        block_.geometry.clear();
        for (std::size_t i = 0; i < count; ++i) {
            const std::size_t k = order_[position_ % order_.size()];
            ++position_;
            block_.ids.push_back(k);
            block_.geometry.push_back(make_ray_geometry(source_.directions[k], eval_));
        }
        used_ = std::max(used_, std::min(position_, order_.size()));
        block_.pixels.resize(block_.ids.size() * texels_ * 3);
        // A source that decodes faster in batches (UBO2014 factors) gets one batch per thread;
        // others one sample at a time, so that slow files do not hold up a whole batch.
        const std::size_t workers =
            static_cast<std::size_t>(threads_ > 0 ? threads_ : default_thread_count());
        const std::size_t grain =
            source_.decode_batch ? (block_.ids.size() + workers - 1) / workers : 1;
        parallel_for(block_.ids.size(), threads_, grain, [&](std::size_t b, std::size_t e) {
            source_.decode_many(
                std::span<const std::size_t>(block_.ids).subspan(b, e - b),
                std::span<float>(block_.pixels).subspan(b * texels_ * 3, (e - b) * texels_ * 3));
        });
        return block_;
    }
    std::size_t size() const { return order_.size(); }
    std::size_t used() const { return used_; }

private:
    const btf::SampleSource& source_;
    std::vector<std::size_t> order_;
    EvalOptions eval_;
    int threads_;
    std::size_t texels_ = 0;
    std::size_t position_ = 0;
    std::size_t used_ = 0;
    Block block_;
};

}  // namespace lvst::fit::detail
