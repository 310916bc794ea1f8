// SPDX-License-Identifier: Apache-2.0
// Reading tablet1.ptm (JPEG_LRGB 512x512) against decoding its nine JPEG planes with libjpeg
// alone, in the same run. Target: decodePtm <= 1.3x the libjpeg-only time. Both sides are
// measured single-threaded and on 2 threads (planes split across threads in both).
#include <benchmark/benchmark.h>

#include <jpeglib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "bench_times.hpp"
#include "ptm/simd.hpp"

namespace {

std::string tabletPath() {
    const char* env = std::getenv("PTMKIT_TEST_DATA");
    const std::string root = env && *env ? env : PTMKIT_TEST_DATA_DEFAULT;
    return root.empty() ? std::string{} : root + "/ptm/tablet1.ptm";
}

struct Tablet {
    std::vector<std::uint8_t> bytes;
    ptm::PtmHeader header;
    std::vector<std::size_t> offsets;  // start of each plane's stream
};

// The file, loaded once; nullptr when the data is absent.
const Tablet* tablet() {
    static const std::optional<Tablet> t = []() -> std::optional<Tablet> {
        const std::string path = tabletPath();
        if (path.empty() || !std::filesystem::exists(path)) return std::nullopt;
        Tablet x;
        x.bytes = ptm::readFileBytes(path);
        x.header = ptm::parsePtmHeader(x.bytes, path);
        std::size_t at = x.header.info.headerBytes;
        for (int i = 0; i < 9; ++i) {
            x.offsets.push_back(at);
            at += std::size_t(x.header.compressedSize[i] + x.header.sideSize[i]);
        }
        return x;
    }();
    return t ? &*t : nullptr;
}

// The reference: plain libjpeg, accurate integer IDCT (what the reader must use), planes
// [begin, end) into one reused buffer.
void libjpegPlanes(const Tablet& t, int begin, int end, std::vector<std::uint8_t>& out) {
    const int w = t.header.width, h = t.header.height;
    out.resize(std::size_t(w) * h);
    jpeg_decompress_struct cinfo;
    jpeg_error_mgr err;
    cinfo.err = jpeg_std_error(&err);
    jpeg_create_decompress(&cinfo);
    for (int i = begin; i < end; ++i) {
        jpeg_mem_src(&cinfo, t.bytes.data() + t.offsets[i], static_cast<unsigned long>(t.header.compressedSize[i]));
        jpeg_read_header(&cinfo, TRUE);
        cinfo.dct_method = JDCT_ISLOW;
        jpeg_start_decompress(&cinfo);
        while (cinfo.output_scanline < cinfo.output_height) {
            JSAMPROW row = out.data() + std::size_t(cinfo.output_scanline) * w;
            jpeg_read_scanlines(&cinfo, &row, 1);
        }
        jpeg_finish_decompress(&cinfo);
    }
    jpeg_destroy_decompress(&cinfo);
}

bool skipWithoutData(benchmark::State& state) {
    if (tablet()) return false;
    state.SkipWithError("tablet1.ptm not found: set PTMKIT_TEST_DATA to the shared data folder");
    return true;
}

void BM_LibjpegPlanes(benchmark::State& state) {
    if (skipWithoutData(state)) return;
    const int threads = int(state.range(0));
    std::vector<std::vector<std::uint8_t>> buffers(static_cast<std::size_t>(threads));
    for (auto _ : state) {
        if (threads == 1) {
            libjpegPlanes(*tablet(), 0, 9, buffers[0]);
        } else {
            std::vector<std::thread> pool;
            for (int k = 0; k < threads; ++k)
                pool.emplace_back(
                    [&, k] { libjpegPlanes(*tablet(), 9 * k / threads, 9 * (k + 1) / threads, buffers[k]); });
            for (auto& th : pool) th.join();
        }
        benchmark::DoNotOptimize(buffers[0].data());
    }
}

void BM_DecodePtm(benchmark::State& state) {
    if (skipWithoutData(state)) return;
    ptm::Exec exec;
    exec.threads = int(state.range(0));
    for (auto _ : state) {
        ptm::Ptm p = ptm::decodePtm(tablet()->bytes, "tablet1.ptm", exec);
        benchmark::DoNotOptimize(p.data().data());
    }
}

void BM_ReadPtmFromDisk(benchmark::State& state) {
    if (skipWithoutData(state)) return;
    ptm::Exec exec;
    exec.threads = int(state.range(0));
    for (auto _ : state) {
        ptm::Ptm p = ptm::readPtm(tabletPath(), exec);
        benchmark::DoNotOptimize(p.data().data());
    }
}

BENCHMARK(BM_LibjpegPlanes)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DecodePtm)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPtmFromDisk)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Prints the usual table, then each reader's time as a ratio of libjpeg alone.
class RatioReporter : public ptm::bench::TimesReporter {
public:
    // CPU time is the calling thread's: a fair measure single-threaded on a loaded machine,
    // meaningless for the 2-thread runs, so only real time is compared there.
    void Finalize() override {
        ConsoleReporter::Finalize();
        for (const char* t : {"1", "2"}) {
            const std::string suffix = std::string("/threads:") + t + "/real_time";
            const auto ref = times_.find("BM_LibjpegPlanes" + suffix);
            if (ref == times_.end()) continue;
            for (const char* name : {"BM_DecodePtm", "BM_ReadPtmFromDisk"}) {
                const auto it = times_.find(name + suffix);
                if (it == times_.end()) continue;
                std::printf("%s threads=%s: real time %.2fx libjpeg alone", name, t,
                            it->second.real / ref->second.real);
                if (std::string(t) == "1") std::printf(", CPU time %.2fx", it->second.cpu / ref->second.cpu);
                std::printf(" (target <= 1.3x)\n");
            }
        }
    }
};

}  // namespace

int main(int argc, char** argv) {
    RatioReporter reporter;
    return ptm::bench::runBenchmarks(argc, argv, reporter, [] {
        if (!tablet()) std::printf("bench_read: tablet1.ptm absent, benchmarks skipped\n");
    });
}
