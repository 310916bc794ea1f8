// SPDX-License-Identifier: Apache-2.0
// The exact fast search against the brute-force reference, with either lower bound (spectral,
// box sums): same candidate set, same best, on random and adversarial inputs (constant images
// where every bound is tight, large offsets where prefix sums cancel), with tolerances, floors
// and exclusions. Also: the FFT against a direct DFT, and the spectral bound against every
// candidate's true distance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "ptm/error.hpp"
#include "search/search.hpp"

namespace {

using ptm::detail::BoundKind;
using ptm::detail::Rect;
using ptm::detail::SearchQuery;
using ptm::detail::SearchSource;

ptm::FeatureImage randomImage(int w, int h, int channels, std::uint32_t seed, float offset = 0, float noise = 1) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, 1.0f);
    ptm::FeatureImage f(w, h, channels);
    // Smooth-ish: running average of noise, so neighbouring candidates are similar (like textures).
    for (int c = 0; c < channels; ++c)
        for (int y = 0; y < h; ++y) {
            float run = 0;
            for (int x = 0; x < w; ++x) {
                run = 0.7f * run + 0.3f * n(rng);
                f.plane(c)[std::size_t(y) * w + x] = offset + noise * run;
            }
        }
    return f;
}

// An L-shaped query whose target is the example at (tx, ty) plus noise.
SearchQuery lQuery(const ptm::FeatureImage& img, int block, int overlap, int tx, int ty, float noise,
                   std::uint32_t seed) {
    SearchQuery q;
    q.rects = {Rect{0, 0, overlap, block}, Rect{overlap, 0, block - overlap, overlap}};
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, noise);
    for (const Rect& r : q.rects) {
        std::vector<float> t(std::size_t(r.area()) * img.channels);
        for (int c = 0; c < img.channels; ++c)
            for (int y = 0; y < r.h; ++y)
                for (int x = 0; x < r.w; ++x)
                    t[std::size_t(c) * r.area() + y * r.w + x] =
                        img.plane(c)[std::size_t(ty + r.y + y) * img.width + tx + r.x + x] + n(rng);
        q.target.push_back(std::move(t));
    }
    return q;
}

void expectSame(const SearchSource& src, const SearchQuery& q, const ptm::Exec& exec = {}) {
    ptm::detail::SearchStats sb, sf;
    const auto brute = ptm::detail::searchBrute(src, q, exec, sb);
    const auto fast = ptm::detail::searchFast(src, q, exec, sf);
    EXPECT_EQ(brute.best, fast.best);
    EXPECT_EQ(brute.accepted, fast.accepted);
    ASSERT_FALSE(fast.accepted.empty());
    // Every candidate is accounted for exactly once: rejected by some bound or measured
    // (the seeds' distances are measured twice: to seed the threshold, then in their chunk).
    std::int64_t rejected = sf.rejectedBySpectralBound;
    for (auto r : sf.rejectedAtLevel) rejected += r;
    const std::int64_t excluded = q.excluded.empty() ? 0 : std::count(q.excluded.begin(), q.excluded.end(), 1);
    const auto seeds = std::min<std::int64_t>(std::int64_t(ptm::detail::kSeedCandidates), src.candidates() - excluded);
    EXPECT_EQ(rejected + sf.rejectedByPartialDistance + sf.fullDistances - seeds + excluded, src.candidates());
    if (src.spectral()) {
        EXPECT_EQ(sf.rejectedAtLevel[0], 0);
    } else {
        EXPECT_EQ(sf.rejectedBySpectralBound, 0);
    }
}

// The same image prepared for both bounds.
struct Sources {
    SearchSource spectral, boxes;
    Sources(const ptm::FeatureImage& img, int block)
        : spectral(img, block, {}, BoundKind::Spectral), boxes(img, block, {}, BoundKind::Boxes) {}
};

void expectSame(const Sources& s, const SearchQuery& q, const ptm::Exec& exec = {}) {
    ASSERT_NE(s.spectral.spectral(), nullptr);
    ASSERT_EQ(s.boxes.spectral(), nullptr);
    expectSame(s.spectral, q, exec);
    expectSame(s.boxes, q, exec);
}

TEST(Search, FastEqualsBruteOnRandomQueries) {
    const ptm::FeatureImage img = randomImage(64, 56, 9, 1);
    const Sources src(img, 16);
    int query = 0;
    for (double tol : {0.0, 0.1, 0.5})
        for (float noise : {0.0f, 0.05f, 0.5f, 3.0f}) {
            SearchQuery q = lQuery(img, 16, 4, 5 + query * 3, 7 + query, noise, std::uint32_t(query));
            q.tolerance = tol;
            expectSame(src, q);
            ++query;
        }
}

TEST(Search, FastRejectsMostCandidatesEarly) {
    const ptm::FeatureImage img = randomImage(96, 96, 9, 2);
    const Sources src(img, 24);
    SearchQuery q = lQuery(img, 24, 4, 30, 40, 0.1f, 3);
    q.tolerance = 0.1;
    ptm::detail::SearchStats boxes, spectral;
    ptm::detail::searchFast(src.boxes, q, {}, boxes);
    EXPECT_GT(double(boxes.rejectedAtLevel[0]) / double(boxes.candidates), 0.5);
    EXPECT_LT(double(boxes.fullDistances) / double(boxes.candidates), 0.2);
    ptm::detail::searchFast(src.spectral, q, {}, spectral);
    EXPECT_GT(double(spectral.rejectedBySpectralBound) / double(spectral.candidates), 0.5);
    EXPECT_LT(double(spectral.fullDistances) / double(spectral.candidates), 0.2);
}

TEST(Search, ConstantImageEveryBoundTight) {
    // All candidates have distance exactly 0: a bound that rounds above 0 would wrongly reject.
    ptm::FeatureImage img(40, 40, 3);
    for (float& v : img.data) v = 0.3f;
    const Sources src(img, 10);
    SearchQuery q = lQuery(img, 10, 3, 0, 0, 0.0f, 1);
    for (const SearchSource* s : {&src.spectral, &src.boxes}) {
        ptm::detail::SearchStats stats;
        const auto fast = ptm::detail::searchFast(*s, q, {}, stats);
        EXPECT_EQ(std::int64_t(fast.accepted.size()), s->candidates());
    }
    expectSame(src, q);
}

TEST(Search, LargeOffsetsDoNotBreakTheBounds) {
    // Values ~1e4 with variations ~1e-2: prefix sums reach ~1e8 and cancel heavily.
    const ptm::FeatureImage img = randomImage(48, 48, 4, 5, 1.0e4f, 0.01f);
    const Sources src(img, 12);
    for (std::uint32_t k = 0; k < 4; ++k) {
        SearchQuery q = lQuery(img, 12, 3, int(3 + 7 * k), int(2 + 5 * k), 0.0f, k);
        q.tolerance = 0.05;
        expectSame(src, q);
    }
}

TEST(Search, FloorAndExclusionsAreHonoured) {
    const ptm::FeatureImage img = randomImage(50, 50, 9, 6);
    const Sources src(img, 12);
    SearchQuery q = lQuery(img, 12, 3, 10, 10, 0.0f, 2);
    q.excluded.assign(std::size_t(src.boxes.candidates()), 0);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) q.excluded[std::size_t(10 + dy) * src.boxes.candidatesX() + 10 + dx] = 1;
    ptm::detail::SearchStats s;
    const auto r = ptm::detail::searchBrute(src.boxes, q, {}, s);
    EXPECT_GT(r.best, 0.0);  // the exact copy at (10, 10) is excluded
    for (auto idx : r.accepted) EXPECT_EQ(q.excluded[std::size_t(idx)], 0);
    expectSame(src, q);
    q.floor = 30.0 * r.best;  // a floor far above the best admits many more
    const auto wide = ptm::detail::searchBrute(src.boxes, q, {}, s);
    EXPECT_GT(wide.accepted.size(), r.accepted.size());
    expectSame(src, q);
}

TEST(Search, ThreadCountDoesNotChangeResults) {
    const ptm::FeatureImage img = randomImage(70, 60, 9, 8);
    const Sources src(img, 16);
    SearchQuery q = lQuery(img, 16, 5, 20, 11, 0.2f, 4);
    q.tolerance = 0.1;
    for (const SearchSource* s : {&src.spectral, &src.boxes}) {
        ptm::detail::SearchStats s1, s3;
        const auto a = ptm::detail::searchFast(*s, q, ptm::Exec{1, {}}, s1);
        const auto b = ptm::detail::searchFast(*s, q, ptm::Exec{3, {}}, s3);
        EXPECT_EQ(a.accepted, b.accepted);
        EXPECT_EQ(s1.rejectedAtLevel, s3.rejectedAtLevel);
        EXPECT_EQ(s1.rejectedBySpectralBound, s3.rejectedBySpectralBound);
    }
    expectSame(src, q, ptm::Exec{2, {}});
}

TEST(Search, FourSidedQuery) {
    // Tileable outputs give up to four overlap strips.
    const ptm::FeatureImage img = randomImage(60, 60, 9, 9);
    const Sources src(img, 16);
    SearchQuery four = lQuery(img, 16, 4, 3, 3, 0.3f, 5);
    four.rects = {Rect{0, 0, 4, 16}, Rect{12, 0, 4, 16}, Rect{4, 0, 8, 4}, Rect{4, 12, 8, 4}};
    four.target.clear();
    std::mt19937 rng(1);
    std::normal_distribution<float> n(0.0f, 0.3f);
    for (const Rect& r : four.rects) {
        std::vector<float> t(std::size_t(r.area()) * 9);
        for (float& v : t) v = n(rng);
        four.target.push_back(t);
    }
    four.tolerance = 0.2;
    expectSame(src, four);
}

TEST(Fft, MatchesDirectDftWithinItsErrorBound) {
    for (int n : {1, 2, 4, 8, 64, 256}) {
        const ptm::detail::FftTile fft(n);
        constexpr int L = ptm::detail::kFftLanes;
        std::mt19937 rng(static_cast<std::uint32_t>(n));
        std::normal_distribution<double> g(0.0, 1.0);
        std::vector<double> re(std::size_t(n) * L), im(re.size());
        for (double& v : re) v = g(rng);
        for (double& v : im) v = g(rng);
        for (bool inverse : {false, true}) {
            std::vector<std::complex<long double>> twiddle;
            for (int k = 0; k < n; ++k) {
                const long double a = (inverse ? 2 : -2) * std::numbers::pi_v<long double> * k / n;
                twiddle.emplace_back(std::cos(a), std::sin(a));
            }
            std::vector<double> r = re, i = im;
            fft.transform(r.data(), i.data(), inverse);
            for (int l = 0; l < L; ++l) {
                double err = 0, norm = 0;
                for (int k = 0; k < n; ++k) {
                    std::complex<long double> sum = 0;
                    for (int j = 0; j < n; ++j)
                        sum += std::complex<long double>(re[std::size_t(j) * L + l], im[std::size_t(j) * L + l]) *
                               twiddle[std::size_t(j * k % n)];
                    const std::complex<long double> got(r[std::size_t(k) * L + l], i[std::size_t(k) * L + l]);
                    err += double(std::norm(got - sum));
                    norm += double(std::norm(sum));
                }
                EXPECT_LE(std::sqrt(err), fft.relativeError() * std::sqrt(norm)) << "n " << n << " lane " << l;
            }
        }
    }
    EXPECT_THROW(ptm::detail::FftTile(12), ptm::Error);
}

TEST(Fft, PrunedTransformOfZeroPaddedSequencesMatchesTheFullOne) {
    constexpr int L = ptm::detail::kFftLanes;
    for (const auto& [n, m] : std::vector<std::pair<int, int>>{{8, 1}, {8, 4}, {64, 16}, {256, 32}}) {
        const ptm::detail::FftTile full(n), small(m);
        std::mt19937 rng(static_cast<std::uint32_t>(n + m));
        std::normal_distribution<double> g(0.0, 1.0);
        std::vector<double> re(std::size_t(n) * L, 0.0), im(re.size(), 0.0);
        for (std::size_t i = 0; i < std::size_t(m) * L; ++i) re[i] = g(rng), im[i] = g(rng);
        std::vector<double> inRe(re.begin(), re.begin() + m * L), inIm(im.begin(), im.begin() + m * L);
        std::vector<double> outRe(re.size()), outIm(re.size()), scratch(std::size_t(2) * m * L);
        full.forwardPruned(inRe.data(), inIm.data(), small, outRe.data(), outIm.data(), scratch.data());
        full.transform(re.data(), im.data(), false);
        double err = 0, norm = 0;
        for (std::size_t i = 0; i < re.size(); ++i) {
            err += (outRe[i] - re[i]) * (outRe[i] - re[i]) + (outIm[i] - im[i]) * (outIm[i] - im[i]);
            norm += re[i] * re[i] + im[i] * im[i];
        }
        // Both are within relativeError() of the exact transform.
        EXPECT_LE(std::sqrt(err), 2 * full.relativeError() * std::sqrt(norm)) << n << " from " << m;
        EXPECT_GT(norm, 0.0);
    }
}

// The bit-reversed paths the spectral bound uses are the same arithmetic as the plain ones, only
// stored in another order: identical values, not just close ones.
TEST(Fft, BitReversedPathsGiveIdenticalValues) {
    constexpr int L = ptm::detail::kFftLanes;
    for (const auto& [n, m] : std::vector<std::pair<int, int>>{{8, 4}, {64, 16}, {256, 32}}) {
        const ptm::detail::FftTile full(n), small(m);
        std::mt19937 rng(static_cast<std::uint32_t>(3 * n + m));
        std::normal_distribution<double> g(0.0, 1.0);
        std::vector<double> re(std::size_t(n) * L), im(re.size());
        for (double& v : re) v = g(rng);
        for (double& v : im) v = g(rng);
        for (bool inverse : {false, true}) {
            std::vector<double> plainRe = re, plainIm = im, revRe = re, revIm = im;
            full.transform(plainRe.data(), plainIm.data(), inverse);
            full.bitReverse(revRe.data(), revIm.data());
            EXPECT_NE(revRe, re);  // a real permutation
            full.transformBitReversed(revRe.data(), revIm.data(), inverse);
            EXPECT_EQ(revRe, plainRe) << n;
            EXPECT_EQ(revIm, plainIm) << n;
        }
        const std::vector<double> inRe(re.begin(), re.begin() + m * L), inIm(im.begin(), im.begin() + m * L);
        std::vector<double> outRe(re.size()), outIm(re.size()), revRe(re.size()), revIm(re.size());
        std::vector<double> scratch(std::size_t(2) * m * L);
        full.forwardPruned(inRe.data(), inIm.data(), small, outRe.data(), outIm.data(), scratch.data());
        full.forwardPruned(inRe.data(), inIm.data(), small, revRe.data(), revIm.data(), scratch.data(), true);
        full.bitReverse(revRe.data(), revIm.data());
        EXPECT_EQ(revRe, outRe) << n << " from " << m;
        EXPECT_EQ(revIm, outIm) << n << " from " << m;
    }
}

// Every candidate's spectral bound against its true distance, on textures of both kinds:
// channels carrying independent noise (weak bound) and channels that are mostly one signal
// (the principal channels carry almost everything: the bound must be close to the distance).
TEST(Search, SpectralBoundIsBelowEveryDistanceAndTightOnCorrelatedChannels) {
    const ptm::FeatureImage independent = randomImage(45, 37, 9, 11);  // not powers of two: padded FFT grid
    ptm::FeatureImage correlated = randomImage(45, 37, 9, 12, 0.0f, 0.05f);
    const ptm::FeatureImage base = randomImage(45, 37, 1, 13);
    for (int c = 0; c < 9; ++c)
        for (std::size_t i = 0; i < std::size_t(45 * 37); ++i)
            correlated.plane(c)[i] += float(c + 1) * 0.3f * base.plane(0)[i];
    const ptm::FeatureImage offset = randomImage(45, 37, 4, 14, 1.0e4f, 0.01f);
    for (const ptm::FeatureImage* img : std::vector<const ptm::FeatureImage*>{&independent, &correlated, &offset}) {
        const SearchSource src(*img, 12, {}, BoundKind::Spectral);
        const ptm::detail::SpectralIndex& index = *src.spectral();
        SearchQuery q = lQuery(*img, 12, 3, 7, 5, 0.05f, 3);
        const ptm::detail::QueryLayout layout(q, img->channels);
        std::vector<double> raw(std::size_t(src.candidates()));
        if (img == &independent) {
            EXPECT_TRUE(index.refines()) << "noise needs more channels than the FFT pairs hold";
        }
        const ptm::detail::SpectralQuery sq = index.rawBounds(q.rects, q.target, {}, raw.data());
        const double shift = sq.shift;
        double boundSum = 0, distanceSum = 0;
        for (int cy = 0; cy < src.candidatesY(); ++cy)
            for (int cx = 0; cx < src.candidatesX(); ++cx) {
                const double d = ptm::detail::overlapDistance(src, layout, cx, cy);
                const double r0 = raw[std::size_t(cy) * src.candidatesX() + cx];
                // With the direct channels added (when the index has any): tighter, still below d.
                const double r = index.refines() ? index.refine(sq, q.rects, r0, cx, cy) : r0;
                ASSERT_GE(r, r0);
                const double b = index.bound(r, shift);
                ASSERT_LE(b, d) << "candidate " << cx << ", " << cy;
                ASSERT_LE(r, index.rejectionLimit(d, shift))
                    << "the rejection limit rejects candidate " << cx << ", " << cy << " at its own distance";
                boundSum += b;
                distanceSum += d;
            }
        if (img == &correlated) {
            EXPECT_GT(boundSum, 0.9 * distanceSum);
        }
        EXPECT_GT(boundSum, 0.0);
    }
}

// Padded heights of 8, 16 and 32 rows: 1, 2 and 4 frequency-row tiles, where the tiles that are
// their own mirrors (the first, the middle one) make up all or half of the inverse along x.
TEST(Search, SpectralBoundHoldsForEveryRowTileCount) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{20, 7}, {9, 13}, {33, 27}, {70, 16}}) {
        SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
        ptm::FeatureImage img = randomImage(w, h, 9, std::uint32_t(20 + w), 0.0f, 0.05f);
        const ptm::FeatureImage base = randomImage(w, h, 1, std::uint32_t(40 + h));
        for (int c = 0; c < 9; ++c)
            for (std::size_t i = 0; i < std::size_t(w) * h; ++i)
                img.plane(c)[i] += float(c + 1) * 0.3f * base.plane(0)[i];
        const int block = 6;
        const Sources src(img, block);
        const ptm::detail::SpectralIndex& index = *src.spectral.spectral();
        SearchQuery q = lQuery(img, block, 2, w / 3, h / 4, 0.05f, 5);
        const ptm::detail::QueryLayout layout(q, img.channels);
        std::vector<double> raw(std::size_t(src.spectral.candidates()));
        const ptm::detail::SpectralQuery sq = index.rawBounds(q.rects, q.target, {}, raw.data());
        double boundSum = 0, distanceSum = 0;
        for (int cy = 0; cy < src.spectral.candidatesY(); ++cy)
            for (int cx = 0; cx < src.spectral.candidatesX(); ++cx) {
                const double d = ptm::detail::overlapDistance(src.spectral, layout, cx, cy);
                const double r0 = raw[std::size_t(cy) * src.spectral.candidatesX() + cx];
                const double r = index.refines() ? index.refine(sq, q.rects, r0, cx, cy) : r0;
                const double b = index.bound(r, sq.shift);
                ASSERT_LE(b, d) << "candidate " << cx << ", " << cy;
                boundSum += b;
                distanceSum += d;
            }
        EXPECT_GT(boundSum, 0.9 * distanceSum);  // tight: the correlation's values are right, not just low
        for (double tol : {0.0, 0.2}) {
            q.tolerance = tol;
            expectSame(src, q);
        }
    }
}

TEST(Search, BlockLargerThanImageIsAnError) { EXPECT_THROW(SearchSource(randomImage(8, 8, 1, 1), 9, {}), ptm::Error); }

}  // namespace
