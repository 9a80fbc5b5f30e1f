#include "knn_index.hpp"

#include <algorithm>

// FLANN 1.9.2's tree-copy code trips GCC's -Wnull-dereference (placement new into its pool);
// the warning is about the library's header, not this file.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>

namespace lvst::synth::detail {

struct KnnIndex::Impl {
    std::vector<float> points;
    std::unique_ptr<flann::KDTreeSingleIndex<flann::L2<float>>> index;
};

KnnIndex::KnnIndex(const float* points, std::size_t count, int dims)
    : impl_(std::make_unique<Impl>()), count_(count), dims_(dims) {
    impl_->points.assign(points, points + count * static_cast<std::size_t>(dims));
    impl_->index = std::make_unique<flann::KDTreeSingleIndex<flann::L2<float>>>(
        flann::Matrix<float>(impl_->points.data(), count, static_cast<std::size_t>(dims)),
        flann::KDTreeSingleIndexParams(8, false));
    impl_->index->buildIndex();
}

KnnIndex::~KnnIndex() = default;

void KnnIndex::knn(const float* query, std::size_t k, std::vector<std::size_t>& out) const {
    k = std::min(k, count_);
    out.assign(k, 0);
    std::vector<float> dist(k);
    flann::Matrix<float> qm(const_cast<float*>(query), 1, static_cast<std::size_t>(dims_));
    flann::Matrix<std::size_t> im(out.data(), 1, k);
    flann::Matrix<float> dm(dist.data(), 1, k);
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0.f, true);
    impl_->index->knnSearch(qm, im, dm, k, params);
}

}  // namespace lvst::synth::detail

#pragma GCC diagnostic pop
