// SPDX-License-Identifier: Apache-2.0
// synthesizePTM through the module (Mat in, Mat + CV_32FC2 map out) vs ptm::synthesize on the
// planar core Ptm, same example, parameters and thread count, alternating in one loop.
// Target: module <= 1.2x core.

#include "perf_precomp.hpp"

#include "ptm/synth.hpp"

namespace opencv_perf {
namespace {

void BM_Synthesis(benchmark::State& state) {
    const int example = int(state.range(0)), output = int(state.range(1));
    const PtmPair p = makePtmPair(example);
    ::ptm::SynthesisParams coreParams;
    coreParams.seed = 1;
    coreParams.exec.threads = cv::getNumThreads();
    cv::ptm::SynthesisParams params;
    params.seed = 1;
    cv::Mat result, map;
    compareAlternately(
        state, [&] { benchmark::DoNotOptimize(::ptm::synthesize(p.core, output, output, coreParams)); },
        [&] { cv::ptm::synthesizePTM(p.mat, cv::Size(output, output), result, params, map); });
}

BENCHMARK(BM_Synthesis)
    ->Args({128, 256})
    ->Args({256, 512})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(5);

}  // namespace
}  // namespace opencv_perf
