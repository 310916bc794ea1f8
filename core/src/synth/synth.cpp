// SPDX-License-Identifier: Apache-2.0
// Block quilting of a PTM in function space (see docs/synthesis.md).
#include "ptm/synth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "search/search.hpp"
#include "synth/compose.hpp"
#include "synth/seams.hpp"

namespace ptm {
namespace {

using detail::Canvas;
using detail::Rect;

// Output pixels above this are refused: the feature canvas alone would take gigabytes.
constexpr std::int64_t kMaxOutputPixels = std::int64_t(1) << 26;
constexpr int kMaxVerbatimRadius = 64;

int effectiveOverlap(const SynthesisParams& p) {
    return p.overlap == 0 ? std::max(1, int(std::lround(p.block / 6.0))) : p.overlap;
}

// Block origins along one axis. Plain: a fixed step, the canvas grows past the output and is
// cropped. Tileable: the canvas is the output itself (a torus), and steps are spread evenly so
// the last block overlaps the first by at least the overlap.
std::vector<int> blockOrigins(int size, int block, int step, bool tile) {
    std::vector<int> origins;
    if (tile) {
        const int n = (size + step - 1) / step;
        for (int i = 0; i < n; ++i) origins.push_back(int(std::int64_t(i) * size / n));
    } else {
        const int n = size <= block ? 1 : 1 + (size - block + step - 1) / step;
        for (int i = 0; i < n; ++i) origins.push_back(i * step);
    }
    return origins;
}

// Per-block random stream from (seed, block index): splitmix64.
std::uint64_t blockRandom(std::uint64_t seed, std::uint64_t blockIndex) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (blockIndex + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// Uniform index in [0, n) from 64 random bits (multiply-shift).
std::size_t pickIndex(std::uint64_t random, std::size_t n) {
    return std::size_t((static_cast<unsigned __int128>(random) * n) >> 64);
}

int wrapIndex(int v, int n) { return ((v % n) + n) % n; }

// The example's features extended periodically by block-1 pixels (candidates that wrap).
FeatureImage extendPeriodically(const FeatureImage& f, int block) {
    FeatureImage e(f.width + block - 1, f.height + block - 1, f.channels);
    for (int c = 0; c < f.channels; ++c)
        for (int y = 0; y < e.height; ++y)
            for (int x = 0; x < e.width; ++x)
                e.plane(c)[std::size_t(y) * e.width + x] =
                    f.plane(c)[std::size_t(y % f.height) * f.width + x % f.width];
    return e;
}

// Σ over channels of the per-pixel variance of the features; throws on non-finite values.
double featureVariance(const FeatureImage& f) {
    const std::size_t n = std::size_t(f.width) * f.height;
    double total = 0;
    for (int c = 0; c < f.channels; ++c) {
        const float* p = f.plane(c);
        double s = 0, s2 = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!std::isfinite(p[i]))
                throw Error("the example has a non-finite coefficient at pixel (" + std::to_string(i % f.width) + ", " +
                                std::to_string(i / f.width) + ")",
                            {}, "example");
            s += p[i];
            s2 += double(p[i]) * p[i];
        }
        total += std::max(0.0, s2 / double(n) - (s / double(n)) * (s / double(n)));
    }
    return total;
}

// Per block origin along one axis, the origins whose block spans meet its own: on a line, or on
// a circle of `size` (tileable outputs wrap).
std::vector<std::vector<int>> overlappingOrigins(const std::vector<int>& origins, int block, int size, bool wraps) {
    std::vector<std::vector<int>> meets(origins.size());
    for (std::size_t a = 0; a < origins.size(); ++a)
        for (std::size_t b = 0; b < origins.size(); ++b) {
            const int d = origins[b] - origins[a];
            const int ahead = wraps ? wrapIndex(d, size) : std::abs(d);
            if (ahead < block || (wraps && size - ahead < block)) meets[a].push_back(int(b));
        }
    return meets;
}

// The placement schedule: a block joins the wave after the latest wave of the earlier blocks (in
// raster order) it overlaps. Blocks of one wave do not overlap each other, and everything a block
// reads (the canvas over its overlap, the placements of its neighbours, which overlap it) comes
// from earlier waves: placed at once, each sees exactly what raster order shows it, and every
// canvas pixel still receives its blocks in raster order. So the output is the same bytes.
std::vector<std::vector<std::int32_t>> placementWaves(const std::vector<std::vector<int>>& alongX,
                                                      const std::vector<std::vector<int>>& alongY) {
    const std::size_t nx = alongX.size(), total = nx * alongY.size();
    std::vector<int> waveOf(total, 0);
    std::vector<std::vector<std::int32_t>> waves;
    for (std::size_t b = 0; b < total; ++b) {
        const std::size_t i = b % nx, j = b / nx;
        int wave = 0;
        for (const int jj : alongY[j])
            for (const int ii : alongX[i]) {
                const std::size_t earlier = std::size_t(jj) * nx + std::size_t(ii);
                if (earlier < b) wave = std::max(wave, waveOf[earlier] + 1);
            }
        waveOf[b] = wave;
        if (std::size_t(wave) >= waves.size()) waves.resize(std::size_t(wave) + 1);
        waves[std::size_t(wave)].push_back(std::int32_t(b));
    }
    return waves;
}

// Everything one synthesis run works on.
struct Quilter {
    const SynthesisParams& params;
    int block, overlap, exampleW, exampleH;
    FeatureImage features;        // the example's, unextended
    detail::SearchSource source;  // extended when the example wraps
    Canvas canvas;                // features placed so far
    std::vector<int> xs, ys;
    double floorPerPixel = 0;  // errorFloor · σ²

    Quilter(const SynthesisParams& p, FeatureImage f, int b, int o, std::vector<int> xo, std::vector<int> yo, int cw,
            int ch)
        : params(p),
          block(b),
          overlap(o),
          exampleW(f.width),
          exampleH(f.height),
          source(p.wrapExample ? extendPeriodically(f, b) : f, b, p.exec),
          canvas(cw, ch, f.channels),
          xs(std::move(xo)),
          ys(std::move(yo)) {
        floorPerPixel = p.preventVerbatim ? p.errorFloor * featureVariance(f) : 0.0;
        features = std::move(f);
    }

    int nx() const { return int(xs.size()); }
    int ny() const { return int(ys.size()); }

    BlockPlacement geometry(int i, int j) const {
        BlockPlacement p;
        p.outX = xs[std::size_t(i)];
        p.outY = ys[std::size_t(j)];
        if (i > 0) p.overlapLeft = xs[std::size_t(i - 1)] + block - p.outX;
        if (j > 0) p.overlapTop = ys[std::size_t(j - 1)] + block - p.outY;
        if (params.tileable && i == nx() - 1) p.overlapRight = p.outX + block - canvas.width;
        if (params.tileable && j == ny() - 1) p.overlapBottom = p.outY + block - canvas.height;
        return p;
    }

    detail::SearchQuery query(const BlockPlacement& p) const {
        detail::SearchQuery q;
        q.rects = detail::overlapRects(p, block);
        std::int64_t pixels = 0;
        for (const Rect& r : q.rects) {
            std::vector<float> t(std::size_t(r.area()) * canvas.channels);
            for (int c = 0; c < canvas.channels; ++c)
                for (int y = 0; y < r.h; ++y)
                    for (int x = 0; x < r.w; ++x)
                        t[std::size_t(c) * r.area() + std::size_t(y) * r.w + x] =
                            canvas.at(c, p.outX + r.x + x, p.outY + r.y + y);
            q.target.push_back(std::move(t));
            pixels += r.area();
        }
        q.tolerance = params.tolerance;
        q.floor = floorPerPixel * double(pixels);
        return q;
    }

    // Verbatim rule: exclude the candidates continuing an already placed neighbour's source offset
    // (placed = earlier in raster order; `placed` holds every block, valid below index i + j·nx).
    void excludeContinuations(detail::SearchQuery& q, int i, int j, const std::vector<BlockPlacement>& placed) const {
        if (!params.preventVerbatim) return;
        const int cxn = source.candidatesX(), cyn = source.candidatesY(), r = params.verbatimRadius;
        q.excluded.assign(std::size_t(source.candidates()), 0);
        bool any = false;
        for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
                int ni = i + di, nj = j + dj;
                // Unwrapped position of the neighbour relative to this block (tileable outputs wrap).
                int shiftX = 0, shiftY = 0;
                if (params.tileable) {
                    if (ni < 0) ni += nx(), shiftX = -canvas.width;
                    if (ni >= nx()) ni -= nx(), shiftX = canvas.width;
                    if (nj < 0) nj += ny(), shiftY = -canvas.height;
                    if (nj >= ny()) nj -= ny(), shiftY = canvas.height;
                }
                if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= nx() || nj >= ny()) continue;
                const std::size_t n = std::size_t(nj) * nx() + ni;
                if (n >= std::size_t(j) * nx() + i) continue;  // not placed yet
                const BlockPlacement& nb = placed[n];
                const int cx0 = nb.srcX + (xs[std::size_t(i)] - (nb.outX + shiftX));
                const int cy0 = nb.srcY + (ys[std::size_t(j)] - (nb.outY + shiftY));
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        int cx = cx0 + dx, cy = cy0 + dy;
                        if (params.wrapExample) cx = wrapIndex(cx, exampleW), cy = wrapIndex(cy, exampleH);
                        if (cx < 0 || cy < 0 || cx >= cxn || cy >= cyn) continue;
                        q.excluded[std::size_t(cy) * cxn + cx] = 1;
                        any = true;
                    }
            }
        // An example so small that everything is excluded: fall back to no exclusion.
        if (!any || std::find(q.excluded.begin(), q.excluded.end(), std::uint8_t(0)) == q.excluded.end())
            q.excluded.clear();
    }

    // Per-pixel cost (squared feature difference) of a candidate over the placement's overlaps.
    std::vector<double> seamCost(const BlockPlacement& p, const std::vector<Rect>& rects) const {
        std::vector<double> cost(std::size_t(block) * block, 0.0);
        const FeatureImage& img = source.image();
        for (const Rect& r : rects)
            for (int c = 0; c < img.channels; ++c)
                for (int y = r.y; y < r.y + r.h; ++y)
                    for (int x = r.x; x < r.x + r.w; ++x) {
                        const double d = double(img.plane(c)[std::size_t(p.srcY + y) * img.width + p.srcX + x]) -
                                         double(canvas.at(c, p.outX + x, p.outY + y));
                        cost[std::size_t(y) * block + x] += d * d;
                    }
        return cost;
    }

    // Places block (i, j) given every earlier block that overlaps it (see quilt()); `accepted` gets
    // the size of the set picked from, 0 for the first block (nothing to match).
    BlockPlacement place(int i, int j, const std::vector<BlockPlacement>& placed, int threads,
                         detail::SearchStats& stats, std::size_t& accepted) const {
        BlockPlacement p = geometry(i, j);
        detail::SearchQuery q = query(p);
        excludeContinuations(q, i, j, placed);
        const Exec inner{threads, {}};
        const detail::SearchResult found = params.search == SearchMode::Fast
                                               ? detail::searchFast(source, q, inner, stats)
                                               : detail::searchBrute(source, q, inner, stats);
        accepted = q.rects.empty() ? 0 : found.accepted.size();
        if (found.accepted.empty()) throw Error("internal: the search accepted no candidate", {}, "search");
        const std::uint64_t blockIndex = std::uint64_t(j) * std::uint64_t(nx()) + std::uint64_t(i);
        const std::int32_t pick =
            found.accepted[pickIndex(blockRandom(params.seed, blockIndex), found.accepted.size())];
        p.srcX = pick % source.candidatesX();
        p.srcY = pick / source.candidatesX();
        if (params.seam == SeamMode::Cut && !q.rects.empty())
            p.boundary = detail::minimumErrorBoundary(p, block, seamCost(p, q.rects));
        return p;
    }
};

}  // namespace

void validateSynthesisParams(int exampleW, int exampleH, int width, int height, const SynthesisParams& p) {
    auto fail = [](const std::string& field, const std::string& what) { throw Error(what, {}, field); };
    if (exampleW <= 0 || exampleH <= 0) fail("example", "the example PTM is empty");
    if (p.block < 2) fail("block", "block size must be at least 2, got " + std::to_string(p.block));
    if (p.block > exampleW || p.block > exampleH)
        fail("block", "block size " + std::to_string(p.block) + " is larger than the " + std::to_string(exampleW) +
                          "x" + std::to_string(exampleH) + " example");
    if (p.block > 4096) fail("block", "block size " + std::to_string(p.block) + " is above the limit of 4096");
    if (p.overlap < 0 || p.overlap >= p.block)
        fail("overlap", "overlap must be in 1.." + std::to_string(p.block - 1) + " (or 0 = block/6), got " +
                            std::to_string(p.overlap));
    if (width < p.block || height < p.block)
        fail("size", "output " + std::to_string(width) + "x" + std::to_string(height) + " is smaller than one block (" +
                         std::to_string(p.block) + ")");
    if (width > Ptm::kMaxDimension || height > Ptm::kMaxDimension || std::int64_t(width) * height > kMaxOutputPixels)
        fail("size", "output " + std::to_string(width) + "x" + std::to_string(height) + " exceeds the limit of " +
                         std::to_string(kMaxOutputPixels) + " pixels");
    if (p.tileable) {
        // The last block of a tileable row overlaps its left neighbour and, across the wrap, the
        // first block: both overlaps must fit in the block (small outputs with a large overlap).
        const int step = p.block - effectiveOverlap(p);
        for (const int size : {width, height}) {
            const std::vector<int> o = blockOrigins(size, p.block, step, true);
            const int last = o.back();
            if (o.size() > 1 && (o[o.size() - 2] + p.block - last) + (last + p.block - size) > p.block)
                fail("overlap", "overlap " + std::to_string(effectiveOverlap(p)) + " is too large for a tileable " +
                                    std::to_string(width) + "x" + std::to_string(height) + " output with block " +
                                    std::to_string(p.block) +
                                    ": the last block's overlaps with its neighbours exceed the block");
        }
    }
    if (!std::isfinite(p.tolerance) || p.tolerance < 0)
        fail("tolerance", "tolerance must be a finite number >= 0, got " + std::to_string(p.tolerance));
    if (p.feather < 0 || p.feather > p.block)
        fail("feather", "feather must be in 0.." + std::to_string(p.block) + ", got " + std::to_string(p.feather));
    if (p.verbatimRadius < 0 || p.verbatimRadius > kMaxVerbatimRadius)
        fail("verbatimRadius", "verbatim radius must be in 0.." + std::to_string(kMaxVerbatimRadius) + ", got " +
                                   std::to_string(p.verbatimRadius));
    if (!std::isfinite(p.errorFloor) || p.errorFloor < 0)
        fail("errorFloor", "error floor must be a finite number >= 0, got " + std::to_string(p.errorFloor));
    if (!std::isfinite(p.features.colourWeight) || p.features.colourWeight < 0)
        fail("colourWeight",
             "colour weight must be a finite number >= 0, got " + std::to_string(p.features.colourWeight));
}

namespace {

// A quilted recipe and what the search did.
struct Quilt {
    SynthesisMap map;
    SynthesisStats stats;
};

// Quilts `features` (one pixel = one vector; any channel count) into a width x height recipe;
// the output itself is composed by the caller from the example's own planes.
Quilt quilt(FeatureImage features, int width, int height, const SynthesisParams& params) {
    const auto start = std::chrono::steady_clock::now();
    const int exampleW = features.width, exampleH = features.height;
    validateSynthesisParams(exampleW, exampleH, width, height, params);
    const int block = params.block, overlap = effectiveOverlap(params), step = block - overlap;

    std::vector<int> xs = blockOrigins(width, block, step, params.tileable);
    std::vector<int> ys = blockOrigins(height, block, step, params.tileable);
    const int canvasW = params.tileable ? width : xs.back() + block;
    const int canvasH = params.tileable ? height : ys.back() + block;
    Quilter q(params, std::move(features), block, overlap, xs, ys, canvasW, canvasH);

    Quilt out;
    SynthesisMap& map = out.map;
    map.width = width;
    map.height = height;
    map.exampleWidth = exampleW;
    map.exampleHeight = exampleH;
    map.block = block;
    map.canvasWidth = canvasW;
    map.canvasHeight = canvasH;
    map.wrapsOutput = params.tileable;
    map.seam = params.seam;
    map.feather = params.feather;

    // With several threads, blocks are placed wave by wave (placementWaves), those of one wave at
    // once. One thread places them in raster order, one block per wave: the reference the waves match.
    const std::size_t total = xs.size() * ys.size();
    const std::size_t threads = std::size_t(resolveThreads(params.exec.threads));
    std::vector<std::vector<std::int32_t>> waves;
    if (threads > 1)
        waves = placementWaves(overlappingOrigins(xs, block, canvasW, params.tileable),
                               overlappingOrigins(ys, block, canvasH, params.tileable));
    else
        for (std::size_t b = 0; b < total; ++b) waves.push_back({std::int32_t(b)});
    std::vector<BlockPlacement> placed(total);
    std::vector<detail::SearchStats> blockStats(total);
    std::vector<std::size_t> accepted(total, 0);
    const detail::PlanarSource featureSource = detail::PlanarSource::of(q.features);
    const auto placeBlock = [&](std::size_t b, int searchThreads) {
        const int i = int(b % xs.size()), j = int(b / xs.size());
        BlockPlacement p = q.place(i, j, placed, searchThreads, blockStats[b], accepted[b]);
        detail::composeBlock(p, block, detail::blockWeights(p, block, params.seam, params.feather), featureSource,
                             q.canvas, nullptr);
        placed[b] = std::move(p);
    };
    std::size_t done = 0;
    for (const std::vector<std::int32_t>& wave : waves) {
        // Whole rounds of one block per thread; the few left over one after the other, each
        // searched with every thread (rather than one thread working while the others wait).
        const std::size_t rounds = wave.size() / threads * threads;
        detail::parallelFor(std::int64_t(rounds), 1, Exec{params.exec.threads, {}},
                            [&](std::int64_t k0, std::int64_t k1) {
                                for (std::int64_t k = k0; k < k1; ++k) placeBlock(std::size_t(wave[std::size_t(k)]), 1);
                            });
        for (std::size_t k = rounds; k < wave.size(); ++k) placeBlock(std::size_t(wave[k]), params.exec.threads);
        // Progress per block, as raster order reports it; a cancel stops after the wave.
        bool cancelled = false;
        for (std::size_t k = 0; k < wave.size(); ++k)
            if (params.exec.progress && !params.exec.progress(double(++done) / double(total))) cancelled = true;
        if (cancelled) throw Cancelled();
    }
    map.blocks = std::move(placed);

    // Counts summed in raster order (integers: any order gives the same).
    detail::SearchStats searched;
    double acceptedTotal = 0;
    int matchedBlocks = 0;  // blocks with an overlap to match (all but the first)
    for (std::size_t b = 0; b < total; ++b) {
        const detail::SearchStats& st = blockStats[b];
        searched.candidates += st.candidates;
        searched.fullDistances += st.fullDistances;
        searched.rejectedByPartialDistance += st.rejectedByPartialDistance;
        searched.rejectedBySpectralBound += st.rejectedBySpectralBound;
        for (std::size_t k = 0; k < searched.rejectedAtLevel.size(); ++k)
            searched.rejectedAtLevel[k] += st.rejectedAtLevel[k];
        if (accepted[b] > 0) acceptedTotal += double(accepted[b]), ++matchedBlocks;
    }

    SynthesisStats& s = out.stats;
    s.blocks = int(total);
    s.candidates = searched.candidates;
    if (params.search == SearchMode::Fast) {
        for (std::int64_t r : searched.rejectedAtLevel) s.rejectedAtLevel.push_back(double(r) / double(s.candidates));
        s.rejectedBySpectralBound = double(searched.rejectedBySpectralBound) / double(s.candidates);
    }
    s.rejectedByPartialDistance = double(searched.rejectedByPartialDistance) / double(s.candidates);
    s.fullDistanceFraction = double(searched.fullDistances) / double(s.candidates);
    s.meanAccepted = matchedBlocks ? acceptedTotal / double(matchedBlocks) : 0.0;
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace

SynthesisResult synthesize(const Ptm& example, int width, int height, const SynthesisParams& params) {
    const auto start = std::chrono::steady_clock::now();
    validateSynthesisParams(example.width(), example.height(), width, height, params);
    Quilt qu = quilt(toFeatures(example, params.features, Exec{params.exec.threads, {}}), width, height, params);
    SynthesisResult result;
    result.ptm = detail::composeMap(qu.map, example, Exec{params.exec.threads, {}}, &qu.map);
    result.map = std::move(qu.map);
    result.stats = std::move(qu.stats);
    result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

RtiSynthesisResult synthesize(const Rti& example, int width, int height, const SynthesisParams& params) {
    const auto start = std::chrono::steady_clock::now();
    if (example.bands < 1 || example.terms < 1 || example.width < 1 || example.height < 1 ||
        example.coeffs.size() != example.pixelCount() * std::size_t(example.bands) * std::size_t(example.terms))
        throw Error("the example HSH image is empty or inconsistent", {}, "example");
    validateSynthesisParams(example.width, example.height, width, height, params);
    // The HSH basis is orthonormal over the hemisphere: the coefficient planes themselves are the
    // features (bands x terms channels), their distance the L2 distance of the functions.
    FeatureImage features(example.width, example.height, example.bands * example.terms);
    std::copy(example.coeffs.begin(), example.coeffs.end(), features.data.begin());
    Quilt qu = quilt(std::move(features), width, height, params);
    RtiSynthesisResult result;
    Rti& out = result.rti;
    out.width = width, out.height = height, out.bands = example.bands, out.terms = example.terms;
    // Cut seams copy example values and blends stay within each term's range: the example's byte
    // grid holds the output too.
    out.scale = example.scale, out.bias = example.bias;
    out.coeffs.resize(std::size_t(width) * height * std::size_t(out.bands) * std::size_t(out.terms));
    detail::PlanarSource src{example.width, example.height, {}};
    std::vector<float*> planes;
    for (int c = 0; c < out.bands * out.terms; ++c) {
        src.planes.push_back(example.coeffs.data() + std::size_t(c) * example.pixelCount());
        planes.push_back(out.coeffs.data() + std::size_t(c) * out.pixelCount());
    }
    detail::composePlanes(qu.map, src, planes, Exec{params.exec.threads, {}}, &qu.map);
    result.map = std::move(qu.map);
    result.stats = std::move(qu.stats);
    result.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace ptm
