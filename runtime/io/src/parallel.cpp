#include <lvst/io/parallel.hpp>

#include <algorithm>
#include <map>
#include <mutex>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace lvst {

int default_thread_count() {
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

namespace {

// One arena per thread count, made on first use and kept. An arena made per call costs its
// set-up and its workers' hand-over on every loop, and a fit runs hundreds of thousands of
// short loops (a 64x64 fit on two threads: 52.3 s with an arena per call, 49.8 s with these,
// the same material).
// The arenas are never destroyed: their workers may still be leaving at exit, after static
// destructors would have run.
tbb::task_arena& arena_for(int threads) {
    static std::mutex mutex;
    static auto* arenas = new std::map<int, tbb::task_arena*>;
    const std::lock_guard lock(mutex);
    tbb::task_arena*& arena = (*arenas)[threads];
    if (!arena) arena = new tbb::task_arena(threads);
    return *arena;
}

}  // namespace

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
    arena_for(threads).execute([&] {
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
