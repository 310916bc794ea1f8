// synthesizePTM through the module (Mat in, Mat + map out) vs ptm::synthesize on the planar
// core Ptm, same example, parameters and thread count. Target: module <= 1.2x core.

#include "perf_precomp.hpp"

#include "ptm/synth.hpp"

namespace opencv_perf {
namespace {

constexpr int kExample = 128, kOutput = 256;

void BM_Synthesis_Core(benchmark::State& state) {
    const PtmPair p = makePtmPair(kExample);
    ::ptm::SynthesisParams params;
    params.seed = 1;
    params.exec.threads = cv::getNumThreads();
    for (auto _ : state) {
        ::ptm::SynthesisResult r = ::ptm::synthesize(p.core, kOutput, kOutput, params);
        benchmark::DoNotOptimize(r.ptm.data().data());
    }
}

void BM_Synthesis_Module(benchmark::State& state) {
    const PtmPair p = makePtmPair(kExample);
    cv::ptm::SynthesisParams params;
    params.seed = 1;
    cv::Mat result, map;
    for (auto _ : state) {
        cv::ptm::synthesizePTM(p.mat, cv::Size(kOutput, kOutput), result, params, map);
        benchmark::DoNotOptimize(result.data);
    }
}

void BM_Synthesis_Ratio(benchmark::State& state) {
    const PtmPair p = makePtmPair(kExample);
    ::ptm::SynthesisParams coreParams;
    coreParams.seed = 1;
    coreParams.exec.threads = cv::getNumThreads();
    cv::ptm::SynthesisParams params;
    params.seed = 1;
    cv::Mat result, map;
    compareAlternately(
        state, [&] { benchmark::DoNotOptimize(::ptm::synthesize(p.core, kOutput, kOutput, coreParams)); },
        [&] { cv::ptm::synthesizePTM(p.mat, cv::Size(kOutput, kOutput), result, params, map); });
}

BENCHMARK(BM_Synthesis_Ratio)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(8);
BENCHMARK(BM_Synthesis_Core)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Synthesis_Module)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace opencv_perf
