// SPDX-License-Identifier: Apache-2.0
#include "search/search.hpp"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "search/search_kernels.hpp"

namespace ptm::detail {
namespace {

// Candidate rows per parallel chunk: fixed, so per-chunk results never depend on the thread count.
constexpr std::int64_t kRowGrain = 8;
// A bound level is swept over a candidate row while at least 1/kDenseFraction of the row is
// still alive (a dense sweep costs about 1/8 of a per-candidate bound per row position).
constexpr std::size_t kDenseFraction = 8;
// Relative slack for comparing a bound with a threshold: covers the rounding of the bound's
// squares and divisions and of the double-accumulated full distance (both ~1e-13 relative).
constexpr double kBoundSlack = 1e-9;

bool rejects(double bound, double threshold) { return bound * (1.0 - kBoundSlack) > threshold; }

// One box of a bound level: its place in the block and the target's per-channel sums.
struct Box {
    int x, y, w, h;
    double invArea;
    std::vector<double> targetSum;
};

// Splits each rectangle into up to 2^level boxes along its long side.
std::vector<Box> makeBoxes(const SearchQuery& q, int channels, int level) {
    std::vector<Box> boxes;
    for (std::size_t r = 0; r < q.rects.size(); ++r) {
        const Rect& rc = q.rects[r];
        if (rc.area() == 0) continue;
        const bool alongX = rc.w >= rc.h;
        const int length = alongX ? rc.w : rc.h;
        const int parts = std::min(1 << level, length);
        for (int p = 0; p < parts; ++p) {
            const int a = p * length / parts, b = (p + 1) * length / parts;
            Box box{alongX ? rc.x + a : rc.x,
                    alongX ? rc.y : rc.y + a,
                    alongX ? b - a : rc.w,
                    alongX ? rc.h : b - a,
                    0.0,
                    std::vector<double>(std::size_t(channels), 0.0)};
            box.invArea = 1.0 / double(box.w * box.h);
            const int lx = box.x - rc.x, ly = box.y - rc.y;
            for (int c = 0; c < channels; ++c) {
                const float* t = q.target[r].data() + std::size_t(c) * rc.area();
                double s = 0;
                for (int y = 0; y < box.h; ++y)
                    for (int x = 0; x < box.w; ++x) s += t[(ly + y) * rc.w + lx + x];
                box.targetSum[std::size_t(c)] = s;
            }
            boxes.push_back(std::move(box));
        }
    }
    return boxes;
}

// One level's bounds of a whole candidate row at once (vectorised over the row's candidates).
void rowBounds(const SearchSource& src, const std::vector<Box>& boxes, int cy, double* out) {
    const int n = src.candidatesX();
    std::fill(out, out + n, 0.0);
    const std::int64_t s = src.stride();
    for (const Box& b : boxes)
        for (int c = 0; c < src.image().channels; ++c) {
            const double* p = src.prefix(c);
            const double* p00 = p + (cy + b.y) * s + b.x;
            const double* p01 = p00 + b.w;
            const double* p10 = p + (cy + b.y + b.h) * s + b.x;
            const double* p11 = p10 + b.w;
            const double t = b.targetSum[std::size_t(c)], g = src.guard(c), inv = b.invArea;
            for (int x = 0; x < n; ++x) {
                const double diff = std::abs(p11[x] - p01[x] - p10[x] + p00[x] - t);
                const double safe = std::max(0.0, diff - g);
                out[x] += safe * safe * inv;
            }
        }
}

bool isExcluded(const SearchQuery& q, std::int64_t index) {
    return !q.excluded.empty() && q.excluded[std::size_t(index)];
}

struct Chunk {
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::pair<std::int32_t, double>> survivors;
    SearchStats stats;
};

// The final set from per-chunk survivors: every survivor within the threshold of the overall best.
SearchResult merge(const SearchQuery& q, std::vector<Chunk>& chunks, double best, SearchStats& stats) {
    for (const Chunk& c : chunks) best = std::min(best, c.best);
    if (!std::isfinite(best)) throw Error("internal: no candidate left to choose from", {}, "search");
    SearchResult result;
    result.best = best;
    const double threshold = q.threshold(best);
    for (const Chunk& c : chunks) {
        for (const auto& [index, d] : c.survivors)
            if (d <= threshold) result.accepted.push_back(index);
        for (int k = 0; k < kBoundLevels; ++k)
            stats.rejectedAtLevel[std::size_t(k)] += c.stats.rejectedAtLevel[std::size_t(k)];
        stats.rejectedBySpectralBound += c.stats.rejectedBySpectralBound;
        stats.fullDistances += c.stats.fullDistances;
        stats.rejectedByPartialDistance += c.stats.rejectedByPartialDistance;
    }
    return result;
}

// The kSeedCandidates smallest (bound, index) pairs of the candidates not excluded, in order:
// each chunk keeps its own in a sorted array, then the chunks' are merged. (bound, index) is a
// total order, so the result is the same for any thread count.
std::vector<std::pair<double, std::int32_t>> smallestBounds(const SearchQuery& q, const double* bound, std::int64_t n,
                                                            const Exec& exec) {
    using Entry = std::pair<double, std::int32_t>;
    const auto keep = [](std::vector<Entry>& list, const Entry& e) {
        if (list.size() == kSeedCandidates && !(e < list.back())) return;
        list.insert(std::upper_bound(list.begin(), list.end(), e), e);
        if (list.size() > kSeedCandidates) list.pop_back();
    };
    constexpr std::int64_t kGrain = 1 << 12;  // ~13 chunks for a 256² example: both threads get a share
    std::vector<std::vector<Entry>> chunks(std::size_t(chunkCount(n, kGrain)));
    const std::uint8_t* excluded = q.excluded.empty() ? nullptr : q.excluded.data();
    parallelFor(n, kGrain, Exec{exec.threads, {}}, [&](std::int64_t i0, std::int64_t i1) {
        std::vector<Entry>& list = chunks[std::size_t(i0 / kGrain)];
        list.reserve(kSeedCandidates + 1);
        // Pass 1 (vectorised): the smallest bound of each residue class of the index mod
        // kSeedCandidates. At least kSeedCandidates bounds are <= the largest of those minima,
        // so no bound above it can be among the smallest. (A running cutoff in raster order let
        // ~8% of the tablet's bounds into the list: they fall along y.)
        constexpr double kInf = std::numeric_limits<double>::infinity();
        double lowest[kSeedCandidates];
        std::fill(std::begin(lowest), std::end(lowest), kInf);
        searchKernels().residueMinima(bound + i0, excluded ? excluded + i0 : nullptr, i1 - i0, lowest);
        const double cutoff = *std::max_element(std::begin(lowest), std::end(lowest));  // inf: offer all
        // Pass 2: only the few bounds up to it are offered.
        thread_local std::vector<int> offered;
        offered.resize(std::size_t(i1 - i0));
        const int count = searchKernels().atMost(bound + i0, excluded ? excluded + i0 : nullptr, int(i1 - i0), cutoff,
                                                 offered.data());
        for (int k = 0; k < count; ++k) {
            const std::int64_t i = i0 + offered[std::size_t(k)];
            keep(list, {bound[std::size_t(i)], std::int32_t(i)});
        }
    });
    std::vector<Entry> smallest;
    for (const auto& list : chunks)
        for (const Entry& e : list) keep(smallest, e);
    return smallest;
}

void checkQuery(const SearchSource& src, const SearchQuery& q) {
    if (q.target.size() != q.rects.size())
        throw Error("internal: query targets do not match its rectangles", {}, "search");
    if (!q.excluded.empty() && std::int64_t(q.excluded.size()) != src.candidates())
        throw Error("internal: exclusion mask has the wrong size", {}, "search");
}

}  // namespace

SearchSource::SearchSource(FeatureImage image, int block, const Exec& exec, BoundKind bounds)
    : image_(std::move(image)), block_(block) {
    if (block < 1 || block > image_.width || block > image_.height)
        throw Error("block " + std::to_string(block) + " does not fit the " + std::to_string(image_.width) + "x" +
                        std::to_string(image_.height) + " search image",
                    {}, "block");
    const std::int64_t w = image_.width, h = image_.height, s = w + 1;
    prefix_.resize(std::size_t(image_.channels) * std::size_t(s * (h + 1)));  // zero: row 0 and column 0 stay so
    guard_.assign(std::size_t(image_.channels), 0.0);
    transposed_ = FeatureImage(image_.height, image_.width, image_.channels);
    parallelFor(image_.channels, 1, Exec{exec.threads, {}}, [&](std::int64_t c0, std::int64_t c1) {
        for (std::int64_t c = c0; c < c1; ++c) {
            const float* in = image_.plane(int(c));
            float* tr = transposed_.plane(int(c));
            for (std::int64_t y = 0; y < h; ++y)
                for (std::int64_t x = 0; x < w; ++x) tr[x * h + y] = in[y * w + x];
            double* p = prefix_.data() + std::size_t(c) * std::size_t(s * (h + 1));
            double absTotal = 0;
            for (std::int64_t y = 0; y < h; ++y) {
                double row = 0;
                for (std::int64_t x = 0; x < w; ++x) {
                    row += in[y * w + x];
                    absTotal += std::abs(in[y * w + x]);
                    p[(y + 1) * s + x + 1] = p[y * s + x + 1] + row;
                }
            }
            // Each prefix entry carries at most (x + y) roundings of magnitude <= eps·Σ|v|; a box
            // combines four entries, the target sum adds <= block² more.
            guard_[std::size_t(c)] = 4.0 * double(w + h + 2 + std::int64_t(block) * block) * DBL_EPSILON * absTotal;
        }
    });
    const bool fits = SpectralIndex::fits(image_.width, image_.height);
    if (bounds == BoundKind::Spectral && !fits)
        throw Error("internal: the search image is too large for the spectral bound", {}, "search");
    if (bounds == BoundKind::Spectral || (bounds == BoundKind::Auto && fits))
        spectral_ = std::make_shared<const SpectralIndex>(image_, block, exec);
}

QueryLayout::QueryLayout(const SearchQuery& q, int channels) {
    for (std::size_t r = 0; r < q.rects.size(); ++r) {
        const Rect& rc = q.rects[r];
        const bool t = rc.w < kLanes && rc.h > rc.w;
        transposed.push_back(t);
        rects.push_back(t ? Rect{rc.y, rc.x, rc.h, rc.w} : rc);
        if (!t) {
            target.push_back(q.target[r]);
            continue;
        }
        std::vector<float> tt(q.target[r].size());
        const std::size_t area = std::size_t(rc.area());
        for (int c = 0; c < channels; ++c)
            for (int y = 0; y < rc.h; ++y)
                for (int x = 0; x < rc.w; ++x)
                    tt[c * area + std::size_t(x) * rc.h + y] = q.target[r][c * area + std::size_t(y) * rc.w + x];
        target.push_back(std::move(tt));
    }
}

double overlapDistance(const SearchSource& source, const QueryLayout& query, int cx, int cy, double limit) {
    const SearchKernels& kernels = searchKernels();
    double total = 0;
    for (std::size_t r = 0; r < query.rects.size(); ++r) {
        const Rect& rc = query.rects[r];
        const bool t = query.transposed[r];
        const FeatureImage& img = t ? source.transposed() : source.image();
        const int ox = t ? cy : cx, oy = t ? cx : cy;
        for (int c = 0; c < img.channels; ++c) {
            const float* tc = query.target[r].data() + std::size_t(c) * rc.area();
            const float* plane = img.plane(c);
            // kLanes independent partial sums (lane = column mod kLanes): a fixed order, so the
            // value is the same bit for bit wherever it is computed, and the compiler can keep
            // the lanes in one SIMD register instead of waiting on one long chain of additions.
            double lane[kLanes] = {};
            kernels.squaredDifferences(plane + std::size_t(oy + rc.y) * img.width + ox + rc.x, std::size_t(img.width),
                                       tc, rc.w, rc.h, lane);
            for (int k = 0; k < kLanes; ++k) total += lane[k];
            // Partial sums of non-negative terms only grow (rounding is monotone), so once past
            // the limit the full distance is too: stop early.
            if (total > limit) return total;
        }
    }
    return total;
}

SearchResult searchBrute(const SearchSource& src, const SearchQuery& q, const Exec& exec, SearchStats& stats) {
    checkQuery(src, q);
    const int nx = src.candidatesX(), ny = src.candidatesY();
    const QueryLayout layout(q, src.image().channels);
    std::vector<Chunk> chunks(std::size_t(chunkCount(ny, kRowGrain)));
    parallelFor(ny, kRowGrain, Exec{exec.threads, {}}, [&](std::int64_t y0, std::int64_t y1) {
        Chunk& ch = chunks[std::size_t(y0 / kRowGrain)];
        std::vector<std::pair<std::int32_t, double>> all;
        for (std::int64_t cy = y0; cy < y1; ++cy)
            for (int cx = 0; cx < nx; ++cx) {
                const std::int64_t index = cy * nx + cx;
                if (isExcluded(q, index)) continue;
                const double d = overlapDistance(src, layout, cx, int(cy));
                ch.best = std::min(ch.best, d);
                all.emplace_back(std::int32_t(index), d);
            }
        ch.stats.fullDistances = std::int64_t(all.size());
        ch.survivors = std::move(all);
    });
    stats.candidates += src.candidates();
    return merge(q, chunks, std::numeric_limits<double>::infinity(), stats);
}

SearchResult searchFast(const SearchSource& src, const SearchQuery& q, const Exec& exec, SearchStats& stats) {
    checkQuery(src, q);
    const int nx = src.candidatesX(), ny = src.candidatesY();
    const int channels = src.image().channels;
    const QueryLayout layout(q, channels);
    const SpectralIndex* spectral = src.spectral();
    // Box levels only without the spectral bound: after it they would reject next to nothing.
    std::vector<std::vector<Box>> levels;
    if (!spectral)
        for (int k = 0; k < kBoundLevels; ++k) levels.push_back(makeBoxes(q, channels, k));

    // Pass 1: the first bound of every candidate (spectral: raw values, ordered like the bounds
    // and compared with a raw limit, see SpectralIndex). The buffer is reused across this
    // thread's queries; the workers below reach it through the pointer (a thread_local is per thread).
    thread_local std::vector<double> bound0Storage;
    bound0Storage.resize(std::size_t(src.candidates()));
    double* const bound0 = bound0Storage.data();
    SpectralQuery spectralQuery;
    if (spectral) {
        if (q.rects.empty())
            std::fill(bound0, bound0 + src.candidates(), 0.0);
        else
            spectralQuery = spectral->rawBounds(q.rects, q.target, Exec{exec.threads, {}}, bound0);
    } else {
        parallelFor(ny, kRowGrain, Exec{exec.threads, {}}, [&](std::int64_t y0, std::int64_t y1) {
            for (std::int64_t cy = y0; cy < y1; ++cy) rowBounds(src, levels[0], int(cy), bound0 + cy * nx);
        });
    }

    // Seed the threshold every chunk starts from with the best full distance among the
    // candidates of smallest first bound: the true best is usually among them, so the cascade
    // runs with a nearly final threshold from its first candidate on.
    const std::vector<std::pair<double, std::int32_t>> smallest = smallestBounds(q, bound0, src.candidates(), exec);
    if (smallest.empty()) throw Error("internal: every candidate is excluded", {}, "search");
    const std::size_t seeds = smallest.size();
    std::vector<double> seedDistances(seeds);
    parallelFor(std::int64_t(seeds), 1, Exec{exec.threads, {}}, [&](std::int64_t k0, std::int64_t k1) {
        for (std::int64_t k = k0; k < k1; ++k)
            seedDistances[std::size_t(k)] = overlapDistance(src, layout, smallest[std::size_t(k)].second % nx,
                                                            smallest[std::size_t(k)].second / nx);
    });
    const double seedDistance = *std::min_element(seedDistances.begin(), seedDistances.end());
    const double seedThreshold = q.threshold(seedDistance);

    // Pass 2: the cascade, row by row. Every rejection uses a threshold >= the final one
    // (thresholds only fall as better candidates turn up), so no candidate of the final set is lost.
    std::vector<Chunk> chunks(std::size_t(chunkCount(ny, kRowGrain)));
    parallelFor(ny, kRowGrain, Exec{exec.threads, {}}, [&](std::int64_t y0, std::int64_t y1) {
        Chunk& ch = chunks[std::size_t(y0 / kRowGrain)];
        double threshold = seedThreshold;
        const double shift = spectralQuery.shift;
        double rawLimit = spectral ? spectral->rejectionLimit(threshold, shift) : 0.0;
        // The spectral bound's direct channels, for the candidates its FFT part leaves.
        const bool refine = spectral && spectral->refines() && !q.rects.empty();
        std::vector<int> alive, next;
        // The first pass writes into a buffer of the row's size, allocated once: resizing `alive`
        // back to nx every row zero-filled it, though only ~0.4% of it survives.
        const std::unique_ptr<int[]> passed(new int[std::size_t(nx)]);
        std::vector<double> rowBound(std::size_t(nx), 0.0);
        const SearchKernels& kernels = searchKernels();
        for (std::int64_t cy = y0; cy < y1; ++cy) {
            const std::int64_t rowStart = cy * nx;
            // The hot loop of the cascade: every candidate, ~0.4% survive.
            const std::uint8_t* rowExcluded = q.excluded.empty() ? nullptr : q.excluded.data() + rowStart;
            int considered = 0;  // candidates not excluded
            const int count = kernels.firstPass(bound0 + rowStart, rowExcluded, nx, spectral ? 1.0 : 1.0 - kBoundSlack,
                                                spectral ? rawLimit : threshold, passed.get(), considered);
            alive.assign(passed.get(), passed.get() + count);
            const std::int64_t rejected = considered - std::int64_t(alive.size());
            (spectral ? ch.stats.rejectedBySpectralBound : ch.stats.rejectedAtLevel[0]) += rejected;
            // Each finer level over the candidates still alive: one vectorised sweep of the whole
            // row while enough of it is alive. A sparse row goes straight to the distance: a
            // per-candidate bound of >= 4 boxes x channels costs about as much as the vectorised
            // distance with its early exit (measured: see docs/synthesis.md).
            for (int level = 1; level < int(levels.size()) && !alive.empty(); ++level) {
                if (alive.size() * kDenseFraction < std::size_t(nx)) break;
                rowBounds(src, levels[std::size_t(level)], int(cy), rowBound.data());
                next.clear();
                for (const int cx : alive)
                    if (rejects(rowBound[std::size_t(cx)], threshold))
                        ++ch.stats.rejectedAtLevel[std::size_t(level)];
                    else
                        next.push_back(cx);
                alive.swap(next);
            }
            for (const int cx : alive) {
                if (refine && spectral->refine(spectralQuery, q.rects, bound0[std::size_t(rowStart + cx)], cx,
                                               int(cy)) > rawLimit) {
                    ++ch.stats.rejectedBySpectralBound;
                    continue;
                }
                const double d = overlapDistance(src, layout, cx, int(cy), threshold);
                if (d > threshold) {
                    ++ch.stats.rejectedByPartialDistance;
                    continue;
                }
                ++ch.stats.fullDistances;
                if (d < ch.best) {
                    ch.best = d;
                    threshold = std::min(threshold, q.threshold(d));
                    if (spectral) rawLimit = spectral->rejectionLimit(threshold, shift);
                }
                if (d <= threshold) ch.survivors.emplace_back(std::int32_t(rowStart + cx), d);
            }
        }
    });
    stats.candidates += src.candidates();
    stats.fullDistances += std::int64_t(seeds);
    return merge(q, chunks, seedDistance, stats);
}

}  // namespace ptm::detail
