// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file exec.hpp
/// How long-running core operations are executed: threads and progress.

#include <functional>

namespace ptm {

/// Progress callback: receives the fraction done in [0, 1]; return false to cancel
/// (the operation then throws ptm::Cancelled). Called from the calling thread only.
using ProgressFn = std::function<bool(double fraction)>;

/// Execution options accepted by every operation that can take long.
/// Results never depend on `threads`: work is split into fixed chunks whose
/// boundaries depend only on the problem size.
struct Exec {
    int threads = 0;      ///< worker threads; 0 = all hardware threads
    ProgressFn progress;  ///< optional progress / cancel callback
};

/// The number of threads `threads` resolves to (0 -> hardware concurrency, at least 1).
int resolveThreads(int threads);

}  // namespace ptm
