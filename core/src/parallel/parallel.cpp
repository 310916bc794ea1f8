#include "parallel/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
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
namespace {

// Worker threads kept for the process's lifetime: starting threads for every parallel region
// cost ~33 µs a call, 10-15% of a 512² relight and of a synthesis (thousands of regions).
// A region is a Job: the caller posts it, runs the work itself, then withdraws the job and waits
// only for the helpers that actually joined, so a region never waits on a busy pool (nested and
// concurrent regions make progress on their callers' threads).
// Idle workers spin for a short while before sleeping, and callers spin before blocking on
// their helpers: waking a sleeping thread took longer on this VM than many regions last (the
// caller had finished every chunk before its helper woke up).
class Pool {
public:
    struct Job {
        Job(const std::function<void()>* w, int helpers) : work(w), slots(helpers) {}
        const std::function<void()>* work;
        int slots;                    // helpers that may still join (under the mutex)
        std::atomic<int> active{0};   // helpers running it (changed under the mutex)
        std::condition_variable finished;
    };

    // Runs `work` on the calling thread and on up to `helpers` pool threads.
    void run(const std::function<void()>& work, int helpers) {
        Job job(&work, helpers);
        bool wake = false;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            while (int(workers_.size()) < std::min(helpers, kMaxWorkers)) workers_.emplace_back([this] { serve(); });
            queue_.push_back(&job);
            queued_.fetch_add(1, std::memory_order_release);
            wake = sleepers_ > 0;
        }
        if (wake) wake_.notify_all();
        // Even if the caller's share throws (a progress callback may), the job must be withdrawn
        // and its helpers finished before it goes out of scope.
        std::exception_ptr error;
        try {
            work();
        } catch (...) {
            error = std::current_exception();
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (const auto it = std::find(queue_.begin(), queue_.end(), &job); it != queue_.end()) {
                queue_.erase(it);
                queued_.fetch_sub(1, std::memory_order_relaxed);
            }
        }
        spinWhile([&] { return job.active.load(std::memory_order_acquire) != 0; });
        // Taking the lock also waits out a helper still inside its final notify.
        std::unique_lock<std::mutex> lock(mutex_);
        job.finished.wait(lock, [&] { return job.active.load(std::memory_order_relaxed) == 0; });
        if (error) std::rethrow_exception(error);
    }

    static Pool& instance() {
        static Pool* pool = new Pool;  // never destroyed: workers may still wait at exit
        return *pool;
    }

private:
    static constexpr int kMaxWorkers = 256;

    // Spins while `busy()` for up to ~200 µs (checking the clock every 64 rounds).
    template <typename Busy>
    static void spinWhile(Busy&& busy) {
        const auto start = std::chrono::steady_clock::now();
        for (int round = 1; busy(); ++round) {
#if defined(__x86_64__) || defined(__i386__)
            __builtin_ia32_pause();
#endif
            if (round % 64 == 0 && std::chrono::steady_clock::now() - start > std::chrono::microseconds(200)) return;
        }
    }

    void serve() {
        for (;;) {
            spinWhile([&] { return queued_.load(std::memory_order_acquire) == 0; });
            std::unique_lock<std::mutex> lock(mutex_);
            ++sleepers_;
            wake_.wait(lock, [&] { return !queue_.empty(); });
            --sleepers_;
            Job* job = queue_.front();
            if (--job->slots == 0) {
                queue_.pop_front();
                queued_.fetch_sub(1, std::memory_order_relaxed);
            }
            job->active.fetch_add(1, std::memory_order_relaxed);
            lock.unlock();
            (*job->work)();
            lock.lock();
            if (job->active.fetch_sub(1, std::memory_order_release) == 1) job->finished.notify_all();
        }
    }

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<Job*> queue_;
    std::atomic<int> queued_{0};  // queue_.size(), readable without the mutex (for spinning)
    int sleepers_ = 0;            // workers blocked on wake_
    std::vector<std::thread> workers_;
};

}  // namespace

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

    if (threads <= 1) {
        work(true);
    } else {
        // Helpers never report progress, so the caller's own loop is the one that does.
        const std::thread::id caller = std::this_thread::get_id();
        const std::function<void()> body = [&] { work(std::this_thread::get_id() == caller); };
        Pool::instance().run(body, threads - 1);
    }
    if (failure) std::rethrow_exception(failure);
    if (exec.progress && done.load() == chunks) exec.progress(1.0);
}

}  // namespace detail
}  // namespace ptm
