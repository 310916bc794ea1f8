// SPDX-License-Identifier: Apache-2.0
// Relighting speed: a 4096x4096 PTM in memory to 8-bit RGB, fast kernels (1 and 2 threads)
// against the plain reference loop, in one run. Also the interleaved (OpenCV CV_32FC(9), BGR)
// view, float output (LRGB) and the RGB kind. Prints fast/reference ratios and
// interleaved/planar ratios at the end.
//
//   bench_relight [--benchmark_filter=...]        (PTMKIT_BENCH_SIZE=1024 for a quick run)

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "parallel/parallel.hpp"
#include "ptm/relight.hpp"
#include "ptm/simd.hpp"
#include "ptm_test/synthetic.hpp"
#include "relight/reference.hpp"
#include "relight/relight_internal.hpp"
#include "simd/simd.hpp"

namespace {

using namespace ptm;

int benchSize() {
    const char* s = std::getenv("PTMKIT_BENCH_SIZE");
    const int n = s ? std::atoi(s) : 0;
    return n > 0 ? n : 4096;
}

// One big input at a time (a 4096^2 RGB PTM is 1.2 GB): the current one is replaced on demand.
struct Input {
    std::string key;
    std::unique_ptr<Ptm> planar;
    // OpenCV layout: 9 or 18 channels, colour B,G,R. A plain heap buffer (4 KB pages, not 64-byte
    // aligned), unlike the Ptm planes: opencv_perf_ptm gives both the same memory instead.
    std::vector<float> interleaved;
    CoeffView view;
};

const Input& input(PtmFormat kind, bool interleaved) {
    static Input cur;
    const std::string key = std::to_string(int(kind)) + (interleaved ? "i" : "p");
    if (cur.key == key) return cur;
    cur = Input{};
    const int n = benchSize(), planes = planeCount(kind);
    // Plausible random pixels (some clamp) from the test-support library's cheap generator.
    cur.planar = std::make_unique<Ptm>(::ptm::test::cheapRandomPtm(n, n, kind));
    if (!interleaved) {
        cur.view = CoeffView::of(*cur.planar);
    } else {
        // OpenCV layout (colours B,G,R), rows packed; the planar copy is dropped.
        ::ptm::test::Interleaved bgr = ::ptm::test::interleaveBgr(*cur.planar, 0, 0);
        cur.planar.reset();
        cur.interleaved = std::move(bgr.data);
        cur.view = CoeffView::interleaved(cur.interleaved.data(), n, n, kind, planes, bgr.rowStride, bgr.order.data());
    }
    cur.key = key;
    return cur;
}

template <class T = std::uint8_t>
void setCounters(benchmark::State& state, PtmFormat kind) {
    const double pixels = double(benchSize()) * benchSize();
    const double bytesPerPixel = 4.0 * planeCount(kind) + 3.0 * sizeof(T);  // float planes read + RGB written
    state.SetItemsProcessed(std::int64_t(state.iterations() * pixels));
    state.SetBytesProcessed(std::int64_t(state.iterations() * pixels * bytesPerPixel));
    state.counters["Mpx/s"] = benchmark::Counter(state.iterations() * pixels / 1e6, benchmark::Counter::kIsRate);
    state.counters["B/px"] = bytesPerPixel;
}

template <class T = std::uint8_t>
void runFast(benchmark::State& state, PtmFormat kind, bool interleaved) {
    const Input& in = input(kind, interleaved);
    const int n = benchSize();
    std::vector<T> out(std::size_t(n) * n * 3, T(1));  // touched before timing
    const RgbBuffer<T> buf{out.data(), std::ptrdiff_t(n) * 3, interleaved};
    const Exec exec{int(state.range(0)), {}};
    for (auto _ : state) {
        relight(in.view, {0.3f, -0.2f, 0.9f}, {}, buf, exec);
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    setCounters<T>(state, kind);
}

void runReference(benchmark::State& state, PtmFormat kind) {
    const Input& in = input(kind, false);
    const int n = benchSize();
    std::vector<std::uint8_t> out(std::size_t(n) * n * 3, 1);
    for (auto _ : state) {
        detail::relightReference(in.view, {0.3f, -0.2f, 0.9f},
                                 RgbBuffer<std::uint8_t>{out.data(), std::ptrdiff_t(n) * 3});
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    setCounters(state, kind);
}

// The streaming-read bandwidth the relight is measured against: every float of the planar
// LRGB input read once (an OR over its words: one cheap operation per load, so memory is the
// limit), in the relight's chunks of rows, from the same threads. Counters as for a relight, so
// the ratio of read rates is the ratio of Mpx/s; bytes/s counts reads only.
void BM_ReadBandwidth_Lrgb(benchmark::State& state) {
    const Input& in = input(PtmFormat::Lrgb, false);
    const int n = benchSize(), planes = planeCount(PtmFormat::Lrgb);
    const Exec exec{int(state.range(0)), {}};
    std::vector<std::uint32_t> sink(std::size_t(planes) * n);
    for (auto _ : state) {
        detail::parallelFor(std::int64_t(planes) * n, 64, exec, [&](std::int64_t r0, std::int64_t r1) {
            for (std::int64_t r = r0; r < r1; ++r) {
                const float* row = in.view.base[r / n] + std::ptrdiff_t(r % n) * in.view.rowStride;
                const auto* words = reinterpret_cast<const std::uint32_t*>(row);
                std::uint32_t acc = 0;
                for (int i = 0; i < n; ++i) acc |= words[i];
                sink[std::size_t(r)] = acc;
            }
        });
        benchmark::DoNotOptimize(sink.data());
        benchmark::ClobberMemory();
    }
    const double pixels = double(n) * n;
    state.SetItemsProcessed(std::int64_t(state.iterations() * pixels));
    state.SetBytesProcessed(std::int64_t(state.iterations() * pixels * 4.0 * planes));
    state.counters["Mpx/s"] = benchmark::Counter(state.iterations() * pixels / 1e6, benchmark::Counter::kIsRate);
}

void BM_Reference_Lrgb8(benchmark::State& s) { runReference(s, PtmFormat::Lrgb); }
void BM_Relight_Lrgb8(benchmark::State& s) { runFast(s, PtmFormat::Lrgb, false); }
void BM_Relight_Lrgb8_Interleaved(benchmark::State& s) { runFast(s, PtmFormat::Lrgb, true); }
void BM_Relight_LrgbFloat(benchmark::State& s) { runFast<float>(s, PtmFormat::Lrgb, false); }
void BM_Relight_LrgbFloat_Interleaved(benchmark::State& s) { runFast<float>(s, PtmFormat::Lrgb, true); }
void BM_Reference_Rgb8(benchmark::State& s) { runReference(s, PtmFormat::Rgb); }
void BM_Relight_Rgb8(benchmark::State& s) { runFast(s, PtmFormat::Rgb, false); }
void BM_Relight_Rgb8_Interleaved(benchmark::State& s) { runFast(s, PtmFormat::Rgb, true); }

// Registration order groups the runs by input, so each big input is built once.
BENCHMARK(BM_Reference_Lrgb8)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_ReadBandwidth_Lrgb)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_Relight_Lrgb8)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_Relight_LrgbFloat)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_Relight_Lrgb8_Interleaved)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Relight_LrgbFloat_Interleaved)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Reference_Rgb8)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_Relight_Rgb8)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_Relight_Rgb8_Interleaved)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// The split of packed 9-channel pixels (the OpenCV CV_32FC(9) layout) into planar rows of 4096,
// as the interleaved relight runs it, from cache (16384 pixels: the kernel, not the memory);
// range(0) = 1 forces the scalar level (the element copy).
void BM_SplitPixels9(benchmark::State& state) {
    std::optional<simd::ForceLevel> force;
    if (state.range(0) == 1) force.emplace(simd::Level::Scalar);
    const int n = 1 << 14, row = 4096;
    std::vector<float> src(std::size_t(9) * n, 0.5f), dst(std::size_t(9) * row);
    float* rows[9];
    for (int c = 0; c < 9; ++c) rows[c] = dst.data() + std::size_t(c) * row;
    const auto& k = detail::relightKernels();
    for (auto _ : state) {
        for (int i = 0; i < n; i += row) k.split9(src.data() + std::size_t(9) * i, row, rows);
        benchmark::DoNotOptimize(dst.data());
    }
    state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_SplitPixels9)->ArgName("scalar")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// Console output plus the fast/reference throughput ratios and the interleaved/planar time
// ratios, by wall clock and by CPU time (the CPU column, all threads of the process: on a loaded
// machine the wall clock also counts time spent waiting for a core).
class RatioReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs) {
            // With --benchmark_repetitions, the median stands for the benchmark.
            if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
            if (auto it = r.counters.find("Mpx/s"); it != r.counters.end()) mpx_[r.run_name.str()] = it->second;
            times_[r.run_name.str()] = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
        }
        ConsoleReporter::ReportRuns(runs);
    }
    void Finalize() override {
        ConsoleReporter::Finalize();
        std::printf("\nthroughput ratios (fast / plain reference loop, 1 thread):\n");
        for (const auto& [name, v] : mpx_) {
            const bool rgb = name.find("Rgb8") != std::string::npos && name.find("Lrgb8") == std::string::npos;
            // Run names carry suffixes (/process_time/real_time): the reference is found by prefix.
            const std::string refPrefix = rgb ? "BM_Reference_Rgb8/" : "BM_Reference_Lrgb8/";
            const auto ref = mpx_.lower_bound(refPrefix);
            const bool haveRef = ref != mpx_.end() && ref->first.rfind(refPrefix, 0) == 0;
            // (the reference loop writes bytes: float output has no reference to compare with)
            const bool bytes = name.find("Float") == std::string::npos;
            if (name.rfind("BM_Relight", 0) != 0 || !bytes || !haveRef) continue;
            std::printf("  %-44s %8.1f Mpx/s  = %5.2fx reference\n", name.c_str(), v, v / ref->second);
        }
        std::printf("\nplanar LRGB relight / streaming read of its coefficients (read rates, same threads):\n");
        for (const char* threads : {"1", "2"}) {
            const auto bw = mpx_.lower_bound(std::string("BM_ReadBandwidth_Lrgb/") + threads + "/");
            for (const char* kind : {"BM_Relight_Lrgb8/", "BM_Relight_LrgbFloat/"}) {
                const auto rl = mpx_.lower_bound(std::string(kind) + threads + "/");
                if (bw == mpx_.end() || rl == mpx_.end() ||
                    bw->first.find("_Lrgb/" + std::string(threads) + "/") == std::string::npos ||
                    rl->first.rfind(std::string(kind) + threads + "/", 0) != 0)
                    continue;
                std::printf("  %-44s %8.1f / %8.1f Mpx/s = %4.2f of the read bandwidth (%.1f GB/s)\n",
                            rl->first.c_str(), rl->second, bw->second, rl->second / bw->second, bw->second * 36e-3);
            }
        }
        if (times_.count("BM_SplitPixels9/scalar:1") && times_.count("BM_SplitPixels9/scalar:0"))
            std::printf("\nsplit of packed 9-channel pixels at %s: %.2fx the scalar level (CPU time)\n", simdLevel(),
                        times_["BM_SplitPixels9/scalar:1"].second / times_["BM_SplitPixels9/scalar:0"].second);
        std::printf("\ninterleaved (OpenCV layout, BGR out) / planar time, same threads:\n");
        for (const auto& [name, t] : times_) {
            const auto at = name.find("_Interleaved");
            if (at == std::string::npos) continue;
            const std::string planar = name.substr(0, at) + name.substr(at + 12);
            if (!times_.count(planar)) continue;
            const auto& p = times_.at(planar);
            std::printf("  %-44s wall %5.2fx   cpu %5.2fx\n", name.c_str(), t.first / p.first, t.second / p.second);
        }
    }

private:
    std::map<std::string, double> mpx_;
    std::map<std::string, std::pair<double, double>> times_;  // real, cpu per iteration
};

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("simd", ptm::simdSummary());  // the level the kernels run at
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}
