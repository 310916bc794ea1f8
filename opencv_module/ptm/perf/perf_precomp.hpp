// SPDX-License-Identifier: Apache-2.0
// Shared by the module's benchmarks: each compares a cv::ptm function with the core call it
// wraps, on the same data in the same run (report: the ratio of the two times).
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <limits>

#include "opencv2/core.hpp"
#include "opencv2/ptm.hpp"
#include "ptm/model.hpp"
#include "../misc/synthetic_ptm.hpp"

namespace opencv_perf {

/// The same PTM as a Mat (module input) and as a planar core Ptm (core input).
struct PtmPair {
    ::ptm::PlaneStorage matMemory;  ///< the Mat's pixels: the same kind of memory as the Ptm's
    cv::Mat mat;
    ::ptm::Ptm core;
};

/// Core plane -> Mat channel: LRGB a0..a5 then colours B,G,R; RGB the groups of B, G, R.
inline int matChannel(::ptm::PtmFormat kind, int plane) {
    if (kind == ::ptm::PtmFormat::Lrgb) return plane < 6 ? plane : 14 - plane;
    return 6 * (2 - plane / 6) + plane % 6;
}

/// A size×size synthetic PTM (LRGB: 9 channels, RGB: 18) in both layouts. Both live in the
/// core's plane memory (transparent huge pages from 4 MB on): with a plain heap Mat the
/// comparison measured page sizes (TLB misses of 1024² inputs), not the module.
inline PtmPair makePtmPair(int size, ::ptm::PtmFormat kind = ::ptm::PtmFormat::Lrgb) {
    PtmPair p;
    const int channels = ::ptm::planeCount(kind);
    const cv::Mat generated = cv::ptm::synthetic::syntheticCoeffs(cv::Size(size, size), channels, 3);
    p.matMemory = ::ptm::PlaneStorage(generated.total() * std::size_t(channels));
    p.mat = cv::Mat(generated.size(), generated.type(), p.matMemory.data());
    generated.copyTo(p.mat);
    p.core = ::ptm::Ptm(size, size, kind);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            for (int q = 0; q < channels; ++q)
                p.core.at(q, x, y) = p.mat.ptr<float>(y)[x * channels + matChannel(kind, q)];
    return p;
}

/// Runs `core` and `module` alternately in each iteration (so machine load hits both alike) and
/// reports the best time of each and their ratio module / core as counters.
template <class Core, class Module>
void compareAlternately(benchmark::State& state, Core&& core, Module&& module) {
    using clock = std::chrono::steady_clock;
    double bestCore = std::numeric_limits<double>::infinity(), bestModule = bestCore;
    for (auto _ : state) {
        const auto t0 = clock::now();
        core();
        const auto t1 = clock::now();
        module();
        const auto t2 = clock::now();
        bestCore = std::min(bestCore, std::chrono::duration<double, std::milli>(t1 - t0).count());
        bestModule = std::min(bestModule, std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    state.counters["core_ms"] = bestCore;
    state.counters["module_ms"] = bestModule;
    state.counters["ratio"] = bestModule / bestCore;
}

}  // namespace opencv_perf
