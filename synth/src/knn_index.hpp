#pragma once
// Exact k-nearest-neighbour search in a low-dimensional point set, behind a plain interface so
// that FLANN's headers stay in one translation unit.
#include <cstddef>
#include <memory>
#include <vector>

namespace lvst::synth::detail {

class KnnIndex {
public:
    // Indexes `count` points of `dims` floats (row-major; copied, the caller may free them).
    // Built with FLANN's single k-d tree (KDTreeSingleIndex): its splits are chosen without
    // randomness, unlike FLANN 1.9.2's randomized forest, whose build draws on
    // std::random_device and so cannot be reproduced.
    KnnIndex(const float* points, std::size_t count, int dims);
    ~KnnIndex();
    KnnIndex(const KnnIndex&) = delete;
    KnnIndex& operator=(const KnnIndex&) = delete;

    // The min(k, count) nearest points to `query` (squared L2), nearest first, into `out`.
    // eps = 0: exact in this space, so the answer depends on the data only. Thread-safe.
    void knn(const float* query, std::size_t k, std::vector<std::size_t>& out) const;

    std::size_t size() const { return count_; }
    int dims() const { return dims_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::size_t count_ = 0;
    int dims_ = 0;
};

}  // namespace lvst::synth::detail
