// SPDX-License-Identifier: Apache-2.0
// Synthesis at every SIMD level this CPU runs (simd::ForceLevel), in one process: the search's
// kernels (FFT, cross spectrum, overlap distance, the spectral bound's raw values, the cascade's
// bookkeeping) and the composition are built without FMA contraction, so the fast search at
// every level writes the same file as at the scalar level and as brute force.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "bumpy_ptm.hpp"
#include "ptm/format.hpp"
#include "ptm/synth.hpp"
#include "search/search.hpp"
#include "search/search_kernels.hpp"
#include "simd/simd.hpp"

using namespace ptm;

namespace {

struct Output {
    std::vector<std::uint8_t> file;  // the PTM as written (encodePtm)
    std::vector<float> coefficients;
    std::vector<std::int32_t> sourceX, sourceY;
};

Output synthesizeAt(simd::Level level, const Ptm& example, SearchMode search, bool tileable) {
    simd::ForceLevel force(level);
    SynthesisParams p;
    p.block = 16;
    p.overlap = 4;
    p.seed = 7;
    p.search = search;
    p.tileable = tileable;
    p.seam = SeamMode::Blend;  // the composition blends, not only copies
    const SynthesisResult r = synthesize(example, 90, 75, p);
    return {encodePtm(r.ptm), std::vector<float>(r.ptm.data().begin(), r.ptm.data().end()), r.map.sourceX,
            r.map.sourceY};
}

void expectSame(const Output& a, const Output& b, const char* what) {
    EXPECT_EQ(a.file, b.file) << what;
    EXPECT_EQ(a.coefficients, b.coefficients) << what;
    EXPECT_EQ(a.sourceX, b.sourceX) << what;
    EXPECT_EQ(a.sourceY, b.sourceY) << what;
}

}  // namespace

TEST(SimdLevels, SynthesisIsIdenticalAtEveryLevelAndToBruteForce) {
    const Ptm example = test::bumpyPtm(64, 56, 3, 0, 4.0f);
    for (const bool tileable : {false, true}) {
        const Output brute = synthesizeAt(simd::Level::Scalar, example, SearchMode::Brute, tileable);
        const Output scalar = synthesizeAt(simd::Level::Scalar, example, SearchMode::Fast, tileable);
        ASSERT_FALSE(scalar.file.empty());
        expectSame(scalar, brute, "scalar fast vs brute");
        int levels = 0;
        for (int l = 1; l < simd::kLevels; ++l) {
            if (!simd::supported(simd::Level(l))) continue;
            ++levels;
            SCOPED_TRACE(simd::name(simd::Level(l)));
            expectSame(synthesizeAt(simd::Level(l), example, SearchMode::Fast, tileable), scalar, "fast vs scalar");
            expectSame(synthesizeAt(simd::Level(l), example, SearchMode::Brute, tileable), brute, "brute vs scalar");
        }
        if (levels == 0) GTEST_LOG_(INFO) << "only the scalar level is available: nothing to compare it with";
    }
}

// The search's bookkeeping kernels at every level against the scalar table and against the plain
// definitions of their header, on rows that are not a whole number of vectors, with exclusions,
// ties, infinities and NaN (which !(b > limit) lets through and b <= limit does not).
namespace {

std::vector<double> testBounds(std::size_t n, unsigned seed) {
    std::vector<double> b(n);
    unsigned s = seed;
    for (std::size_t i = 0; i < n; ++i) {
        s = s * 1664525u + 1013904223u;
        b[i] = double(s >> 8) / double(1u << 24) * 4.0 - 1.0;
        if (i % 37 == 5) b[i] = 0.5;  // ties with the limit below
        if (i % 53 == 7) b[i] = std::numeric_limits<double>::infinity();
        if (i % 61 == 11) b[i] = std::numeric_limits<double>::quiet_NaN();
    }
    return b;
}

std::vector<std::uint8_t> testExcluded(std::size_t n) {
    std::vector<std::uint8_t> e(n);
    for (std::size_t i = 0; i < n; ++i) e[i] = (i * 7 + i / 5) % 9 == 0 ? 1 : 0;
    return e;
}

}  // namespace

TEST(SimdLevels, SearchBookkeepingKernelsAgreeWithTheirDefinitionAtEveryLevel) {
    const auto tables = detail::kSearchKernelsLevels();
    constexpr double kLimit = 0.5;
    for (const int n : {1, 7, 8, 9, 61, 225}) {
        const std::vector<double> bound = testBounds(std::size_t(n), unsigned(n));
        const std::vector<std::uint8_t> excluded = testExcluded(std::size_t(n));
        for (const bool exclude : {false, true}) {
            const std::uint8_t* ex = exclude ? excluded.data() : nullptr;
            std::vector<int> notAbove, atMost;
            int considered = 0;
            for (int x = 0; x < n; ++x) {
                if (ex && ex[x]) continue;
                ++considered;
                if (!(bound[std::size_t(x)] > kLimit)) notAbove.push_back(x);
                if (bound[std::size_t(x)] <= kLimit) atMost.push_back(x);
            }
            std::vector<int> scaledPass;
            const double factor = 1.0 - 1e-9;
            for (int x = 0; x < n; ++x)
                if (!(ex && ex[x]) && !(bound[std::size_t(x)] * factor > kLimit)) scaledPass.push_back(x);
            // residue minima, as smallestBounds' first pass defines them
            std::vector<double> lowest(detail::kSeedCandidates, std::numeric_limits<double>::infinity());
            for (int x = 0; x < n; ++x)
                lowest[std::size_t(x) % detail::kSeedCandidates] =
                    std::min(lowest[std::size_t(x) % detail::kSeedCandidates],
                             ex && ex[x] ? std::numeric_limits<double>::infinity() : bound[std::size_t(x)]);
            for (int l = 0; l < simd::kLevels; ++l) {
                if (!simd::supported(simd::Level(l))) continue;
                ASSERT_NE(tables[std::size_t(l)], nullptr)
                    << "level " << l << " is supported but its table is not declared";
                SCOPED_TRACE(std::string(simd::name(simd::Level(l))) + " n=" + std::to_string(n) +
                             (exclude ? " excluded" : ""));
                const detail::SearchKernels& k = *tables[std::size_t(l)];
                std::vector<int> out(static_cast<std::size_t>(n));
                int kept = -1;
                out.resize(std::size_t(k.firstPass(bound.data(), ex, n, 1.0, kLimit, out.data(), kept)));
                EXPECT_EQ(out, notAbove);
                EXPECT_EQ(kept, considered);
                out.assign(std::size_t(n), 0);
                out.resize(std::size_t(k.firstPass(bound.data(), ex, n, factor, kLimit, out.data(), kept)));
                EXPECT_EQ(out, scaledPass);
                EXPECT_EQ(kept, considered);
                out.assign(std::size_t(n), 0);
                out.resize(std::size_t(k.atMost(bound.data(), ex, n, kLimit, out.data())));
                EXPECT_EQ(out, atMost);
                std::vector<double> low(detail::kSeedCandidates, std::numeric_limits<double>::infinity());
                k.residueMinima(bound.data(), ex, n, low.data());
                for (std::size_t r = 0; r < low.size(); ++r)  // NaN never wins a std::min against a number
                    EXPECT_TRUE(low[r] == lowest[r] || (std::isnan(low[r]) && std::isnan(lowest[r]))) << r;
            }
        }
    }
}

TEST(SimdLevels, SpectralRawValueKernelsAreIdenticalAtEveryLevel) {
    const auto tables = detail::kSearchKernelsLevels();
    // rowTiles = n1 / L as the bound calls it: rows k with k mod 4 = 1 stand for their mirrors' conjugates.
    constexpr int L = detail::kFftLanes, n1 = 32, stride = 4 * L, rows = 29, rowTiles = n1 / L;
    std::vector<double> half(std::size_t(n1) * stride), halfIm(half.size()), energy(std::size_t(rows) * stride);
    for (std::size_t i = 0; i < half.size(); ++i) {
        half[i] = std::sin(0.37 * double(i)) * 3.0;
        halfIm[i] = std::cos(0.11 * double(i)) - 0.25;
    }
    for (std::size_t i = 0; i < energy.size(); ++i) energy[i] = 2.0 + std::sin(0.7 * double(i));
    struct Result {
        std::vector<double> re, im, raw;
    };
    auto run = [&](const detail::SearchKernels& k, int xb) {
        Result r{std::vector<double>(std::size_t(n1) * L), std::vector<double>(std::size_t(n1) * L),
                 std::vector<double>(std::size_t(rows) * 13, -7.0)};
        k.hermitianPair(half.data(), halfIm.data(), stride, n1, rowTiles, L, xb, nullptr, r.re.data(), r.im.data());
        // 5 lanes of a tile into rows of 13: the other entries stay as they were
        k.rawValues(r.re.data(), rows, 5, energy.data() + 3, stride, 1.75, 1.0 / 1024, 1e-6, r.raw.data() + 2, 13);
        return r;
    };
    for (const int xb : {-1, 2 * L}) {
        const Result scalar = run(*tables[0], xb);
        // the definitions, at the baseline
        for (int k = 0; k < n1; ++k) {
            // The stored rows (k mod rowTiles <= rowTiles / 2), and the others as their mirrors' conjugates.
            auto value = [&](int row, int x, bool imaginary) {
                const int t = row % rowTiles;
                if (2 * t <= rowTiles) return (imaginary ? halfIm : half)[std::size_t(row) * stride + std::size_t(x)];
                const int m = (n1 - row) % n1;
                return imaginary ? -halfIm[std::size_t(m) * stride + std::size_t(x)]
                                 : half[std::size_t(m) * stride + std::size_t(x)];
            };
            const int mirror = (n1 - k) % n1;
            for (int l = 0; l < L; ++l) {
                const double ar = 0.5 * (value(k, L + l, false) + value(mirror, L + l, false));
                const double ai = 0.5 * (value(k, L + l, true) - value(mirror, L + l, true));
                const double br = xb < 0 ? 0.0 : 0.5 * (value(k, xb + l, false) + value(mirror, xb + l, false));
                const double bi = xb < 0 ? 0.0 : 0.5 * (value(k, xb + l, true) - value(mirror, xb + l, true));
                EXPECT_EQ(scalar.re[std::size_t(k) * L + l], ar - bi) << k;
                EXPECT_EQ(scalar.im[std::size_t(k) * L + l], ai + br) << k;
            }
        }
        for (int y = 0; y < rows; ++y)
            for (int x = 0; x < 13; ++x) {
                const double got = scalar.raw[std::size_t(y) * 13 + x];
                if (x < 2 || x >= 7) {
                    EXPECT_EQ(got, -7.0);
                    continue;
                }
                const double c = scalar.re[std::size_t(y) * L + x - 2] / 1024,
                             e = energy[std::size_t(y) * stride + 3 + x - 2];
                const double margin = 1e-6 + 4 * (DBL_EPSILON / 2) * (1.75 + std::abs(e) + 2 * std::abs(c));
                EXPECT_EQ(got, 1.75 + e - 2 * c - margin);
            }
        for (int l = 1; l < simd::kLevels; ++l) {
            if (!simd::supported(simd::Level(l))) continue;
            SCOPED_TRACE(simd::name(simd::Level(l)));
            ASSERT_NE(tables[std::size_t(l)], nullptr);
            const Result r = run(*tables[std::size_t(l)], xb);
            EXPECT_EQ(r.re, scalar.re);
            EXPECT_EQ(r.im, scalar.im);
            EXPECT_EQ(r.raw, scalar.raw);
        }
        // With an order table (the bound passes the bit-reversal one) element k lands on row order[k].
        std::vector<int> order(static_cast<std::size_t>(n1));
        for (int k = 0; k < n1; ++k) order[std::size_t(k)] = (k * 7 + 3) % n1;
        for (int l = 0; l < simd::kLevels; ++l) {
            if (!simd::supported(simd::Level(l))) continue;
            std::vector<double> re(std::size_t(n1) * L), im(re.size());
            tables[std::size_t(l)]->hermitianPair(half.data(), halfIm.data(), stride, n1, rowTiles, L, xb, order.data(),
                                                  re.data(), im.data());
            for (int k = 0; k < n1; ++k)
                for (int j = 0; j < L; ++j) {
                    EXPECT_EQ(re[std::size_t(order[std::size_t(k)]) * L + j], scalar.re[std::size_t(k) * L + j]);
                    EXPECT_EQ(im[std::size_t(order[std::size_t(k)]) * L + j], scalar.im[std::size_t(k) * L + j]);
                }
        }
    }
}

TEST(SimdLevels, HermitianRowsKernelIsIdenticalAtEveryLevel) {
    const auto tables = detail::kSearchKernelsLevels();
    constexpr int L = detail::kFftLanes, n = 16;
    std::vector<double> zr(std::size_t(n) * L), zi(zr.size()), mr(zr.size()), mi(zr.size());
    for (std::size_t i = 0; i < zr.size(); ++i) {
        zr[i] = std::sin(0.29 * double(i)) * 2.0;
        zi[i] = std::cos(0.13 * double(i)) + 0.5;
        mr[i] = std::sin(0.71 * double(i)) - 0.3;
        mi[i] = std::cos(0.43 * double(i)) * 1.5;
    }
    std::vector<int> mirrorRow(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) mirrorRow[std::size_t(r)] = (r * 5 + 3) % n;
    for (const bool firstTile : {false, true}) {
        SCOPED_TRACE(firstTile ? "first tile" : "other tiles");
        for (int level = 0; level < simd::kLevels; ++level) {
            if (!simd::supported(simd::Level(level))) continue;
            SCOPED_TRACE(simd::name(simd::Level(level)));
            std::vector<double> hr(zr.size(), -1.0), hi(zr.size(), -1.0);
            tables[std::size_t(level)]->hermitianRows(zr.data(), zi.data(), mr.data(), mi.data(), mirrorRow.data(), n,
                                                      firstTile, hr.data(), hi.data());
            // The definition: (Z(k) + conj(Z(−k))) / 2, −k at mirrorRow[r] and the mirror lane.
            for (int r = 0; r < n; ++r)
                for (int l = 0; l < L; ++l) {
                    const int m = firstTile ? (L - l) % L : L - 1 - l;
                    const std::size_t at = std::size_t(r) * L + std::size_t(l),
                                      from = std::size_t(mirrorRow[std::size_t(r)]) * L + std::size_t(m);
                    EXPECT_EQ(hr[at], 0.5 * (zr[at] + mr[from])) << r << ' ' << l;
                    EXPECT_EQ(hi[at], 0.5 * (zi[at] - mi[from])) << r << ' ' << l;
                }
        }
    }
}
