// SPDX-License-Identifier: Apache-2.0
// The JPEG writers against libjpeg-turbo alone, same run, per size:
//  - .ptm JPEG_LRGB: the whole writer (encodePtm with WriteOptions{JpegLrgb, 90}: scale choice,
//    plane choices, final planes, side information) against libjpeg encoding the very planes the
//    writer stored, with the tables it chose, the 9 planes spread over the same threads;
//  - web planes: publishWebRti in the image layout (quality 95, to a folder on disk) against libjpeg
//    encoding the same three RGB plane images (the bytes the publisher quantises), spread over the
//    same threads.
// Target: each writer within 2x of its libjpeg reference. Wall and CPU seconds (user + system, all
// threads: the machine is shared), best of --repeat interleaved runs.
//   bench_jpeg_write [sizes...] [--repeat N] [--no-web]     default sizes 512 1024 2048 4096 8192
// The PTM is tablet1.ptm mirrored out to the size ($PTMKIT_TEST_DATA), else a synthetic bumpy PTM.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "format/codec.hpp"
#include "machine.hpp"
#include "parallel/parallel.hpp"
#include "ptm/format.hpp"
#include "ptm/simd.hpp"
#include "ptm/web_rti.hpp"
#include "ptm_test/synthetic.hpp"
#include "synth_common.hpp"
#include "web/web_jpeg.hpp"

namespace {

using ptm::bench::cpuModel;
using ptm::bench::cpuSeconds;
using ptm::bench::loadAverage;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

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

// Best wall and CPU seconds of `repeat` interleaved runs of a writer and its reference.
struct Times {
    double wall = 1e30, cpu = 1e30;
    void add(double w, double c) { wall = std::min(wall, w), cpu = std::min(cpu, c); }
};
template <class F>
void timed(Times& t, F&& f) {
    const double t0 = now(), c0 = cpuSeconds();
    f();
    t.add(now() - t0, cpuSeconds() - c0);
}

void row(const char* what, int side, const Times& writer, const Times& reference, std::size_t bytes) {
    std::printf("%-10s %6d %9.4f %9.4f %9.4f %9.4f %7.2f %7.2f %12zu\n", what, side, writer.wall, writer.cpu,
                reference.wall, reference.cpu, writer.wall / reference.wall, writer.cpu / reference.cpu, bytes);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<int> sizes;
    int repeat = 3;
    bool web = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--repeat" && i + 1 < argc)
            repeat = std::max(1, std::atoi(argv[++i]));
        else if (a == "--no-web")
            web = false;
        else
            sizes.push_back(std::atoi(a.c_str()));
    }
    if (sizes.empty()) sizes = {512, 1024, 2048, 4096, 8192};
    const std::string tablet = ptm::bench::dataFile("ptm/tablet1.ptm");
    const ptm::Ptm base = tablet.empty() ? ptm_test::bumpyPtm(512, 512, 2) : ptm::readPtm(tablet);
    ptm::Exec exec;
    exec.threads = 0;  // all cores, as the writers' own parallel loops use
    std::printf("cpu %s; simd %s; threads %d; source %s; load average %.2f\n", cpuModel().c_str(),
                ptm::simdSummary().c_str(), ptm::resolveThreads(0),
                tablet.empty() ? "synthetic bumpy 512²" : "tablet1.ptm mirrored", loadAverage());
    std::printf("%-10s %6s %9s %9s %9s %9s %7s %7s %12s\n", "writer", "size", "wall s", "cpu s", "jpeg wall",
                "jpeg cpu", "wall x", "cpu x", "file bytes");
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("bench-jpeg-write-" + std::to_string(::getpid()));
    for (const int side : sizes) {
        const ptm::Ptm p = mirrored(base, side);
        {
            ptm::WriteOptions o;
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
            Times writer, reference;
            std::size_t fileBytes = 0;
            for (int r = 0; r < repeat; ++r) {  // interleaved: the machine's load hits both alike
                timed(writer, [&] { fileBytes = ptm::encodePtm(p, o).size(); });
                timed(reference, [&] {
                    ptm::detail::parallelFor(std::int64_t(stored.size()), 1, exec, [&](std::int64_t b, std::int64_t e) {
                        for (std::int64_t k = b; k < e; ++k)
                            ptm::detail::encodeGrayJpeg(stored[std::size_t(k)].data(), side, side, 90,
                                                        steps[std::size_t(k)]);
                    });
                });
            }
            row(".ptm q90", side, writer, reference, fileBytes);
        }
        if (web) {
            ptm::PublishOptions o;
            o.layout = ptm::WebLayout::Image;
            o.quality = 95;
            std::filesystem::remove_all(dir);
            ptm::publishWebRti(p, dir.string(), o, exec);
            // The reference's input: the three plane images as the publisher quantises them.
            const ptm::WebRti info = ptm::readWebRtiInfo(dir.string());
            std::vector<std::vector<std::uint8_t>> images(3, std::vector<std::uint8_t>(p.pixelCount() * 3));
            for (int q = 0; q < 9; ++q) {
                const float* v = p.plane(ptm::webPlaneSource(p.kind(), q));
                const float mul = 255.0f / info.scale[std::size_t(q)], add = info.bias[std::size_t(q)] * 255.0f + 0.5f;
                for (std::size_t k = 0; k < p.pixelCount(); ++k)
                    images[std::size_t(q / 3)][k * 3 + std::size_t(q % 3)] =
                        std::uint8_t(std::clamp(v[k] * mul + add, 0.0f, 255.0f));
            }
            Times writer, reference;
            for (int r = 0; r < repeat; ++r) {
                timed(writer, [&] { ptm::publishWebRti(p, dir.string(), o, exec); });
                timed(reference, [&] {
                    ptm::detail::parallelFor(3, 1, exec, [&](std::int64_t b, std::int64_t e) {
                        for (std::int64_t k = b; k < e; ++k)
                            ptm::detail::encodeRgbJpeg(images[std::size_t(k)].data(), side, side, std::size_t(side) * 3,
                                                       o.quality);
                    });
                });
            }
            std::size_t bytes = 0;
            for (const auto& e : std::filesystem::directory_iterator(dir)) bytes += std::size_t(e.file_size());
            std::filesystem::remove_all(dir);
            row("web q95", side, writer, reference, bytes);
        }
    }
    std::printf("load average after: %.2f\n", loadAverage());
    return 0;
}
