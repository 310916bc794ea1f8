// relight through the module (CV_32FC(9) Mat -> CV_8UC3 BGR Mat) vs the core directly (planar
// Ptm -> RGB bytes), same PTM, same thread count. Target: module <= 1.2x core.

#include "perf_precomp.hpp"

#include "ptm/relight.hpp"

namespace opencv_perf {
namespace {

const cv::Vec3f kLight(0.3f, 0.4f, 0.866f);

void BM_Relight_Core(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    std::vector<std::uint8_t> out(p.core.pixelCount() * 3);
    ::ptm::Exec exec;
    exec.threads = cv::getNumThreads();
    for (auto _ : state) {
        ::ptm::relight(::ptm::CoeffView::of(p.core), {kLight[0], kLight[1], kLight[2]}, {},
                       ::ptm::RgbBuffer<std::uint8_t>{out.data(), 3 * p.core.width(), false}, exec);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.core.pixelCount()));
}

// The core on the module's interleaved BGR layout (what cv::ptm::relight hands it): separates
// the cost of the layout (the core's gather path) from the cost of the module's wrapping.
void BM_Relight_CoreInterleaved(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    const int order[9] = {0, 1, 2, 3, 4, 5, 8, 7, 6};
    const ::ptm::CoeffView view = ::ptm::CoeffView::interleaved(p.mat.ptr<float>(), p.mat.cols, p.mat.rows,
                                                                ::ptm::Kind::Lrgb, 9, p.mat.cols * 9, order);
    cv::Mat out(p.mat.size(), CV_8UC3);
    ::ptm::Exec exec;
    exec.threads = cv::getNumThreads();
    for (auto _ : state) {
        ::ptm::relight(view, {kLight[0], kLight[1], kLight[2]}, {},
                       ::ptm::RgbBuffer<std::uint8_t>{out.data, 3 * out.cols, true}, exec);
        benchmark::DoNotOptimize(out.data);
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.mat.total()));
}

void BM_Relight_Module(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    cv::Mat out;
    for (auto _ : state) {
        cv::ptm::relight(p.mat, kLight, out);
        benchmark::DoNotOptimize(out.data);
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.mat.total()));
}

void BM_Relight_ModuleFloat(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    cv::Mat out;
    for (auto _ : state) {
        cv::ptm::relight(p.mat, kLight, out, cv::ptm::RELIGHT_DEFAULT, CV_32F);
        benchmark::DoNotOptimize(out.data);
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.mat.total()));
}

void BM_Relight_CoreFloat(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    std::vector<float> out(p.core.pixelCount() * 3);
    ::ptm::Exec exec;
    exec.threads = cv::getNumThreads();
    for (auto _ : state) {
        ::ptm::relight(::ptm::CoeffView::of(p.core), {kLight[0], kLight[1], kLight[2]}, {},
                       ::ptm::RgbBuffer<float>{out.data(), 3 * p.core.width(), false}, exec);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.core.pixelCount()));
}

// Same-run ratios: module vs the core on its planar Ptm, and vs the core on the module's layout.
void BM_Relight_Ratio_Planar(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    std::vector<std::uint8_t> coreOut(p.core.pixelCount() * 3);
    cv::Mat out;
    ::ptm::Exec exec;
    exec.threads = cv::getNumThreads();
    compareAlternately(
        state,
        [&] {
            ::ptm::relight(::ptm::CoeffView::of(p.core), {kLight[0], kLight[1], kLight[2]}, {},
                           ::ptm::RgbBuffer<std::uint8_t>{coreOut.data(), 3 * p.core.width(), false}, exec);
        },
        [&] { cv::ptm::relight(p.mat, kLight, out); });
}

void BM_Relight_Ratio_SameLayout(benchmark::State& state) {
    const PtmPair p = makePtmPair(int(state.range(0)));
    const int order[9] = {0, 1, 2, 3, 4, 5, 8, 7, 6};
    const ::ptm::CoeffView view = ::ptm::CoeffView::interleaved(p.mat.ptr<float>(), p.mat.cols, p.mat.rows,
                                                                ::ptm::Kind::Lrgb, 9, p.mat.cols * 9, order);
    cv::Mat coreOut(p.mat.size(), CV_8UC3), out;
    ::ptm::Exec exec;
    exec.threads = cv::getNumThreads();
    compareAlternately(
        state,
        [&] {
            ::ptm::relight(view, {kLight[0], kLight[1], kLight[2]}, {},
                           ::ptm::RgbBuffer<std::uint8_t>{coreOut.data, 3 * coreOut.cols, true}, exec);
        },
        [&] { cv::ptm::relight(p.mat, kLight, out); });
}

BENCHMARK(BM_Relight_Ratio_Planar)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Relight_Ratio_SameLayout)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Relight_Core)->Arg(512)->Arg(1024)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Relight_CoreInterleaved)->Arg(512)->Arg(1024)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Relight_Module)->Arg(512)->Arg(1024)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Relight_CoreFloat)->Arg(512)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_Relight_ModuleFloat)->Arg(512)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace opencv_perf
