// SPDX-License-Identifier: Apache-2.0
// Reading tablet1.ptm relit through OIIO's ImageInput (the plugin, registered in-process) against
// the core's own readPtm + relight8 of the same file, in the same run. Target: ratio <= 1.1 (the
// plugin only translates). Both read the file each iteration (warm file cache) and use the same
// thread count. The machine is shared, so run with interleaved repetitions, e.g.
//   bench_oiio_read --benchmark_repetitions=10 --benchmark_enable_random_interleaving=true
// and read the median ratios printed at the end (CPU time counts every thread of the process).
// The file: $PTMKIT_TEST_DATA/ptm/tablet1.ptm, or the PTMKIT_BENCH_PTM environment variable.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <OpenImageIO/imageio.h>

#include "ptm/exec.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "register.hpp"

namespace {

const ptm::Vec3 kLight{0.5f, 0.3f, 0.8124038f};
const char* const kLightText = "0.5,0.3,0.8124038";

std::string benchFile() {
    if (const char* f = std::getenv("PTMKIT_BENCH_PTM"); f && *f) return f;
    const char* env = std::getenv("PTMKIT_TEST_DATA");
    return std::string(env && *env ? env : PTMKIT_TEST_DATA_DEFAULT) + "/ptm/tablet1.ptm";
}

/// The same thread count for both paths: the core's Exec, and OIIO's global "threads" that the
/// plugin passes on to the core.
ptm::Exec benchExec() {
    ptm::Exec e;
    e.threads = ptm::resolveThreads(0);
    return e;
}

std::vector<std::uint8_t> viaCore(const std::string& file, const ptm::Exec& exec) {
    return ptm::relight8(ptm::readPtm(file, exec), kLight, {}, exec).pixels;
}

void viaPlugin(const std::string& file, std::vector<std::uint8_t>& pixels) {
    OIIO::ImageSpec config;
    config.attribute("ptm:light", kLightText);
    auto in = OIIO::ImageInput::open(file, &config);
    if (!in) throw std::runtime_error(OIIO::geterror());
    pixels.resize(in->spec().image_bytes());
    if (!in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeUInt8, pixels.data()))
        throw std::runtime_error(in->geterror());
}

void BM_CoreReadRelight(benchmark::State& state) {
    const std::string file = benchFile();
    const ptm::Exec exec = benchExec();
    for (auto _ : state) benchmark::DoNotOptimize(viaCore(file, exec).data());
}

void BM_OiioImageInput(benchmark::State& state) {
    const std::string file = benchFile();
    std::vector<std::uint8_t> pixels;
    for (auto _ : state) {
        viaPlugin(file, pixels);
        benchmark::DoNotOptimize(pixels.data());
    }
}

// Worker threads do the decoding, so CPU time must be the whole process's.
BENCHMARK(BM_CoreReadRelight)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_OiioImageInput)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

/// The console output, plus each repetition's times kept to print the plugin/core ratios.
class RatioReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs)
            if (r.run_type == Run::RT_Iteration && !r.error_occurred) {
                auto& t = times_[r.run_name.function_name];
                t.real.push_back(r.GetAdjustedRealTime());
                t.cpu.push_back(r.GetAdjustedCPUTime());
            }
        ConsoleReporter::ReportRuns(runs);
    }
    void printRatios() const {
        const auto core = times_.find("BM_CoreReadRelight"), plugin = times_.find("BM_OiioImageInput");
        if (core == times_.end() || plugin == times_.end()) return;
        std::printf("median over %zu/%zu repetitions, ms: core real %.2f cpu %.2f | plugin real %.2f cpu %.2f\n",
                    core->second.real.size(), plugin->second.real.size(), median(core->second.real),
                    median(core->second.cpu), median(plugin->second.real), median(plugin->second.cpu));
        std::printf("ratio plugin/core: real %.3f, cpu %.3f (target <= 1.1)\n",
                    median(plugin->second.real) / median(core->second.real),
                    median(plugin->second.cpu) / median(core->second.cpu));
    }

private:
    struct Times {
        std::vector<double> real, cpu;
    };
    static double median(std::vector<double> v) {
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
    }
    std::map<std::string, Times> times_;
};

}  // namespace

int main(int argc, char** argv) {
    const std::string file = benchFile();
    if (!std::filesystem::exists(file)) {
        std::printf("SKIP: %s not found (set PTMKIT_TEST_DATA or PTMKIT_BENCH_PTM)\n", file.c_str());
        return 0;
    }
    ptmkit::oiio_ptm::registerPtmFormat();
    OIIO::attribute("threads", benchExec().threads);
    // Same pixels, or the comparison means nothing.
    std::vector<std::uint8_t> plugin;
    try {
        viaPlugin(file, plugin);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    if (viaCore(file, benchExec()) != plugin) {
        std::fprintf(stderr, "the plugin's pixels differ from the core's\n");
        return 1;
    }
    std::printf("%s, %d threads for both\n", file.c_str(), benchExec().threads);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    reporter.printRatios();
    benchmark::Shutdown();
    return 0;
}
