#pragma once
// The runtime owns no threads: an engine has its own job system, and a library that starts a
// pool of its own competes with it. Functions that can split their work take a ParallelFor,
// the caller's way of running independent ranges; an empty one runs everything on the calling
// thread. (lvst::parallel_over() in lvst::io adapts oneTBB with a thread count.)
#include <cstddef>
#include <functional>

namespace lvst {

// body(begin, end) for work items [begin, end); ranges are disjoint and never shared.
using RangeBody = std::function<void(std::size_t begin, std::size_t end)>;

// Must call `body` over disjoint ranges that together cover [0, count) exactly once, on any
// threads in any order, and return when every call has returned. `grain` is the smallest
// range worth a task of its own (a hint). Results never depend on how the work was split:
// every item writes only its own outputs.
using ParallelFor =
    std::function<void(std::size_t count, std::size_t grain, const RangeBody& body)>;

// Runs a ParallelFor, or the whole range inline when `parallel` is empty.
inline void run_parallel(const ParallelFor& parallel, std::size_t count, std::size_t grain,
                         const RangeBody& body) {
    if (count == 0) return;
    if (parallel)
        parallel(count, grain, body);
    else
        body(0, count);
}

}  // namespace lvst
