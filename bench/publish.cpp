// SPDX-License-Identifier: Apache-2.0
// Publishing speed: `ptm::publishWebRti` of an LRGB PTM as tarzoom (tiles of 256, quality 95,
// 2 threads, from the PTM in memory to the folder on disk) against libjpeg-turbo alone encoding
// the finest level's three plane images (whole, one thread, same quality and settings), in one run.
// The target: publish <= 2x the reference.
//   bench_publish                  8000x6000 (48 MP), best of 3 runs each
//   bench_publish 2048x2048 5      another size and repetition count
//   PTMKIT_SIMD=avx2 bench_publish
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <unistd.h>

#include "machine.hpp"
#include "ptm/model.hpp"
#include "ptm/simd.hpp"
#include "ptm/web_rti.hpp"
#include "web/web_jpeg.hpp"

namespace {

using ptm::bench::cpuModel;
using ptm::bench::cpuSeconds;
using ptm::bench::loadAverage;

using Clock = std::chrono::steady_clock;

// Fit-like coefficients: smooth separable patterns plus noise (an LCG: 48 MP x 9 must be quick to make).
ptm::Ptm makePtm(int w, int h) {
    ptm::Ptm p(w, h, ptm::Kind::Lrgb);
    std::uint32_t state = 1;
    auto noise = [&] {
        state = state * 1664525u + 1013904223u;
        return (float(state >> 8) / float(1 << 24) - 0.5f) * 0.04f;
    };
    std::vector<float> sx(static_cast<std::size_t>(w)), cy(static_cast<std::size_t>(h));
    for (int q = 0; q < p.planes(); ++q) {
        const float centre = q >= 6 ? 0.5f : (q < 3 ? -0.3f : (q == 5 ? 0.5f : 0.0f));
        for (int x = 0; x < w; ++x) sx[std::size_t(x)] = std::sin(0.003f * float(x) + float(q));
        for (int y = 0; y < h; ++y) cy[std::size_t(y)] = std::cos(0.004f * float(y));
        float* d = p.plane(q);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                d[std::size_t(y) * w + x] = centre + 0.3f * sx[std::size_t(x)] * cy[std::size_t(y)] + noise();
    }
    return p;
}

}  // namespace

int main(int argc, char** argv) {
    int w = 8000, h = 6000, reps = 3;
    if (argc > 1 && std::sscanf(argv[1], "%dx%d", &w, &h) != 2) {
        std::fprintf(stderr, "usage: %s [WIDTHxHEIGHT] [repetitions]\n", argv[0]);
        return 2;
    }
    if (argc > 2) reps = std::max(1, std::atoi(argv[2]));
    constexpr int kQuality = 95;
    std::printf("cpu: %s\nsimd: %s\nsize: %dx%d (%.1f MP), quality %d, tarzoom tiles 256, publish on 2 threads\n",
                cpuModel().c_str(), ptm::simdSummary().c_str(), w, h, double(w) * h / 1e6, kQuality);
    std::printf("load average before: %.2f\n", loadAverage());
    const ptm::Ptm ptm = makePtm(w, h);

    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("bench-publish-" + std::to_string(::getpid()));
    ptm::PublishOptions o;
    o.layout = ptm::WebLayout::TarZoom;
    o.tileSize = 256;
    o.quality = kQuality;
    ptm::Exec exec;
    exec.threads = 2;
    // The reference's input: the finest level's three plane images as the publisher quantises them
    // (the scale and bias of a first, untimed publication), made before timing.
    ptm::publishWebRti(ptm, dir.string(), o, exec);
    const ptm::WebRti published = ptm::readWebRtiInfo(dir.string());
    std::vector<std::vector<std::uint8_t>> images(3, std::vector<std::uint8_t>(std::size_t(w) * h * 3));
    for (int p = 0; p < 9; ++p) {
        const float* v = ptm.plane(ptm::webPlaneSource(ptm.kind(), p));
        const float mul = 255.0f / published.scale[std::size_t(p)],
                    add = published.bias[std::size_t(p)] * 255.0f + 0.5f;
        for (std::size_t k = 0; k < ptm.pixelCount(); ++k)
            images[std::size_t(p / 3)][k * 3 + std::size_t(p % 3)] =
                std::uint8_t(std::clamp(v[k] * mul + add, 0.0f, 255.0f));
    }

    double bestRef = 1e30, bestPub = 1e30, cpuRef = 0, cpuPub = 0;
    std::size_t refBytes = 0;
    for (int r = 0; r < reps; ++r) {
        auto t0 = Clock::now();
        double c0 = cpuSeconds();
        refBytes = 0;
        for (const auto& img : images)
            refBytes += ptm::detail::encodeRgbJpeg(img.data(), w, h, std::size_t(w) * 3, kQuality).size();
        bestRef = std::min(bestRef, std::chrono::duration<double>(Clock::now() - t0).count());
        cpuRef += cpuSeconds() - c0;

        t0 = Clock::now();
        c0 = cpuSeconds();
        ptm::publishWebRti(ptm, dir.string(), o, exec);
        bestPub = std::min(bestPub, std::chrono::duration<double>(Clock::now() - t0).count());
        cpuPub += cpuSeconds() - c0;
    }
    std::uintmax_t pubBytes = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) pubBytes += e.file_size();
    std::filesystem::remove_all(dir);
    std::printf("libjpeg-turbo alone, finest level's 3 plane images, 1 thread: %.3f s (%zu bytes)\n", bestRef,
                refBytes);
    std::printf("publishWebRti tarzoom, whole pyramid, 2 threads:             %.3f s (%ju bytes)\n", bestPub, pubBytes);
    std::printf("ratio publish / reference: %.2f (target <= 2)\n", bestPub / bestRef);
    std::printf("CPU seconds per run: reference %.3f, publish %.3f (all threads; ratio %.2f)\n", cpuRef / reps,
                cpuPub / reps, cpuPub / cpuRef);
    std::printf("load average after: %.2f\n", loadAverage());
    return 0;
}
