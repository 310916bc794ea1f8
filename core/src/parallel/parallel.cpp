#include "parallel/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "ptm/error.hpp"

namespace ptm {

int resolveThreads(int threads) {
    if (threads > 0) return threads;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw == 0 ? 1 : int(hw);
}

namespace detail {

void parallelFor(std::int64_t n, std::int64_t grain, const Exec& exec,
                 const std::function<void(std::int64_t, std::int64_t)>& fn) {
    if (n <= 0) return;
    grain = std::max<std::int64_t>(grain, 1);
    const std::int64_t chunks = chunkCount(n, grain);
    const int threads = int(std::min<std::int64_t>(resolveThreads(exec.threads), chunks));

    std::atomic<std::int64_t> next{0}, done{0};
    std::atomic<bool> stop{false};
    // The error reported is the one of the lowest failing chunk: chunks are handed out in
    // increasing order and every chunk below a failed one has already started, so that chunk
    // (and its message) does not depend on the thread count or on timing.
    std::exception_ptr failure;
    std::int64_t failureChunk = chunks;
    std::mutex failureMutex;

    auto work = [&](bool reportProgress) {
        for (;;) {
            if (stop.load(std::memory_order_relaxed)) return;
            const std::int64_t c = next.fetch_add(1, std::memory_order_relaxed);
            if (c >= chunks) return;
            try {
                fn(c * grain, std::min(n, (c + 1) * grain));
            } catch (...) {
                std::lock_guard<std::mutex> lock(failureMutex);
                if (c < failureChunk) {
                    failure = std::current_exception();
                    failureChunk = c;
                }
                stop = true;
                return;
            }
            const std::int64_t finished = done.fetch_add(1, std::memory_order_relaxed) + 1;
            if (reportProgress && exec.progress && !exec.progress(double(finished) / double(chunks))) {
                stop = true;
                std::lock_guard<std::mutex> lock(failureMutex);
                failure = std::make_exception_ptr(Cancelled());  // a cancel outranks any error
                failureChunk = -1;
                return;
            }
        }
    };

    std::vector<std::thread> pool;
    pool.reserve(std::size_t(threads > 0 ? threads - 1 : 0));
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, false);
    work(true);
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
    if (exec.progress && done.load() == chunks) exec.progress(1.0);
}

}  // namespace detail
}  // namespace ptm
