// SPDX-License-Identifier: Apache-2.0
#pragma once
// The one helper every core loop uses for threads. Work [0, n) is cut into chunks of
// `grain` items; chunk boundaries depend only on n and grain, never on the thread count,
// so any per-chunk result (and any reduction done in chunk order) is thread-count independent.

#include <cstdint>
#include <functional>

#include "ptm/exec.hpp"

namespace ptm::detail {

/// Calls fn(begin, end) for each chunk [begin, end) of [0, n), from up to exec.threads threads.
/// Progress is reported (and cancellation honoured) from the calling thread between chunks;
/// on cancel throws ptm::Cancelled after all workers stopped. An exception thrown by fn is
/// rethrown in the caller: the one of the lowest failing chunk, whatever the thread count
/// (chunks not yet started are skipped).
void parallelFor(std::int64_t n, std::int64_t grain, const Exec& exec,
                 const std::function<void(std::int64_t begin, std::int64_t end)>& fn);

/// Number of chunks parallelFor uses for (n, grain): index results per chunk with it.
inline std::int64_t chunkCount(std::int64_t n, std::int64_t grain) { return grain <= 0 ? 0 : (n + grain - 1) / grain; }

}  // namespace ptm::detail
