#pragma once
// Parallel loops with an explicit thread count (no hidden global state), on oneTBB. Work is split
// into fixed chunks, so any result that is written per index is independent of the thread count.
#include <cstddef>
#include <functional>

#include <lvst/runtime/parallel_hook.hpp>

namespace lvst {

// Number of hardware threads; used when a caller passes threads <= 0.
int default_thread_count();

// Calls body(begin, end) over [0, count) in chunks of `grain`, on up to `threads` threads
// (threads <= 0: all hardware threads; 1: runs inline on the caller's thread).
void parallel_for(std::size_t count, int threads, std::size_t grain,
                  const std::function<void(std::size_t begin, std::size_t end)>& body);

// The runtime's ParallelFor hook over parallel_for() with `threads` threads (<= 0: all, 1:
// inline), for tools and tests that hand the runtime their thread count.
ParallelFor parallel_over(int threads);

}  // namespace lvst
