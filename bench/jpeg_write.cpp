// SPDX-License-Identifier: Apache-2.0
// JPEG_LRGB writing against libjpeg alone, same run: for each size, the whole writer
// (encodePtm with WriteParams{JpegLrgb, 90}: scale choice, plane choices, final planes, side
// information) against libjpeg encoding the very planes the writer stored, with the tables it
// chose, 9 planes spread over the same threads. Target: the writer within 2x of libjpeg.
//   bench_jpeg_write [sizes...] [--repeat N]     default sizes 512 1024 2048 4096 8192
// The PTM is tablet1.ptm mirrored out to the size ($PTMKIT_TEST_DATA), else a synthetic bumpy PTM.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "format/codec.hpp"
#include "parallel/parallel.hpp"
#include "ptm/format.hpp"
#include "ptm/simd.hpp"
#include "ptm_test/synthetic.hpp"
#include "synth_common.hpp"

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double cpuNow() { return double(std::clock()) / CLOCKS_PER_SEC; }  // process CPU time, all threads

ptm::Ptm mirrored(const ptm::Ptm& src, int side) {
    ptm::Ptm out(side, side, src.kind());
    const auto fold = [](int i, int n) {
        const int m = i % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    };
    for (int c = 0; c < src.planes(); ++c)
        for (int y = 0; y < side; ++y)
            for (int x = 0; x < side; ++x) out.at(c, x, y) = src.at(c, fold(x, src.width()), fold(y, src.height()));
    return out;
}

// The flat step of a stream's first quantisation table (0 when the steps differ: a standard table).
int flatStepOf(const std::vector<std::uint8_t>& s) {
    for (std::size_t i = 2; i + 4 < s.size();) {
        const int marker = s[i + 1];
        const std::size_t length = std::size_t(s[i + 2]) << 8 | s[i + 3];
        if (marker == 0xDB) {
            const std::uint8_t* t = s.data() + i + 5;
            return std::all_of(t, t + 64, [&](std::uint8_t v) { return v == t[0]; }) ? t[0] : 0;
        }
        i += 2 + length;
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<int> sizes;
    int repeat = 3;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--repeat" && i + 1 < argc)
            repeat = std::atoi(argv[++i]);
        else
            sizes.push_back(std::atoi(a.c_str()));
    }
    if (sizes.empty()) sizes = {512, 1024, 2048, 4096, 8192};
    const std::string tablet = ptm::bench::dataFile("ptm/tablet1.ptm");
    const ptm::Ptm base = tablet.empty() ? ::ptm::test::bumpyPtm(512, 512, 2) : ptm::readPtm(tablet);
    std::printf("simd %s, threads %d, source %s\n", ptm::simdSummary().c_str(), ptm::resolveThreads(0),
                tablet.empty() ? "synthetic bumpy 512²" : "tablet1.ptm mirrored");
    std::printf("%6s %10s %10s %7s %10s %10s %7s %12s %10s\n", "size", "writer s", "libjpeg s", "ratio", "writer cpu",
                "jpeg cpu", "ratio", "file bytes", "planes");
    for (const int side : sizes) {
        const ptm::Ptm p = mirrored(base, side);
        ptm::WriteParams o;
        o.format = ptm::FileFormat::JpegLrgb;
        o.jpegQuality = 90;
        // What the writer stored: each plane's bytes (decoded from its stream) and its table.
        const ptm::detail::JpegPlaneSet set = ptm::detail::encodeJpegPlanes(p, ptm::detail::chooseAll(p, 90), 90);
        std::vector<std::vector<std::uint8_t>> stored(set.streams.size());
        std::vector<int> steps(set.streams.size());
        for (std::size_t k = 0; k < stored.size(); ++k) {
            stored[k].resize(p.pixelCount());
            ptm::detail::decodeGrayJpeg(set.streams[k], side, side, stored[k].data(), "bench", "plane");
            steps[k] = flatStepOf(set.streams[k]);
        }
        double writer = 1e30, reference = 1e30, writerCpu = 1e30, referenceCpu = 1e30;
        std::size_t fileBytes = 0, planeBytes = 0;
        for (int r = 0; r < repeat; ++r) {  // interleaved: the machine's load hits both alike
            double t0 = now(), c0 = cpuNow();
            const std::vector<std::uint8_t> file = ptm::encodePtm(p, o);
            writer = std::min(writer, now() - t0), writerCpu = std::min(writerCpu, cpuNow() - c0);
            fileBytes = file.size();
            t0 = now(), c0 = cpuNow();
            std::vector<std::size_t> bytes(stored.size());
            ptm::detail::parallelFor(std::int64_t(stored.size()), 1, ptm::Exec{}, [&](std::int64_t b, std::int64_t e) {
                for (std::int64_t k = b; k < e; ++k)
                    bytes[std::size_t(k)] = ptm::detail::encodeGrayJpeg(stored[std::size_t(k)].data(), side, side, 90,
                                                                        steps[std::size_t(k)])
                                                .size();
            });
            reference = std::min(reference, now() - t0), referenceCpu = std::min(referenceCpu, cpuNow() - c0);
            planeBytes = 0;
            for (const std::size_t b : bytes) planeBytes += b;
        }
        std::printf("%6d %10.4f %10.4f %7.2f %10.4f %10.4f %7.2f %12zu %10zu\n", side, writer, reference,
                    writer / reference, writerCpu, referenceCpu, writerCpu / referenceCpu, fileBytes, planeBytes);
        std::fflush(stdout);
    }
    return 0;
}
