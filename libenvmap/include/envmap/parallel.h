// Parallel loops without a global pool: each call starts `threads` workers (0 = all
// hardware threads) that take fixed, contiguous row ranges, so results never depend on the
// thread count. Per-thread state is reduced by the caller in worker order.
#pragma once

#include "envmap/export.h"

#include <cstdint>
#include <functional>

namespace envmap {

// The number of workers a thread count gives: `threads`, or the hardware threads for 0; at
// most kMaxThreadsPerCore times the hardware threads (and at least that many, 4, on any
// machine), since more workers only cost memory (per-worker state) and start-up time.
inline constexpr int kMaxThreadsPerCore = 4;
ENVMAP_API int resolveThreads(int threads);

// Calls body(begin, end, worker) for disjoint chunks covering [0, count). Chunks are
// `grain` items (0 = choose). Exceptions thrown by body are rethrown (the first one) after
// all workers stop. `cancel`, polled between chunks, stops early when it returns true.
ENVMAP_API void parallelFor(std::int64_t count, int threads,
                 const std::function<void(std::int64_t begin, std::int64_t end, int worker)>& body,
                 std::int64_t grain = 0, const std::function<bool()>& cancel = {});

}  // namespace envmap
