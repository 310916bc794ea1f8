// SPDX-License-Identifier: Apache-2.0
#include "parallel/parallel.hpp"

#include <algorithm>
#include <atomic>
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
// Nobody spins: idle workers sleep on a condition variable, and a caller blocks only while a
// helper that joined is still running its share. On a machine shared with other processes a
// spinning thread takes the core a waiting thread needs (spin-waiting was ~19 % of a
// synthesis's CPU under load); a helper woken too late for a short region finds the job
// withdrawn and sleeps again, and the caller has done the work alone meanwhile.
class Pool {
public:
    struct Job {
        Job(const std::function<void()>* w, int helpers) : work(w), slots(helpers) {}
        const std::function<void()>* work;
        int slots;       // helpers that may still join (under the mutex)
        int active = 0;  // helpers running it (under the mutex)
        std::condition_variable finished;
    };

    // Runs `work` on the calling thread and on up to `helpers` pool threads.
    void run(const std::function<void()>& work, int helpers) {
        Job job(&work, helpers);
        int wake = 0;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            while (int(workers_.size()) < std::min(helpers, kMaxWorkers)) workers_.emplace_back([this] { serve(); });
            queue_.push_back(&job);
            wake = std::min(sleepers_, helpers);
        }
        // One wake-up per helper wanted (not notify_all: a 2-helper region must not wake 15 workers).
        for (int i = 0; i < wake; ++i) wake_.notify_one();
        // Even if the caller's share throws (a progress callback may), the job must be withdrawn
        // and its helpers finished before it goes out of scope.
        std::exception_ptr error;
        try {
            work();
        } catch (...) {
            error = std::current_exception();
        }
        {
            std::unique_lock<std::mutex> lock(mutex_);
            if (const auto it = std::find(queue_.begin(), queue_.end(), &job); it != queue_.end()) queue_.erase(it);
            job.finished.wait(lock, [&] { return job.active == 0; });
        }
        if (error) std::rethrow_exception(error);
    }

    static Pool& instance() {
        static Pool* pool = new Pool;  // never destroyed: workers may still wait at exit
        return *pool;
    }

private:
    static constexpr int kMaxWorkers = 256;

    void serve() {
        std::unique_lock<std::mutex> lock(mutex_);
        for (;;) {
            ++sleepers_;
            wake_.wait(lock, [&] { return !queue_.empty(); });
            --sleepers_;
            Job* job = queue_.front();
            if (--job->slots == 0) queue_.pop_front();
            ++job->active;
            lock.unlock();
            (*job->work)();
            lock.lock();
            // Notified under the mutex: the caller cannot see active == 0 and destroy the job
            // before this call has returned.
            if (--job->active == 0) job->finished.notify_all();
        }
    }

    std::mutex mutex_;
    std::condition_variable wake_;
    std::deque<Job*> queue_;
    int sleepers_ = 0;  // workers blocked on wake_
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
