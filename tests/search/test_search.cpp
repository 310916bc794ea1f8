// The exact fast search against the brute-force reference: same candidate set, same best,
// on random and adversarial inputs (constant images where every bound is tight, large offsets
// where prefix sums cancel), with tolerances, floors and exclusions.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "ptm/error.hpp"
#include "search/search.hpp"

namespace {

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
SearchQuery lQuery(const ptm::FeatureImage& img, int block, int overlap, int tx, int ty, float noise, std::uint32_t seed) {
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
    // Every candidate is accounted for exactly once: rejected at some level or measured
    // (the seeds' distances are measured twice: to seed the threshold, then in their chunk).
    std::int64_t rejected = 0;
    for (auto r : sf.rejectedAtLevel) rejected += r;
    const std::int64_t excluded = q.excluded.empty() ? 0 : std::count(q.excluded.begin(), q.excluded.end(), 1);
    const auto seeds = std::min<std::int64_t>(std::int64_t(ptm::detail::kSeedCandidates), src.candidates() - excluded);
    EXPECT_EQ(rejected + sf.rejectedByPartialDistance + sf.fullDistances - seeds + excluded, src.candidates());
}

TEST(Search, FastEqualsBruteOnRandomQueries) {
    const ptm::FeatureImage img = randomImage(64, 56, 9, 1);
    const SearchSource src(img, 16, {});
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
    const SearchSource src(img, 24, {});
    SearchQuery q = lQuery(img, 24, 4, 30, 40, 0.1f, 3);
    q.tolerance = 0.1;
    ptm::detail::SearchStats s;
    ptm::detail::searchFast(src, q, {}, s);
    EXPECT_GT(double(s.rejectedAtLevel[0]) / double(s.candidates), 0.5);
    EXPECT_LT(double(s.fullDistances) / double(s.candidates), 0.2);
}

TEST(Search, ConstantImageEveryBoundTight) {
    // All candidates have distance exactly 0: a bound that rounds above 0 would wrongly reject.
    ptm::FeatureImage img(40, 40, 3);
    for (float& v : img.data) v = 0.3f;
    const SearchSource src(img, 10, {});
    SearchQuery q = lQuery(img, 10, 3, 0, 0, 0.0f, 1);
    ptm::detail::SearchStats s;
    const auto fast = ptm::detail::searchFast(src, q, {}, s);
    EXPECT_EQ(std::int64_t(fast.accepted.size()), src.candidates());
    expectSame(src, q);
}

TEST(Search, LargeOffsetsDoNotBreakTheBounds) {
    // Values ~1e4 with variations ~1e-2: prefix sums reach ~1e8 and cancel heavily.
    const ptm::FeatureImage img = randomImage(48, 48, 4, 5, 1.0e4f, 0.01f);
    const SearchSource src(img, 12, {});
    for (std::uint32_t k = 0; k < 4; ++k) {
        SearchQuery q = lQuery(img, 12, 3, int(3 + 7 * k), int(2 + 5 * k), 0.0f, k);
        q.tolerance = 0.05;
        expectSame(src, q);
    }
}

TEST(Search, FloorAndExclusionsAreHonoured) {
    const ptm::FeatureImage img = randomImage(50, 50, 9, 6);
    const SearchSource src(img, 12, {});
    SearchQuery q = lQuery(img, 12, 3, 10, 10, 0.0f, 2);
    q.excluded.assign(std::size_t(src.candidates()), 0);
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) q.excluded[std::size_t(10 + dy) * src.candidatesX() + 10 + dx] = 1;
    ptm::detail::SearchStats s;
    const auto r = ptm::detail::searchBrute(src, q, {}, s);
    EXPECT_GT(r.best, 0.0);  // the exact copy at (10, 10) is excluded
    for (auto idx : r.accepted) EXPECT_EQ(q.excluded[std::size_t(idx)], 0);
    expectSame(src, q);
    q.floor = 30.0 * r.best;  // a floor far above the best admits many more
    const auto wide = ptm::detail::searchBrute(src, q, {}, s);
    EXPECT_GT(wide.accepted.size(), r.accepted.size());
    expectSame(src, q);
}

TEST(Search, ThreadCountDoesNotChangeResults) {
    const ptm::FeatureImage img = randomImage(70, 60, 9, 8);
    const SearchSource src(img, 16, {});
    SearchQuery q = lQuery(img, 16, 5, 20, 11, 0.2f, 4);
    q.tolerance = 0.1;
    ptm::detail::SearchStats s1, s3;
    const auto a = ptm::detail::searchFast(src, q, ptm::Exec{1, {}}, s1);
    const auto b = ptm::detail::searchFast(src, q, ptm::Exec{3, {}}, s3);
    EXPECT_EQ(a.accepted, b.accepted);
    EXPECT_EQ(s1.rejectedAtLevel, s3.rejectedAtLevel);
    expectSame(src, q, ptm::Exec{2, {}});
}

TEST(Search, FourSidedQuery) {
    // Tileable outputs give up to four overlap strips.
    const ptm::FeatureImage img = randomImage(60, 60, 9, 9);
    const SearchSource src(img, 16, {});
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

TEST(Search, BlockLargerThanImageIsAnError) {
    EXPECT_THROW(SearchSource(randomImage(8, 8, 1, 1), 9, {}), ptm::Error);
}

}  // namespace
