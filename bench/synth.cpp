// SPDX-License-Identifier: Apache-2.0
// Synthesis speed: the exact fast search against the brute-force reference, same run.
//   512x512 from a 256x256 example, B = 32, O = 6, ε = 0.1, LRGB (synthetic bumpy PTM, and a
//   256² crop of tablet1.ptm when the shared data is present): fast <= 0.5 s, >= 30x brute.
//   2048x2048 from a 512x512 example, B = 64: <= 10 s, peak memory reported.
//   256x256 from a 128x128 synthetic example, one iteration each: the small case to profile.
// Brute force runs a single iteration (it takes tens of seconds). The ratios (wall time, and
// process CPU time, which the machine's other load disturbs less) are printed at the end.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>
#include <ctime>
#include <map>
#include <string>

#include "ptm_test/synthetic.hpp"
#include "ptm/format.hpp"
#include "ptm/simd.hpp"
#include "synth_common.hpp"
#include "ptm/synth.hpp"

namespace {

using ptm::bench::dataFile;

const ptm::Ptm& example(const std::string& name) {
    static std::map<std::string, ptm::Ptm> cache;
    auto it = cache.find(name);
    if (it != cache.end()) return it->second;
    ptm::Ptm p;
    if (name == "synthetic128") p = ::ptm::test::bumpyPtm(128, 128, 1);
    if (name == "synthetic256") p = ::ptm::test::bumpyPtm(256, 256, 1);
    if (name == "synthetic512") p = ::ptm::test::bumpyPtm(512, 512, 2);
    if (name == "tablet256") p = ptm::bench::crop(ptm::readPtm(dataFile("ptm/tablet1.ptm")), 128, 128, 256, 256);
    if (name == "tablet512") p = ptm::readPtm(dataFile("ptm/tablet1.ptm"));
    return cache.emplace(name, std::move(p)).first->second;
}

std::map<std::string, double> g_seconds, g_cpu;  // "example/size/search" -> synthesis wall / CPU seconds

double peakRssMiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

void BM_Synthesize(benchmark::State& state, std::string name, ptm::SearchMode search, int out, int block, int overlap) {
    const ptm::Ptm& ex = example(name);
    ptm::SynthesisParams p;
    p.block = block;
    p.overlap = overlap;
    p.tolerance = 0.1;
    p.search = search;
    ptm::SynthesisResult r;
    double seconds = 0, cpu = 0;
    for (auto _ : state) {
        const std::clock_t c0 = std::clock();  // process CPU time, all threads
        r = ptm::synthesize(ex, out, out, p);
        cpu += double(std::clock() - c0) / CLOCKS_PER_SEC;
        seconds += r.stats.seconds;
        benchmark::DoNotOptimize(r.ptm.data().data());
    }
    seconds /= double(state.iterations());
    cpu /= double(state.iterations());
    const std::string key = name + "/" + std::to_string(out) + (search == ptm::SearchMode::Fast ? "/fast" : "/brute");
    g_seconds[key] = seconds;
    g_cpu[key] = cpu;
    state.counters["synth_s"] = seconds;
    state.counters["blocks"] = r.stats.blocks;
    state.counters["accepted"] = r.stats.meanAccepted;
    state.counters["full_frac"] = r.stats.fullDistanceFraction;
    state.counters["partial_rej"] = r.stats.rejectedByPartialDistance;
    state.counters["rej_spectral"] = r.stats.rejectedBySpectralBound;
    for (std::size_t k = 0; k < r.stats.rejectedAtLevel.size(); ++k)
        state.counters["rej_L" + std::to_string(k)] = r.stats.rejectedAtLevel[k];
    state.counters["peak_MiB"] = peakRssMiB();
}

void registerAll() {
    std::vector<std::string> small{"synthetic256"}, large{"synthetic512"};
    if (!dataFile("ptm/tablet1.ptm").empty()) small.push_back("tablet256"), large.push_back("tablet512");
    for (const std::string& n : small) {
        benchmark::RegisterBenchmark(("synth512/" + n + "/fast").c_str(), BM_Synthesize, n, ptm::SearchMode::Fast, 512,
                                     32, 6)
            ->Unit(benchmark::kMillisecond)
            ->MeasureProcessCPUTime()
            ->MinTime(2.0);
        benchmark::RegisterBenchmark(("synth512/" + n + "/brute").c_str(), BM_Synthesize, n, ptm::SearchMode::Brute,
                                     512, 32, 6)
            ->Unit(benchmark::kMillisecond)
            ->MeasureProcessCPUTime()
            ->Iterations(1);
    }
    // The small fixed case for instruction counts (valgrind --tool=callgrind, load-independent).
    for (ptm::SearchMode m : {ptm::SearchMode::Fast, ptm::SearchMode::Brute})
        benchmark::RegisterBenchmark(
            m == ptm::SearchMode::Fast ? "synth256/synthetic128/fast" : "synth256/synthetic128/brute", BM_Synthesize,
            "synthetic128", m, 256, 32, 6)
            ->Unit(benchmark::kMillisecond)
            ->MeasureProcessCPUTime()
            ->Iterations(1);
    for (const std::string& n : large)
        benchmark::RegisterBenchmark(("synth2048/" + n + "/fast").c_str(), BM_Synthesize, n, ptm::SearchMode::Fast,
                                     2048, 64, 0)
            ->Unit(benchmark::kMillisecond)
            ->MeasureProcessCPUTime()
            ->Iterations(1);
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("simd", ptm::simdSummary());  // the level the kernels run at
    registerAll();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    for (const auto& [key, fast] : g_seconds) {
        const auto slash = key.rfind('/');
        if (key.substr(slash + 1) != "fast") continue;
        const auto brute = g_seconds.find(key.substr(0, slash) + "/brute");
        const std::string base = key.substr(0, slash);
        std::printf("%-24s fast %.3f s (CPU %.3f s)", base.c_str(), fast, g_cpu[key]);
        if (brute != g_seconds.end())
            std::printf("  brute %.2f s (CPU %.2f s)  speed-up %.1fx wall, %.1fx CPU", brute->second,
                        g_cpu[base + "/brute"], brute->second / fast, g_cpu[base + "/brute"] / g_cpu[key]);
        std::printf("\n");
    }
    return 0;
}
