// SPDX-License-Identifier: Apache-2.0
// Synthesis speed: the exact fast search against the brute-force reference, same run.
//   512x512 from a 256x256 example, B = 32, O = 6, ε = 0.1, LRGB (synthetic bumpy PTM, and a
//   256² crop of tablet1.ptm when the shared data is present): fast <= 0.5 s, >= 30x brute.
//   2048x2048 from a 512x512 example, B = 64: <= 10 s, peak memory reported.
//   256x256 from a 128x128 synthetic example, one iteration each: the small case to profile.
// The whole command (read the example file, synthesize, write the output file with its ranges,
// as `ptmkit synth` does), with the shared data: 512x512 from the 256² tablet crop, B = 32, fast
// and brute force; 2048x2048 from tablet1.ptm, B = 64; and the table against the example's size:
// 1024x1024, B = 64, from examples of 256², 512² and 1024² (the crop, tablet1.ptm, and a 1024²
// synthesis of it, seed 1). PTMKIT_BENCH_LARGE=1 adds 4096x4096 from the 1024² example (minutes).
// Brute force runs a single iteration (it takes tens of seconds). The ratios (wall time, and
// process CPU time, which the machine's other load disturbs less) are printed at the end.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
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
    if (name == "synthetic128") p = ptm_test::bumpyPtm(128, 128, 1);
    if (name == "synthetic256") p = ptm_test::bumpyPtm(256, 256, 1);
    if (name == "synthetic512") p = ptm_test::bumpyPtm(512, 512, 2);
    if (name == "tablet256") p = ptm::bench::crop(ptm::readPtm(dataFile("ptm/tablet1.ptm")), 128, 128, 256, 256);
    if (name == "tablet512") p = ptm::readPtm(dataFile("ptm/tablet1.ptm"));
    if (name == "tablet1024") {
        ptm::SynthesisParams s;
        s.block = 64;
        s.seed = 1;
        p = ptm::synthesize(example("tablet512"), 1024, 1024, s).ptm;
    }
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

// The scratch folder of the command benchmarks' files (removed at exit).
std::filesystem::path scratchDir() { return std::filesystem::temp_directory_path() / "ptmkit_bench_synth"; }

// The example as a file in the scratch folder (written once), as the command reads it.
std::string exampleFile(const std::string& name) {
    static std::map<std::string, std::string> files;
    auto it = files.find(name);
    if (it != files.end()) return it->second;
    const auto dir = scratchDir();
    std::filesystem::create_directories(dir);
    const std::string path = (dir / (name + ".ptm")).string();
    ptm::writePtm(path, example(name));
    return files.emplace(name, path).first->second;
}

std::map<std::string, double> g_commandSeconds, g_commandCpu, g_commandBlocks;  // "command/example/size/search"

// What `ptmkit synth EXAMPLE --size NxN --block B -o OUT` does: read, synthesize, write (ranges chosen).
void BM_Command(benchmark::State& state, std::string name, ptm::SearchMode search, int out, int block) {
    const std::string in = exampleFile(name);
    const std::string outPath = (scratchDir() / ("out_" + name + ".ptm")).string();
    ptm::SynthesisParams p;
    p.block = block;
    p.search = search;
    double seconds = 0, cpu = 0;
    int blocks = 0;
    for (auto _ : state) {
        const std::clock_t c0 = std::clock();
        const auto t0 = std::chrono::steady_clock::now();
        const ptm::SynthesisResult r = ptm::synthesize(ptm::readPtm(in), out, out, p);
        ptm::writePtm(outPath, r.ptm);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        cpu += double(std::clock() - c0) / CLOCKS_PER_SEC;
        blocks = r.stats.blocks;
    }
    seconds /= double(state.iterations());
    cpu /= double(state.iterations());
    const std::string key =
        "command/" + name + "/" + std::to_string(out) + (search == ptm::SearchMode::Fast ? "/fast" : "/brute");
    g_commandSeconds[key] = seconds;
    g_commandCpu[key] = cpu;
    g_commandBlocks[key] = blocks;
    state.counters["command_s"] = seconds;
    state.counters["blocks"] = blocks;
    state.counters["peak_MiB"] = peakRssMiB();
}

void registerCommand(const std::string& name, ptm::SearchMode search, int out, int block, int iterations) {
    const std::string label = "command" + std::to_string(out) + "/" + name + "/B" + std::to_string(block) +
                              (search == ptm::SearchMode::Fast ? "/fast" : "/brute");
    benchmark::RegisterBenchmark(label.c_str(), BM_Command, name, search, out, block)
        ->Unit(benchmark::kMillisecond)
        ->MeasureProcessCPUTime()
        ->UseRealTime()
        ->Iterations(iterations);
}

void registerAll() {
    if (!dataFile("ptm/tablet1.ptm").empty()) {
        registerCommand("tablet256", ptm::SearchMode::Fast, 512, 32, 5);
        registerCommand("tablet256", ptm::SearchMode::Brute, 512, 32, 1);
        registerCommand("tablet512", ptm::SearchMode::Fast, 2048, 64, 1);
        for (const char* n : {"tablet256", "tablet512", "tablet1024"})
            registerCommand(n, ptm::SearchMode::Fast, 1024, 64, 1);
        if (const char* large = std::getenv("PTMKIT_BENCH_LARGE"); large && std::string(large) == "1")
            registerCommand("tablet1024", ptm::SearchMode::Fast, 4096, 64, 1);
    }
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
    std::error_code ignored;
    std::filesystem::remove_all(scratchDir(), ignored);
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
    // Whole commands, the brute-force reference beside its fast run.
    for (const auto& [key, fast] : g_commandSeconds) {
        const auto slash = key.rfind('/');
        if (key.substr(slash + 1) != "fast") continue;
        const std::string base = key.substr(0, slash);
        std::printf("%-28s fast %.3f s (CPU %.3f s)", base.c_str(), fast, g_commandCpu[key]);
        const auto brute = g_commandSeconds.find(base + "/brute");
        if (brute != g_commandSeconds.end())
            std::printf("  brute %.2f s (CPU %.2f s)  speed-up %.1fx wall, %.1fx CPU", brute->second,
                        g_commandCpu[base + "/brute"], brute->second / fast,
                        g_commandCpu[base + "/brute"] / g_commandCpu[key]);
        std::printf("\n");
    }
    // Time against the example's size at a fixed output (1024², B = 64): CPU per block and its
    // growth against the example's area (both relative to the 256² example).
    const std::string first = "command/tablet256/1024/fast";
    if (g_commandCpu.count(first)) {
        std::printf("\n%-10s %10s %10s %14s %12s %12s\n", "example", "wall s", "CPU s", "CPU ms/block", "CPU ratio",
                    "area ratio");
        const double cpu0 = g_commandCpu[first] / g_commandBlocks[first];
        for (const int size : {256, 512, 1024}) {
            const std::string key = "command/tablet" + std::to_string(size) + "/1024/fast";
            if (!g_commandCpu.count(key)) continue;
            const double perBlock = g_commandCpu[key] / g_commandBlocks[key];
            std::printf("%4d^2     %10.2f %10.2f %14.2f %12.2f %12.1f\n", size, g_commandSeconds[key],
                        g_commandCpu[key], 1e3 * perBlock, perBlock / cpu0, double(size) * size / (256.0 * 256.0));
        }
    }
    return 0;
}
