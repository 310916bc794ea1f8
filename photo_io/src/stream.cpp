// SPDX-License-Identifier: Apache-2.0
// The photo stream of photo_io/stream.hpp: a fixed pool of workers stepping through the bands.
#include "ptm/photo_io/stream.hpp"

#include <algorithm>
#include <atomic>
#include <barrier>
#include <exception>
#include <mutex>
#include <thread>

#include "ptm/error.hpp"

namespace ptm::photo_io {
namespace {

std::string depthName(ptm::SampleType t) {
    return t == ptm::SampleType::U8 ? "8-bit" : t == ptm::SampleType::U16 ? "16-bit" : "32-bit float";
}

std::string layout(const ImageReader& r) {
    return std::to_string(r.width()) + "x" + std::to_string(r.height()) + ", " + std::to_string(r.channels()) +
           " channels, " + depthName(r.type());
}

// Buffers for one band of every photo.
struct Band {
    std::vector<std::vector<std::uint8_t>> data;
    std::vector<ptm::ImageView> views;
};

}  // namespace

PhotoStack::PhotoStack(const std::vector<std::string>& paths) {
    if (paths.empty()) throw Error("no photos to stream");
    for (const auto& p : paths) readers_.push_back(openImage(p));
    const auto& first = *readers_[0];
    for (const auto& r : readers_)
        if (r->width() != first.width() || r->height() != first.height() || r->channels() != first.channels() ||
            r->type() != first.type())
            throw Error(layout(*r) + ": differs from " + first.path() + " (" + layout(first) +
                            "; all photos need the same size, channels and sample depth)",
                        r->path());
}
PhotoStack::~PhotoStack() = default;
int PhotoStack::width() const { return readers_[0]->width(); }
int PhotoStack::height() const { return readers_[0]->height(); }
int PhotoStack::channels() const { return readers_[0]->channels(); }
ptm::SampleType PhotoStack::type() const { return readers_[0]->type(); }
std::size_t PhotoStack::size() const { return readers_.size(); }

// Step k holds task 0, consuming band k-1, and tasks 1..n, decoding band k into the other
// buffer; the workers take tasks in order (so the consumer starts first) and meet at a barrier
// between steps. The workers live for the whole stream: no thread is started per band.
void streamPhotos(PhotoStack& stack, const ptm::Exec& exec,
                  const std::function<void(std::span<const ptm::ImageView>, int)>& consume, int bandRows) {
    if (bandRows < 1) throw Error("streamPhotos: bandRows must be at least 1");
    auto& readers = stack.readers_;
    const int h = stack.height(), n = int(readers.size());
    const int bandCount = (h + bandRows - 1) / bandRows;
    Band bands[2];
    for (auto& b : bands) {
        for (const auto& r : readers) b.data.emplace_back(r->rowBytes() * std::size_t(bandRows));
        b.views.resize(readers.size());  // here, not in the decoding tasks, which run on several threads
    }
    auto rowsOf = [&](int band) { return std::min(bandRows, h - band * bandRows); };
    auto decode = [&](int band, std::size_t i) {
        Band& b = bands[band % 2];
        auto& r = *readers[i];
        r.readRows(b.data[i].data(), rowsOf(band));
        b.views[i] = ptm::ImageView::packed(b.data[i].data(), r.width(), rowsOf(band), r.channels(), r.type());
    };
    const int threads = std::max(1, std::min(n + 1, ptm::resolveThreads(exec.threads)));
    int step = 0;
    bool stop = false;  // written by the barrier's completion only, so every worker sees the same value
    std::atomic<int> nextTask{0};
    std::atomic<bool> failed{false}, cancelled{false};
    std::exception_ptr error;
    std::mutex errorLock;
    std::barrier stepDone(threads, [&]() noexcept {
        ++step;
        stop = step > bandCount || failed || cancelled;
        nextTask.store(0, std::memory_order_relaxed);
    });
    auto work = [&](bool caller) {
        while (!stop) {
            const int k = step;
            for (int i; (i = nextTask.fetch_add(1, std::memory_order_relaxed)) <= n && !failed;) {
                try {
                    if (i == 0) {
                        if (k > 0) consume(bands[(k - 1) % 2].views, (k - 1) * bandRows);
                    } else if (k < bandCount) {
                        decode(k, std::size_t(i - 1));
                    }
                } catch (...) {
                    const std::lock_guard lock(errorLock);
                    if (!error) error = std::current_exception();
                    failed = true;
                }
            }
            stepDone.arrive_and_wait();
            // Progress from the calling thread once a step is over (bands 0..step-2 consumed); a
            // cancel is seen by the next step's end.
            if (caller && step > 1 && !failed && exec.progress &&
                !exec.progress(double(std::min(h, (step - 1) * bandRows)) / double(h)))
                cancelled = true;
        }
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < threads; ++k) pool.emplace_back(work, false);
    work(true);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
    if (cancelled) throw ptm::Cancelled();
}

}  // namespace ptm::photo_io
