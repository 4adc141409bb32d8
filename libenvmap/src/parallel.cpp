#include "envmap/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace envmap {

int resolveThreads(int threads) {
    const unsigned hw = std::thread::hardware_concurrency();
    const int cores = hw ? int(std::min(hw, 1u << 20)) : 1;
    if (threads > 0) return std::min(threads, kMaxThreadsPerCore * cores);
    return cores;
}

void parallelFor(std::int64_t count, int threads,
                 const std::function<void(std::int64_t, std::int64_t, int)>& body, std::int64_t grain,
                 const std::function<bool()>& cancel) {
    if (count <= 0) return;
    const int n = int(std::min<std::int64_t>(resolveThreads(threads), count));
    if (grain <= 0) grain = std::max<std::int64_t>(1, count / (std::int64_t(n) * 16));
    if (n == 1) {
        for (std::int64_t b = 0; b < count; b += grain) {
            if (cancel && cancel()) return;
            body(b, std::min(count, b + grain), 0);
        }
        return;
    }
    // Chunks are handed out dynamically, but each chunk's range is fixed, so what is computed
    // for an item never depends on which worker ran it.
    std::atomic<std::int64_t> next{0};
    std::atomic<bool> stop{false};
    std::exception_ptr error;
    std::mutex errorMutex;
    auto worker = [&](int w) {
        for (;;) {
            if (stop.load(std::memory_order_relaxed)) return;
            std::int64_t b = next.fetch_add(grain);
            if (b >= count) return;
            if (cancel && cancel()) { stop = true; return; }
            try {
                body(b, std::min(count, b + grain), w);
            } catch (...) {
                std::lock_guard<std::mutex> lock(errorMutex);
                if (!error) error = std::current_exception();
                stop = true;
                return;
            }
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(n - 1);
    for (int w = 1; w < n; ++w) pool.emplace_back(worker, w);
    worker(0);
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace envmap
