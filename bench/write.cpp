// SPDX-License-Identifier: Apache-2.0
// Writing speed: the writers' dispatched passes (format/quantise_kernels.hpp) against the plain
// scalar loops they replace, and whole encodes at the active level against the scalar level, in
// one run, on a 2048² LRGB PTM with fit-like coefficients (smooth, noisy, a few outliers).
//   bench_write                        every benchmark, then the ratios
//   PTMKIT_SIMD=avx2 bench_write       capped at AVX2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bench_times.hpp"
#include "format/quantise_kernels.hpp"
#include "ptm/format.hpp"
#include "ptm/model.hpp"
#include "ptm/simd.hpp"
#include "simd/simd.hpp"

namespace {

constexpr int kSide = 2048;

const ptm::Ptm& lrgb() {
    static const ptm::Ptm p = [] {
        ptm::Ptm out(kSide, kSide, ptm::PtmFormat::Lrgb);
        std::mt19937 rng(1);
        std::normal_distribution<float> noise(0.0f, 0.02f);
        for (int q = 0; q < out.planes(); ++q) {
            const float centre = q >= 6 ? 0.5f : (q < 3 ? -0.3f : (q == 5 ? 0.5f : 0.0f));
            for (int y = 0; y < kSide; ++y)
                for (int x = 0; x < kSide; ++x)
                    out.at(q, x, y) = centre +
                                      0.3f * std::sin(0.01f * float(x) + float(q)) * std::cos(0.013f * float(y)) +
                                      noise(rng);
            out.at(q, 7 * q, 11 * q) = q < 6 ? 4.0f : 1.0f;  // an outlier the writer may clip
        }
        return out;
    }();
    return p;
}

const ptm::Ptm& rgb() {
    static const ptm::Ptm p = [] {
        ptm::Ptm out(kSide, kSide, ptm::PtmFormat::Rgb);
        const ptm::Ptm& l = lrgb();
        for (int q = 0; q < out.planes(); ++q) std::copy(l.plane(q % 6), l.plane(q % 6) + l.pixelCount(), out.plane(q));
        return out;
    }();
    return p;
}

// The judged values of one coefficient as chooseAll collects them (2^18, file units) and weights.
struct Judged {
    std::vector<float> xs, weights;
};
const Judged& judged() {
    static const Judged j = [] {
        Judged out;
        const ptm::Ptm& p = lrgb();
        for (std::size_t q = 0; q < p.pixelCount(); q += 16) {
            out.xs.push_back(p.plane(0)[q] * 255.0f);
            out.weights.push_back(0.3f + 0.5f * float(q % 7) / 7.0f);
        }
        return out;
    }();
    return j;
}

// ---- the plain scalar loops the kernels replaced (format/write.cpp) ----

void plainToBytes(const float* src, std::size_t n, double factor, double offset, std::uint8_t* dst) {
    for (std::size_t x = 0; x < n; ++x)
        dst[x] = std::uint8_t(int(std::clamp(double(src[x]) * factor + offset, 0.0, 255.0) + 0.5));
}

double plainQuantisationError(const float* xs, const float* weights, std::size_t n, float scale, int bias) {
    const double factor = 1.0 / double(scale), offset = double(bias);
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const int byte = int(std::clamp(double(xs[i]) * factor + offset, 0.0, 255.0) + 0.5);
        const double e = double(xs[i]) - double(ptm::units::coeffFromByte(byte, scale, bias)) * 255.0;
        sum += double(weights[i]) * e * e;
    }
    return sum;
}

struct PlainRange {
    float lo, hi;
    std::size_t bad, extreme;
};
PlainRange plainRange(const float* d, std::size_t n) {
    PlainRange r{d[0], d[0], std::size_t(-1), 0};
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(d[i])) {
            r.bad = i;
            break;
        }
        r.lo = std::min(r.lo, d[i]);
        r.hi = std::max(r.hi, d[i]);
        if (std::fabs(d[i]) > std::fabs(d[r.extreme])) r.extreme = i;
    }
    return r;
}

// ---- benchmarks: items = values processed ----

void BM_QuantisePlain(benchmark::State& state) {
    const ptm::Ptm& p = lrgb();
    std::vector<std::uint8_t> out(p.pixelCount());
    for (auto _ : state) {
        plainToBytes(p.plane(1), p.pixelCount(), 255.0 / 0.8, 100.0, out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.pixelCount()));
}
void BM_Quantise(benchmark::State& state) {
    const ptm::Ptm& p = lrgb();
    std::vector<std::uint8_t> out(p.pixelCount());
    const auto& k = ptm::detail::quantiseKernels();
    for (auto _ : state) {
        k.toBytes(p.plane(1), p.pixelCount(), 255.0 / 0.8, 100.0, out.data(), 1);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.pixelCount()));
}

void BM_RangePlain(benchmark::State& state) {
    const ptm::Ptm& p = lrgb();
    for (auto _ : state) benchmark::DoNotOptimize(plainRange(p.plane(2), p.pixelCount()));
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.pixelCount()));
}
void BM_Range(benchmark::State& state) {
    const ptm::Ptm& p = lrgb();
    const auto& k = ptm::detail::quantiseKernels();
    for (auto _ : state) benchmark::DoNotOptimize(k.range(p.plane(2), p.pixelCount()));
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.pixelCount()));
}

void BM_QuantisationErrorPlain(benchmark::State& state) {
    const Judged& j = judged();
    for (auto _ : state)
        benchmark::DoNotOptimize(plainQuantisationError(j.xs.data(), j.weights.data(), j.xs.size(), 0.9f, 120));
    state.SetItemsProcessed(state.iterations() * std::int64_t(j.xs.size()));
}
void BM_QuantisationError(benchmark::State& state) {
    const Judged& j = judged();
    const auto& k = ptm::detail::quantiseKernels();
    for (auto _ : state)
        benchmark::DoNotOptimize(k.quantisationError(j.xs.data(), j.weights.data(), j.xs.size(), 0.9f, 120));
    state.SetItemsProcessed(state.iterations() * std::int64_t(j.xs.size()));
}

// Whole encodes (scale/bias choice + payload), 2 threads; range(0) = 1 forces the scalar level.
void encodeBench(benchmark::State& state, const ptm::Ptm& p, ptm::FileFormat format) {
    std::optional<ptm::simd::ForceLevel> force;
    if (state.range(0) == 1) force.emplace(ptm::simd::Level::Scalar);
    ptm::WriteParams o;
    o.format = format;
    o.jpegQuality = 90;
    for (auto _ : state) benchmark::DoNotOptimize(ptm::encodePtm(p, o).size());
    state.SetItemsProcessed(state.iterations() * std::int64_t(p.pixelCount()));
}
void BM_WriteLrgb(benchmark::State& state) { encodeBench(state, lrgb(), ptm::FileFormat::Lrgb); }
void BM_WriteRgb(benchmark::State& state) { encodeBench(state, rgb(), ptm::FileFormat::Rgb); }

BENCHMARK(BM_QuantisePlain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Quantise)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RangePlain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Range)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuantisationErrorPlain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QuantisationError)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WriteLrgb)->ArgName("scalar")->Arg(1)->Arg(0)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteRgb)->ArgName("scalar")->Arg(1)->Arg(0)->UseRealTime()->Unit(benchmark::kMillisecond);

// Prints the usual table, then each dispatched pass as a speed-up over its reference.
class RatioReporter : public ptm::bench::TimesReporter {
public:
    void Finalize() override {
        ConsoleReporter::Finalize();
        const auto ratio = [&](const std::string& ref, const std::string& fast, const char* what) {
            const auto a = times_.find(ref), b = times_.find(fast);
            if (a == times_.end() || b == times_.end()) return;
            std::printf("%-40s %.2fx faster (real time), %.2fx (CPU time) at %s\n", what,
                        a->second.real / b->second.real, a->second.cpu / b->second.cpu, ptm::simdLevel());
        };
        ratio("BM_QuantisePlain", "BM_Quantise", "quantise vs the plain loop:");
        ratio("BM_RangePlain", "BM_Range", "range scan vs the plain loop:");
        ratio("BM_QuantisationErrorPlain", "BM_QuantisationError", "quantisation error vs the plain loop:");
        ratio("BM_WriteLrgb/scalar:1/real_time", "BM_WriteLrgb/scalar:0/real_time",
              "encodePtm LRGB 2048² vs scalar level:");
        ratio("BM_WriteRgb/scalar:1/real_time", "BM_WriteRgb/scalar:0/real_time",
              "encodePtm RGB 2048² vs scalar level:");
    }
};

}  // namespace

int main(int argc, char** argv) {
    RatioReporter reporter;
    return ptm::bench::runBenchmarks(argc, argv, reporter, [] {});
}
