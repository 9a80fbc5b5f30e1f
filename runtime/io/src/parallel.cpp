#include <lvst/io/parallel.hpp>

#include <algorithm>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace lvst {

int default_thread_count() {
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(std::size_t count, int threads, std::size_t grain,
                  const std::function<void(std::size_t, std::size_t)>& body) {
    if (count == 0) return;
    grain = std::max<std::size_t>(grain, 1);
    if (threads <= 0) threads = default_thread_count();
    if (threads == 1 || count <= grain) {
        body(0, count);
        return;
    }
    // simple_partitioner with a fixed grain: chunk boundaries depend only on (count, grain),
    // never on timing, so per-chunk work is the same in every run.
    tbb::task_arena arena(threads);
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, count, grain),
            [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); },
            tbb::simple_partitioner());
    });
}

ParallelFor parallel_over(int threads) {
    return [threads](std::size_t count, std::size_t grain, const RangeBody& body) {
        parallel_for(count, threads, grain, body);
    };
}

}  // namespace lvst
