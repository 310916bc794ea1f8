// SPDX-License-Identifier: Apache-2.0
// relight through the module (CV_32FC(9) Mat -> BGR Mat) vs the core directly, same PTM, same
// thread count, alternating in one loop. Two references:
//  - Planar: the core on its own planar Ptm (its fastest input);
//  - SameLayout: the core on the module's interleaved BGR buffer through CoeffView::interleaved,
//    i.e. exactly the call the module makes: the difference is the module's own overhead.
// Sizes: 128² fits the L2 cache (the arithmetic alone), 512² the L3, 1024² streams from memory.
// Target: module <= 1.2x core. Arguments: size, threads (0 = OpenCV's default, both sides); on
// a loaded 2-core machine the 1-thread runs are the steadier figures.
// Relighter*_Planar: the prepared cv::ptm::Relighter (planar copy made once, outside the loop)
// against the core on its planar Ptm writing the same BGR rows. Target: <= 1.05x at every size,
// 1 and 2 threads.

#include "perf_precomp.hpp"

#include "ptm/relight.hpp"

namespace opencv_perf {
namespace {

const cv::Vec3f kLight(0.3f, 0.4f, 0.866f);

// Sets OpenCV's thread count for the module (and the core call) for one benchmark, then restores it.
class ThreadScope {
public:
    explicit ThreadScope(int threads) : saved_(cv::getNumThreads()) {
        if (threads > 0) cv::setNumThreads(threads);
    }
    ~ThreadScope() { cv::setNumThreads(saved_); }
    ThreadScope(const ThreadScope&) = delete;
    ThreadScope& operator=(const ThreadScope&) = delete;

private:
    int saved_;
};

/// What the module side of a comparison calls.
enum class ModuleCall { Function, Relighter };

template <class T>
void relightRatio(benchmark::State& state, bool planar, ::ptm::PtmFormat kind = ::ptm::PtmFormat::Lrgb,
                  ModuleCall call = ModuleCall::Function) {
    const ThreadScope threads(int(state.range(1)));
    const PtmPair p = makePtmPair(int(state.range(0)), kind);
    const int channels = ::ptm::planeCount(kind);
    int order[18];  // core plane -> Mat channel
    for (int q = 0; q < channels; ++q) order[q] = matChannel(kind, q);
    const ::ptm::CoeffView view = planar ? ::ptm::CoeffView::of(p.core)
                                         : ::ptm::CoeffView::interleaved(p.mat.ptr<float>(), p.mat.cols, p.mat.rows,
                                                                         kind, channels, p.mat.cols * channels, order);
    const int depth = cv::DataType<T>::depth;
    cv::Mat coreOut(p.mat.size(), CV_MAKETYPE(depth, 3)), out;
    ::ptm::Exec exec;
    exec.threads = cv::getNumThreads();
    // The core writes BGR like the module wherever the module's exact call is the reference; the
    // planar reference of relight() writes the core's own RGB.
    const bool bgrOut = !planar || call == ModuleCall::Relighter;
    const cv::Ptr<cv::ptm::Relighter> relighter =
        call == ModuleCall::Relighter ? cv::ptm::createRelighter(p.mat) : cv::Ptr<cv::ptm::Relighter>();
    compareAlternately(
        state,
        [&] {
            ::ptm::relight(view, {kLight[0], kLight[1], kLight[2]}, {},
                           ::ptm::RgbBuffer<T>{coreOut.ptr<T>(), 3 * coreOut.cols, bgrOut}, exec);
        },
        [&] {
            if (relighter)
                relighter->relight(kLight, out, cv::ptm::RELIGHT_DEFAULT, depth);
            else
                cv::ptm::relight(p.mat, kLight, out, cv::ptm::RELIGHT_DEFAULT, depth);
        });
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.mat.total()) * 2);
}

void BM_Relight8_Planar(benchmark::State& state) { relightRatio<std::uint8_t>(state, true); }
void BM_Relight8_SameLayout(benchmark::State& state) { relightRatio<std::uint8_t>(state, false); }
void BM_RelightFloat_Planar(benchmark::State& state) { relightRatio<float>(state, true); }
void BM_RelightFloat_SameLayout(benchmark::State& state) { relightRatio<float>(state, false); }
// RGB PTMs (CV_32FC(18): a0..a5 of B, then of G, then of R), 8-bit output.
void BM_Relight8Rgb_Planar(benchmark::State& state) { relightRatio<std::uint8_t>(state, true, ::ptm::PtmFormat::Rgb); }
void BM_Relight8Rgb_SameLayout(benchmark::State& state) {
    relightRatio<std::uint8_t>(state, false, ::ptm::PtmFormat::Rgb);
}

void BM_Relighter8_Planar(benchmark::State& state) {
    relightRatio<std::uint8_t>(state, true, ::ptm::PtmFormat::Lrgb, ModuleCall::Relighter);
}
void BM_RelighterFloat_Planar(benchmark::State& state) {
    relightRatio<float>(state, true, ::ptm::PtmFormat::Lrgb, ModuleCall::Relighter);
}
void BM_Relighter8Rgb_Planar(benchmark::State& state) {
    relightRatio<std::uint8_t>(state, true, ::ptm::PtmFormat::Rgb, ModuleCall::Relighter);
}

void sizesAndThreads(benchmark::internal::Benchmark* b) {
    for (int size : {128, 512, 1024})
        for (int threads : {1, 0}) b->Args({size, threads});
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

// The Relighter's target names thread counts: 1 and 2 (this machine's cores), not "the default".
void sizesAndOneTwoThreads(benchmark::internal::Benchmark* b) {
    for (int size : {128, 512, 1024})
        for (int threads : {1, 2}) b->Args({size, threads});
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

BENCHMARK(BM_Relight8_Planar)->Apply(sizesAndThreads);
BENCHMARK(BM_Relight8_SameLayout)->Apply(sizesAndThreads);
BENCHMARK(BM_RelightFloat_Planar)->Apply(sizesAndThreads);
BENCHMARK(BM_RelightFloat_SameLayout)->Apply(sizesAndThreads);
BENCHMARK(BM_Relight8Rgb_Planar)->Apply(sizesAndThreads);
BENCHMARK(BM_Relight8Rgb_SameLayout)->Apply(sizesAndThreads);
BENCHMARK(BM_Relighter8_Planar)->Apply(sizesAndOneTwoThreads);
BENCHMARK(BM_RelighterFloat_Planar)->Apply(sizesAndOneTwoThreads);
BENCHMARK(BM_Relighter8Rgb_Planar)->Apply(sizesAndOneTwoThreads);

}  // namespace
}  // namespace opencv_perf
