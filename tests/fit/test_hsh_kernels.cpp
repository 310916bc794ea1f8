// SPDX-License-Identifier: Apache-2.0
// The HSH fitter's kernels (rti/hsh_kernels.hpp) at every SIMD level this CPU runs, against the
// plain composition they replace: the fused solve-and-quantise is the solve, then the
// eight-pixel quantisation; the fused solve-and-tail-test is the solve, then a value-by-value
// scan; the step moment is the integer sum; and the order statistic of the range choice is
// nth_element's.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "ptm_test/simd_levels.hpp"
#include "rti/hsh_kernels.hpp"
#include "rti/rti_internal.hpp"
#include "simd/simd.hpp"

using namespace ptm;

namespace {

constexpr int T = 9, kPerPixel = 3 * T, kRun = detail::kHshRun;

const detail::HshKernels& kernelsAt(simd::Level level) {
    simd::ForceLevel force(level);
    return detail::hshKernels();
}

// A run of 16-bit sums (three bands), a Cholesky factor, a ridge inverse and a term grid like the
// fitter's, from random numbers: the grid's ranges leave some coefficients beyond both ends.
struct SolveRun {
    std::array<std::array<std::array<std::int16_t, kRun>, T>, 3> planes{};
    std::array<double, T * T> cholesky{}, inverse{}, gram{};
    double unit = 1.0 / 2048;
    std::array<double, T> bias{}, perUnit{};
    std::array<float, T> scale{}, floatBias{};

    explicit SolveRun(unsigned seed) {
        std::mt19937 rng(seed);
        std::uniform_int_distribution<int> step(-30000, 30000);
        std::uniform_real_distribution<double> any(-1, 1);
        for (auto& band : planes)
            for (auto& plane : band)
                for (auto& v : plane) v = std::int16_t(step(rng));
        std::array<double, 20 * T> a{};  // AᵀA of 20 random lights: positive definite
        for (double& v : a) v = any(rng);
        for (int i = 0; i < T; ++i)
            for (int j = 0; j < T; ++j) {
                double s = 0;
                for (int k = 0; k < 20; ++k) s += a[k * T + i] * a[k * T + j];
                gram[i * T + j] = s;
                inverse[i * T + j] = i == j ? 0.2 : 0.01 * (i + j) - 0.05;  // symmetric
                cholesky[i * T + j] = j < i ? any(rng) : j == i ? 1 + std::abs(any(rng)) : 0;
            }
        for (int t = 0; t < T; ++t) {
            scale[t] = float(1 + std::abs(any(rng)) * 4);
            floatBias[t] = float(any(rng) * 4 - scale[t] / 2);
            bias[t] = floatBias[t];
            perUnit[t] = 255.0 / scale[t];
        }
        scale[4] = 0, perUnit[4] = 0;  // an empty range: its term is never moved
    }
    detail::HshGrid grid() const {
        return {T, gram.data(), bias.data(), perUnit.data(), scale.data(), floatBias.data()};
    }
    // The solve of band `band`'s first `count` pixels, outputs pixel-major with 27 per pixel.
    detail::HshSolveRun solve(int band, int count, const std::int16_t** rows, double* b, double* c,
                              double* moments = nullptr) const {
        for (int k = 0; k < T; ++k) rows[k] = planes[std::size_t(band)][std::size_t(k)].data();
        return {T,
                count,
                rows,
                unit,
                cholesky.data(),
                inverse.data(),
                b ? b + band * T : nullptr,
                c ? c + band * T : nullptr,
                kPerPixel,
                kPerPixel,
                moments};
    }
};

}  // namespace

TEST(HshKernels, SolveAndQuantiseIsTheSolveThenTheEightPixelQuantisation) {
    const SolveRun run(3);
    const detail::HshGrid grid = run.grid();
    for (const simd::Level level : test::supportedLevels()) {
        const auto& k = kernelsAt(level);
        for (const int count : {kRun, 61, 5}) {
            SCOPED_TRACE("level " + std::to_string(int(level)) + ", " + std::to_string(count) + " pixels");
            std::vector<double> b(kRun * kPerPixel, 0.0), c(kRun * kPerPixel, 0.0);
            const std::int16_t* rows[T];
            for (int band = 0; band < 3; ++band) k.solveRun(run.solve(band, count, rows, b.data(), c.data()));
            // The reference: groups of eight pixel pointers, the missing ones on zeros.
            std::vector<std::uint8_t> expected(kRun * kPerPixel, 0), got(kRun * kPerPixel, 0);
            std::vector<double> expectedErrors(kRun, 0.0);
            const std::vector<double> zeros(kPerPixel, 0.0);
            std::vector<std::uint8_t> spare(kPerPixel);
            for (int q0 = 0; q0 < count; q0 += detail::kHshQuantiseLanes) {
                const double* bp[detail::kHshQuantiseLanes];
                const double* cp[detail::kHshQuantiseLanes];
                std::uint8_t* out[detail::kHshQuantiseLanes];
                double errors[detail::kHshQuantiseLanes];
                for (int q = 0; q < detail::kHshQuantiseLanes; ++q) {
                    const bool real = q0 + q < count;
                    bp[q] = real ? b.data() + (q0 + q) * kPerPixel : zeros.data();
                    cp[q] = real ? c.data() + (q0 + q) * kPerPixel : zeros.data();
                    out[q] = real ? expected.data() + (q0 + q) * kPerPixel : spare.data();
                }
                k.quantiseLanes(grid, bp, cp, out, errors);
                for (int q = 0; q < detail::kHshQuantiseLanes && q0 + q < count; ++q)
                    expectedErrors[q0 + q] = errors[q];
            }
            double errors[kRun] = {};
            for (int band = 0; band < 3; ++band)
                k.solveQuantiseRun(run.solve(band, count, rows, nullptr, nullptr), grid, band, got.data(), kPerPixel,
                                   errors);
            EXPECT_EQ(got, expected);
            for (int q = 0; q < count; ++q) EXPECT_EQ(errors[q], expectedErrors[q]) << "pixel " << q;
            // The pixels beyond the run are not written.
            for (std::size_t i = std::size_t(count) * kPerPixel; i < got.size(); ++i) ASSERT_EQ(got[i], 0);
        }
    }
}

TEST(HshKernels, SolveAndTailTestIsTheSolveThenAValueByValueScan) {
    const SolveRun run(5);
    for (const simd::Level level : test::supportedLevels()) {
        const auto& k = kernelsAt(level);
        for (const int count : {kRun, 37}) {
            SCOPED_TRACE("level " + std::to_string(int(level)) + ", " + std::to_string(count) + " pixels");
            std::vector<double> c(kRun * kPerPixel, 0.0);
            const std::int16_t* rows[T];
            for (int band = 0; band < 3; ++band) k.solveRun(run.solve(band, count, rows, nullptr, c.data()));
            // Thresholds beyond every value but two: term 0's second smallest and term 1's second
            // largest, so one value of each lies beyond and one equals the threshold.
            std::array<float, T> below{}, above{};
            for (int t = 0; t < T; ++t) {
                std::vector<float> term;
                for (int q = 0; q < count; ++q)
                    for (int band = 0; band < 3; ++band)
                        term.push_back(float(c[std::size_t(q * kPerPixel + band * T + t)]));
                std::sort(term.begin(), term.end());
                below[std::size_t(t)] = t == 0 ? term[1] : term.front() - 1;
                above[std::size_t(t)] = t == 1 ? term[term.size() - 2] : term.back() + 1;
            }
            std::uint64_t expectedBeyond = 0;
            std::array<std::uint32_t, T> expectedLow{}, expectedHigh{}, low{}, high{};
            for (int q = 0; q < count; ++q)
                for (int i = 0; i < kPerPixel; ++i) {
                    const float f = float(c[std::size_t(q * kPerPixel + i)]);
                    const int t = i % T;
                    if (f < below[std::size_t(t)] || f > above[std::size_t(t)]) expectedBeyond |= std::uint64_t(1) << q;
                    expectedLow[std::size_t(t)] += f == below[std::size_t(t)];
                    expectedHigh[std::size_t(t)] += f == above[std::size_t(t)];
                }
            ASSERT_GE(__builtin_popcountll(expectedBeyond), 1);
            ASSERT_LE(__builtin_popcountll(expectedBeyond), 2);
            std::uint64_t beyond = 0;
            std::vector<double> planar(kRun * kPerPixel, 0.0);
            std::array<double, T * T> moments{};
            for (int band = 0; band < 3; ++band)
                beyond |= k.solveTailsRun(run.solve(band, count, rows, nullptr, nullptr, moments.data()), below.data(),
                                          above.data(), low.data(), high.data(), planar.data() + band * T * kRun);
            EXPECT_EQ(beyond, expectedBeyond);
            EXPECT_EQ(low, expectedLow);
            EXPECT_EQ(high, expectedHigh);
            for (int q = 0; q < count; ++q)
                for (int i = 0; i < kPerPixel; ++i)
                    ASSERT_EQ(planar[std::size_t(i * kRun + q)], c[std::size_t(q * kPerPixel + i)]);
            // The step moment: the integer sums over the three bands, exactly.
            for (int i = 0; i < T; ++i)
                for (int j = i; j < T; ++j) {
                    std::int64_t s = 0;
                    for (int band = 0; band < 3; ++band)
                        for (int q = 0; q < count; ++q)
                            s += std::int64_t(run.planes[std::size_t(band)][std::size_t(i)][std::size_t(q)]) *
                                 run.planes[std::size_t(band)][std::size_t(j)][std::size_t(q)];
                    EXPECT_EQ(moments[std::size_t(i * T + j)], double(s)) << i << "," << j;
                }
            // The per-pixel test agrees with the run's marks.
            for (int q = 0; q < count; ++q) {
                std::array<float, kPerPixel> lo{}, hi{};
                std::array<std::uint32_t, kPerPixel> atLo{}, atHi{};
                for (int i = 0; i < kPerPixel; ++i)
                    lo[std::size_t(i)] = below[std::size_t(i % T)], hi[std::size_t(i)] = above[std::size_t(i % T)];
                EXPECT_EQ(
                    k.tailTest(c.data() + q * kPerPixel, lo.data(), hi.data(), kPerPixel, atLo.data(), atHi.data()),
                    bool(expectedBeyond >> q & 1));
            }
        }
    }
}

TEST(HshKernels, ValueAtPositionIsNthElements) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> level(-40, 40);  // many ties
    for (const std::size_t n :
         {std::size_t(1), std::size_t(2), std::size_t(17), std::size_t(1000), std::size_t(100000)}) {
        std::vector<float> v(n);
        for (float& x : v) x = float(level(rng)) * 0.25f;
        for (const std::size_t at :
             {std::size_t(0), std::size_t(1), n / 32, n / 16, n / 2, n - 1 - n / 16, n - 2, n - 1}) {
            if (at >= n) continue;
            std::vector<float> copy = v;
            std::nth_element(copy.begin(), copy.begin() + std::ptrdiff_t(at), copy.end());
            EXPECT_EQ(detail::valueAtPosition(v, at), copy[at]) << "n " << n << ", position " << at;
        }
    }
}
