// SPDX-License-Identifier: Apache-2.0
// The streaming least-squares fitter (see fit.hpp and docs/fitting.md).
#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <type_traits>

#include "fit/accumulate.hpp"
#include "fit/fit_detail.hpp"
#include "fit/near_lights.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"

namespace ptm {
namespace {

using detail::kBlock;
using detail::kValues;

// 8 floats: the accumulators of the hot loop live in registers as these (GCC/Clang vector
// extension; compiles to AVX/SSE/NEON or scalar code as the target allows).
typedef float v8 __attribute__((vector_size(32)));
constexpr int kBandPixels = 16384;  // pixels per band of the streaming accumulators

v8 load8(const float* p) {
    v8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

}  // namespace

struct Fitter::Impl {
    int width = 0, height = 0, n = 0;
    FitParams opt;
    std::vector<Vec3> lights;
    detail::Design design;
    std::vector<float> weights;  // 6 × N: pinv · gain, k-major (weights[k*N + i])
    std::array<std::optional<detail::SampleConverter>, 3> converters;
    Ptm out;  // allocated by the first add/addAll (see allocateOutput)
    bool allocated = false;
    int bandRows = 1;
    int channels = 0;                // fixed by the first image added
    std::vector<std::uint8_t> seen;  // N × height: row y of image i was added
    struct Band {
        std::vector<float> acc;  // (channels·6) planes of bandRows·width floats
        std::int64_t rowsDone = 0;
    };
    std::vector<std::unique_ptr<Band>> bands;
    std::vector<std::array<double, 21>> outer;  // per image: packed AᵢᵀAᵢ (trimmed fits)
    std::atomic<std::int64_t> trimFallbacks{0};
    bool finished = false;
    std::optional<detail::NearGeometry> near;  // lamps at finite distance (FitParams::nearLights)
    std::array<float, 6> meanRowF{};           // design.meanRow as floats

    bool trimmed() const { return opt.trimDark + opt.trimBright > 0; }
    // Colour gains apply to colour photos; they make the weights differ per channel, so such
    // samples go through planar scratch.
    bool colourGains() const { return !opt.colourGains.empty() && channels == 3; }
    void applyColourGains(int i, float* const* planes, int count) const {
        if (!colourGains()) return;
        for (int c = 0; c < 3; ++c) {
            const float g = opt.colourGains[std::size_t(i)][std::size_t(c)];
            for (int p = 0; p < count; ++p) planes[c][p] *= g;
        }
    }

    // The output (36-72 bytes per pixel, zero-filled and page-faulted in) is allocated when the
    // first rows arrive rather than in the constructor, so a caller that decodes the next rows
    // meanwhile (ptmkit fit) overlaps that cost with decoding.
    void allocateOutput() {
        if (allocated) return;
        out = Ptm(width, height, opt.kind);
        allocated = true;
    }

    const detail::SampleConverter& converter(SampleType t) {
        auto& c = converters[std::size_t(t)];
        if (!c) c.emplace(t, opt.linearize);
        return *c;
    }

    void checkChannels(const ImageView& v, int index) {
        if (channels == 0) channels = v.channels;
        if (v.channels != channels)
            throw Error("image " + std::to_string(index) + " has " + std::to_string(v.channels) +
                        " channels, the first image had " + std::to_string(channels));
    }

    void markRows(int index, int y0, int rows) { detail::markRows(seen, height, index, y0, rows); }

    // Writes the coefficients of pixel (x, y) from its per-channel fit f (gray: f[0] only).
    void writePixel(float f[3][6], const float* r, int x, int y) {
        if (channels == 1)
            for (int k = 0; k < 6; ++k) f[1][k] = f[2][k] = f[0][k];
        const std::size_t p = std::size_t(y) * width + x;
        const std::size_t plane = out.pixelCount();
        float* o = out.data().data() + p;
        if (opt.kind == PtmFormat::Rgb) {
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 6; ++k) o[plane * std::size_t(rgbCoeffPlane(c, k))] = f[c][k];
            return;
        }
        float meanRow[6];
        for (int k = 0; k < 6; ++k) meanRow[k] = float(design.meanRow[k]);
        float l[9];
        detail::lrgbPixel(r, meanRow, f, l);
        for (int q = 0; q < 9; ++q) o[plane * std::size_t(q)] = l[q];
    }

    // Untrimmed block of `count` pixels at (x0, y) from its 6 sums per sample value (acc, see
    // accumulate): value (p, c) sits at acc[k·kValues + p·pixelStride + c·channelStride]. The
    // 8-pixel groups are de-interleaved once (not once per photo), solved together (lrgbSolve on
    // vectors) and stored.
    // The strides are template parameters so the de-interleaving gather compiles to fixed
    // offsets (it was 5% of a whole `ptmkit fit` with runtime strides).
    // `r` and `meanRow` are the packed Cholesky factor of the design's Gram matrix and its mean
    // row (the LRGB solve's), the design's own or, with near lights, those of this stretch of row.
    template <int PixelStride, int ChannelStride>
    void solveBlock(const float* acc, int count, bool bgr, int x0, int y, const float* r, const float* meanRow) {
        constexpr int pixelStride = PixelStride, channelStride = ChannelStride;
        const int nc = channels;
        for (int p0 = 0; p0 < count; p0 += 8) {
            const int lanesN = std::min(8, count - p0);
            float g[3][6][8] = {};
            for (int c = 0; c < nc; ++c) {
                const int cc = nc == 3 && bgr ? 2 - c : c;
                for (int k = 0; k < 6; ++k)
                    for (int q = 0; q < lanesN; ++q)
                        g[cc][k][q] = acc[std::size_t(k) * kValues + std::size_t(p0 + q) * pixelStride +
                                          std::size_t(c) * channelStride];
            }
            v8 f[3][6];
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 6; ++k) f[c][k] = load8(g[nc == 1 ? 0 : c][k]);
            const std::size_t lanes = std::size_t(lanesN) * sizeof(float);
            float* o = out.data().data() + std::size_t(y) * width + x0 + p0;
            const std::size_t plane = out.pixelCount();
            if (opt.kind == PtmFormat::Rgb) {
                for (int c = 0; c < 3; ++c)
                    for (int k = 0; k < 6; ++k)
                        std::memcpy(o + plane * std::size_t(rgbCoeffPlane(c, k)), &f[c][k], lanes);
            } else {
                v8 l[9];
                detail::accumulateKernels().lrgbSolve8(r, meanRow, f, l);
                for (int q = 0; q < 9; ++q) std::memcpy(o + plane * std::size_t(q), &l[q], lanes);
            }
        }
    }

    // Trimmed pixel: drop the darkest/brightest samples, weighted least squares (6×6 solve).
    void solveTrimmed(const float* scratch, int count, float scale, int x0, int y) {
        const int nc = channels;
        std::vector<std::uint64_t> keys(static_cast<std::size_t>(n));
        std::iota(keys.begin(), keys.end(), std::uint64_t(0));
        const detail::TrimmedBlock block{scratch,
                                         n,
                                         nc,
                                         opt.gains.data(),
                                         scale,
                                         opt.trimDark,
                                         opt.trimBright,
                                         outer[0].data(),
                                         design.rows[0].data()};
        const detail::AccumulateKernels& kernels = detail::accumulateKernels();
        for (int p = 0; p < count; ++p) {
            double g[36], b[3][6];
            kernels.trimmedNormalEquations(block, p, keys.data(), g, b);
            float rr[21];
            float f[3][6];
            if (!detail::cholesky6(g, rr, 1e-7)) {
                // The kept subset cannot determine a biquadratic: this pixel uses all samples.
                trimFallbacks.fetch_add(1, std::memory_order_relaxed);
                std::memcpy(rr, design.cholesky.data(), sizeof rr);
                for (int c = 0; c < nc; ++c)
                    for (int k = 0; k < 6; ++k) {
                        double s = 0;
                        for (int i = 0; i < n; ++i)
                            s += double(weights[std::size_t(k) * n + i]) *
                                 scratch[(std::size_t(i) * nc + c) * kBlock + p];
                        f[c][k] = float(s * scale);
                    }
            } else {
                for (int c = 0; c < nc; ++c) {
                    // Solve RᵀR f = b: forward then back substitution.
                    double z[6];
                    for (int i = 0; i < 6; ++i) {
                        double s = b[c][i];
                        for (int j = 0; j < i; ++j) s -= double(rr[detail::packedIndex(j, i)]) * z[j];
                        z[i] = s / rr[detail::packedIndex(i, i)];
                    }
                    for (int i = 5; i >= 0; --i) {
                        double s = z[i];
                        for (int j = i + 1; j < 6; ++j) s -= double(rr[detail::packedIndex(i, j)]) * f[c][j];
                        f[c][i] = float(s / rr[detail::packedIndex(i, i)]);
                    }
                }
            }
            writePixel(f, rr, x0 + p, y);
        }
    }

    void addAll(std::span<const ImageView> views, int y0) {
        if (int(views.size()) != n)
            throw Error("addAll got " + std::to_string(views.size()) + " images for " + std::to_string(n) + " lights");
        const int rows = views.empty() ? 0 : views[0].height;
        if (y0 < 0 || y0 + rows > height)
            throw Error("rows " + std::to_string(y0) + ".." + std::to_string(y0 + rows) + " outside the " +
                        std::to_string(height) + "-row image");
        for (int i = 0; i < n; ++i) {
            detail::checkView(views[std::size_t(i)], width, rows, "image " + std::to_string(i));
            checkChannels(views[std::size_t(i)], i);
            if (views[std::size_t(i)].type != views[0].type)
                throw Error("image " + std::to_string(i) + " has another sample type than image 0");
        }
        allocateOutput();
        for (int i = 0; i < n; ++i) markRows(i, y0, rows);
        const auto& conv = converter(views[0].type);
        const int nc = channels;
        if (near) {
            addAllNear(views, y0, rows, conv);
            return;
        }
        if (!trimmed()) {
            addAllUntrimmed(views, y0, rows, conv);
            return;
        }
        const bool raw = !conv.usesLut() && views[0].type != SampleType::F32;
        const float scale = raw ? conv.rawScale() : 1.0f;
        detail::parallelFor(rows, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            std::vector<float> scratch(std::size_t(n) * nc * kBlock);
            for (std::int64_t r = r0; r < r1; ++r)
                for (int x0 = 0; x0 < width; x0 += kBlock) {
                    const int count = std::min(kBlock, width - x0);
                    loadPlanar(views, int(r), x0, count, conv, !raw, scratch.data());
                    solveTrimmed(scratch.data(), count, scale, x0, y0 + int(r));
                }
        });
    }

    // Block of every photo as planar floats: scratch[((i·nc + c)·kBlock + p], zero-padded.
    void loadPlanar(std::span<const ImageView> views, int row, int x0, int count, const detail::SampleConverter& conv,
                    bool scaled, float* scratch) const {
        const int nc = channels;
        for (int i = 0; i < n; ++i) {
            float* dst[3];
            for (int c = 0; c < nc; ++c) dst[c] = scratch + (std::size_t(i) * nc + c) * kBlock;
            conv.load(views[std::size_t(i)], row, x0, count, dst, scaled);
            applyColourGains(i, dst, count);
            // Pad the block so the 8-wide loads never read stale values.
            for (int c = 0; c < nc; ++c) std::fill(dst[c] + count, dst[c] + kBlock, 0.0f);
        }
    }

    // Untrimmed: integer or float samples are read in place when no conversion is needed
    // (weights pre-scaled by 1/255 or 1/65535); sRGB linearisation or photos with different
    // channel orders go through planar float scratch first.
    void addAllUntrimmed(std::span<const ImageView> views, int y0, int rows, const detail::SampleConverter& conv) {
        const int nc = channels;
        const SampleType type = views[0].type;
        const bool bgr = views[0].order == ChannelOrder::Bgr;
        bool direct = !opt.linearize && !colourGains();
        for (const auto& v : views) direct = direct && v.order == views[0].order;
        const float scale = direct ? conv.rawScale() : 1.0f;
        std::vector<float> w(std::size_t(6) * n);  // photo-major: w[6i + k]
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 6; ++k) w[std::size_t(6 * i + k)] = weights[std::size_t(k) * n + i] * scale;
        const detail::AccumulateKernels& kernels = detail::accumulateKernels();
        detail::parallelFor(rows, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            std::vector<float> acc(std::size_t(6) * kValues);
            std::vector<float> scratch(direct ? 0 : std::size_t(n) * nc * kBlock);
            std::vector<const std::uint8_t*> src(std::size_t(n), nullptr);
            for (std::int64_t r = r0; r < r1; ++r)
                for (int x0 = 0; x0 < width; x0 += kBlock) {
                    const int count = std::min(kBlock, width - x0);
                    if (!direct) {
                        loadPlanar(views, int(r), x0, count, conv, true, scratch.data());
                        for (int i = 0; i < n; ++i)
                            src[std::size_t(i)] =
                                reinterpret_cast<const std::uint8_t*>(scratch.data() + std::size_t(i) * nc * kBlock);
                        kernels.accumulateFloat(src.data(), n, w.data(), nc * kBlock, acc.data());
                        solveBlock<1, kBlock>(acc.data(), count, false, x0, y0 + int(r), design.cholesky.data(),
                                              meanRowF.data());
                        continue;
                    }
                    const std::ptrdiff_t blockBytes =
                        std::ptrdiff_t(kBlock) * nc * std::ptrdiff_t(views[0].sampleBytes());
                    for (int i = 0; i < n; ++i) {
                        const auto& v = views[std::size_t(i)];
                        src[std::size_t(i)] = static_cast<const std::uint8_t*>(v.data) +
                                              std::ptrdiff_t(r) * v.stride() +
                                              std::ptrdiff_t(x0) * nc * std::ptrdiff_t(v.sampleBytes());
                        // N photos are N streams, more than the hardware prefetcher follows: fetch
                        // the block after next now (prefetches past the data are harmless).
                        for (std::ptrdiff_t b = 0; b < blockBytes; b += 64)
                            __builtin_prefetch(src[std::size_t(i)] + 2 * blockBytes + b);
                    }
                    if (type == SampleType::U8)
                        kernels.accumulateU8(src.data(), n, w.data(), count * nc, acc.data());
                    else if (type == SampleType::U16)
                        kernels.accumulateU16(src.data(), n, w.data(), count * nc, acc.data());
                    else
                        kernels.accumulateFloat(src.data(), n, w.data(), count * nc, acc.data());
                    if (nc == 3)
                        solveBlock<3, 1>(acc.data(), count, bgr, x0, y0 + int(r), design.cholesky.data(),
                                         meanRowF.data());
                    else
                        solveBlock<1, 1>(acc.data(), count, bgr, x0, y0 + int(r), design.cholesky.data(),
                                         meanRowF.data());
                }
        });
    }

    // Near lights: every pixel has its own weights (its own directions and corrections). They are
    // computed exactly on a grid of segment() pixels and are bilinear in between, so a
    // stretch of row needs the kernel's sums under its two end weights, S_a and S_b, and a pixel
    // at fraction t of it gets (1 − t)·S_a + t·S_b: twice the distant-light accumulation, with
    // the same kernel (see NearGeometry::segment for the interpolation error).
    void addAllNear(std::span<const ImageView> views, int y0, int rows, const detail::SampleConverter& conv) {
        const int nc = channels, seg = near->segment();
        const SampleType type = views[0].type;
        const bool bgr = views[0].order == ChannelOrder::Bgr;
        bool direct = !opt.linearize && !colourGains();
        for (const auto& v : views) direct = direct && v.order == views[0].order;
        const float scale = direct ? conv.rawScale() : 1.0f;
        const int segments = (width + seg - 1) / seg;
        const std::size_t sampleBytes = views[0].sampleBytes();
        const detail::AccumulateKernels& kernels = detail::accumulateKernels();
        detail::parallelFor(rows, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            // Per end point e (pixel position e·seg, the last at the right edge): weights, Gram, mean
            // row. Computed exactly on grid rows every max(8, seg/2) pixels (the last at the bottom
            // edge; closer than the columns, since a row costs only these points, not kernel
            // passes), the two around this row kept, and interpolated linearly for the rows between.
            const int rowStep = std::max(8, seg / 2);
            const std::size_t ends = std::size_t(segments + 1);
            struct GridRow {
                int index = -1;
                std::vector<float> w;
                std::vector<double> gram, meanRows;
            };
            GridRow grid[2];
            const auto gridY = [&](int g) { return std::min(double(g) * rowStep, double(height)); };
            const auto computeGridRow = [&](GridRow& row, int g) {
                row.index = g;
                row.w.resize(ends * 6 * n), row.gram.resize(ends * 21), row.meanRows.resize(ends * 6);
                for (std::size_t e = 0; e < ends; ++e)
                    near->weights(std::min(double(e) * seg, double(width)), gridY(g), opt.gains, scale,
                                  row.w.data() + e * 6 * n, row.gram.data() + e * 21, row.meanRows.data() + e * 6);
            };
            std::vector<float> w(ends * 6 * n);
            std::vector<double> gram(ends * 21), meanRows(ends * 6);
            std::vector<float> accA(std::size_t(6) * kValues), accB(std::size_t(6) * kValues),
                acc(std::size_t(6) * kValues);
            std::vector<float> tValue(kValues);  // per sample value: its pixel's place in the stretch
            std::vector<float> scratch(direct ? 0 : std::size_t(n) * nc * seg);
            std::vector<const std::uint8_t*> src(std::size_t(n), nullptr);
            for (std::int64_t r = r0; r < r1; ++r) {
                const int y = y0 + int(r);
                const int g = std::min(y / rowStep, (height - 1) / rowStep);
                if (grid[0].index != g) {
                    if (grid[1].index == g)
                        std::swap(grid[0], grid[1]);
                    else
                        computeGridRow(grid[0], g);
                }
                if (grid[1].index != g + 1) computeGridRow(grid[1], g + 1);
                const double ty = (y + 0.5 - gridY(g)) / (gridY(g + 1) - gridY(g));
                const float tf = float(ty);
                for (std::size_t q = 0; q < w.size(); ++q) w[q] = grid[0].w[q] + tf * (grid[1].w[q] - grid[0].w[q]);
                for (std::size_t q = 0; q < gram.size(); ++q)
                    gram[q] = grid[0].gram[q] + ty * (grid[1].gram[q] - grid[0].gram[q]);
                for (std::size_t q = 0; q < meanRows.size(); ++q)
                    meanRows[q] = grid[0].meanRows[q] + ty * (grid[1].meanRows[q] - grid[0].meanRows[q]);
                for (int s = 0; s < segments; ++s) {
                    const int xa = s * seg, count = std::min(seg, width - xa);
                    const int values = count * nc;
                    const float* wa = w.data() + std::size_t(s) * 6 * n;
                    const float* wb = wa + std::size_t(6) * n;
                    // The sums' layout: value (p, c) at p·pixelStride + c·channelStride.
                    int pixelStride = nc, channelStride = 1;
                    if (direct) {
                        for (int i = 0; i < n; ++i) {
                            const auto& v = views[std::size_t(i)];
                            src[std::size_t(i)] = static_cast<const std::uint8_t*>(v.data) +
                                                  std::ptrdiff_t(r) * v.stride() +
                                                  std::ptrdiff_t(xa) * nc * std::ptrdiff_t(sampleBytes);
                            // As in addAllUntrimmed: the stretch after next of every photo.
                            for (std::size_t b = 0; b < std::size_t(values) * sampleBytes; b += 64)
                                __builtin_prefetch(src[std::size_t(i)] + 2 * std::size_t(values) * sampleBytes + b);
                        }
                        const auto accumulate = type == SampleType::U8    ? kernels.accumulateU8
                                                : type == SampleType::U16 ? kernels.accumulateU16
                                                                          : kernels.accumulateFloat;
                        accumulate(src.data(), n, wa, values, accA.data());
                        accumulate(src.data(), n, wb, values, accB.data());
                    } else {
                        // Planar [0,1] floats, scratch[(i·nc + c)·seg + p], with the lamps' colour gains.
                        for (int i = 0; i < n; ++i) {
                            float* dst[3];
                            for (int c = 0; c < nc; ++c) dst[c] = scratch.data() + (std::size_t(i) * nc + c) * seg;
                            conv.load(views[std::size_t(i)], int(r), xa, count, dst, true);
                            applyColourGains(i, dst, count);
                            for (int c = 0; c < nc; ++c) std::fill(dst[c] + count, dst[c] + seg, 0.0f);
                            src[std::size_t(i)] =
                                reinterpret_cast<const std::uint8_t*>(scratch.data() + std::size_t(i) * nc * seg);
                        }
                        kernels.accumulateFloat(src.data(), n, wa, nc * seg, accA.data());
                        kernels.accumulateFloat(src.data(), n, wb, nc * seg, accB.data());
                        pixelStride = 1, channelStride = seg;
                    }
                    // Interpolated sums in the interleaved layout solveBlock<nc, 1> reads (in place in
                    // accA when the kernel wrote that layout already).
                    const double span = std::min(double(width), double(xa + seg)) - xa;
                    for (int p = 0; p < count; ++p) {
                        const float t = float((p + 0.5) / span);
                        for (int c = 0; c < nc; ++c) tValue[std::size_t(p * nc + c)] = t;
                    }
                    float* sums = accA.data();
                    if (direct) {
                        for (int k = 0; k < 6; ++k) {
                            float* a = accA.data() + std::size_t(k) * kValues;
                            const float* b = accB.data() + std::size_t(k) * kValues;
                            for (int j = 0; j < values; ++j) a[j] += tValue[std::size_t(j)] * (b[j] - a[j]);
                        }
                    } else {
                        sums = acc.data();
                        for (int p = 0; p < count; ++p)
                            for (int c = 0; c < nc; ++c) {
                                const std::size_t from = std::size_t(p) * pixelStride + std::size_t(c) * channelStride;
                                const float t = tValue[std::size_t(p * nc + c)];
                                for (int k = 0; k < 6; ++k) {
                                    const float a = accA[std::size_t(k) * kValues + from],
                                                b = accB[std::size_t(k) * kValues + from];
                                    acc[std::size_t(k) * kValues + std::size_t(p) * nc + c] = a + t * (b - a);
                                }
                            }
                    }
                    // The LRGB solve's metric: the Gram matrix at the stretch's middle.
                    double g[36];
                    const double* ga = gram.data() + std::size_t(s) * 21;
                    for (int i = 0, q = 0; i < 6; ++i)
                        for (int j = i; j < 6; ++j, ++q) g[i * 6 + j] = g[j * 6 + i] = 0.5 * (ga[q] + ga[q + 21]);
                    float rr[21], meanRow[6];
                    if (!detail::cholesky6(g, rr, 1e-14)) std::copy(design.cholesky.begin(), design.cholesky.end(), rr);
                    for (int k = 0; k < 6; ++k)
                        meanRow[k] =
                            float(0.5 * (meanRows[std::size_t(s) * 6 + k] + meanRows[std::size_t(s + 1) * 6 + k]));
                    const bool swap = direct && bgr;
                    if (nc == 3)
                        solveBlock<3, 1>(sums, count, swap, xa, y, rr, meanRow);
                    else
                        solveBlock<1, 1>(sums, count, swap, xa, y, rr, meanRow);
                }
            }
        });
    }

    void add(int index, const ImageView& v, int y0) {
        if (near) throw Error("a fit with near lights needs all samples of a pixel at once: use Fitter::addAll");
        if (trimmed()) throw Error("a trimmed fit needs all samples of a pixel at once: use Fitter::addAll");
        if (index < 0 || index >= n)
            throw Error("image index " + std::to_string(index) + " outside 0.." + std::to_string(n - 1));
        const std::string what = "image " + std::to_string(index);
        if (y0 < 0 || y0 + v.height > height)
            throw Error(what + ": rows " + std::to_string(y0) + ".." + std::to_string(y0 + v.height) + " outside the " +
                        std::to_string(height) + "-row image");
        detail::checkView(v, width, v.height, what);
        checkChannels(v, index);
        allocateOutput();
        markRows(index, y0, v.height);
        const int nc = channels;
        const std::size_t bandPixels = std::size_t(bandRows) * width;
        const int b0 = y0 / bandRows, b1 = (y0 + v.height - 1) / bandRows;
        for (int b = b0; b <= b1 && v.height > 0; ++b) {
            auto& band = bands[std::size_t(b)];
            if (!band) {
                band = std::make_unique<Band>();
                band->acc.assign(bandPixels * 6 * nc, 0.0f);
            }
        }
        const auto& conv = converter(v.type);
        const bool raw = !conv.usesLut() && v.type != SampleType::F32;
        float w[6];
        for (int k = 0; k < 6; ++k) w[k] = weights[std::size_t(k) * n + index] * (raw ? conv.rawScale() : 1.0f);
        detail::parallelFor(v.height, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            std::vector<float> s(std::size_t(nc) * kBlock);
            for (std::int64_t r = r0; r < r1; ++r) {
                const int y = y0 + int(r);
                Band& band = *bands[std::size_t(y / bandRows)];
                const std::size_t rowOff = std::size_t(y % bandRows) * width;
                for (int x0 = 0; x0 < width; x0 += kBlock) {
                    const int count = std::min(kBlock, width - x0);
                    float* dst[3] = {s.data(), s.data() + kBlock, s.data() + 2 * kBlock};
                    conv.load(v, int(r), x0, count, dst, !raw);
                    applyColourGains(index, dst, count);
                    for (int c = 0; c < nc; ++c)
                        for (int k = 0; k < 6; ++k) {
                            float* a = band.acc.data() + std::size_t(c * 6 + k) * bandPixels + rowOff + x0;
                            const float wk = w[k];
                            const float* sc = dst[c];
                            for (int x = 0; x < count; ++x) a[x] += wk * sc[x];
                        }
                }
            }
        });
        for (int b = b0; b <= b1 && v.height > 0; ++b) {
            Band& band = *bands[std::size_t(b)];
            const int bandStart = b * bandRows, bandEnd = std::min(height, bandStart + bandRows);
            band.rowsDone += std::min(bandEnd, y0 + v.height) - std::max(bandStart, y0);
            if (band.rowsDone == std::int64_t(n) * (bandEnd - bandStart)) finishBand(b);
        }
    }

    void finishBand(int b) {
        Band& band = *bands[std::size_t(b)];
        const std::size_t bandPixels = std::size_t(bandRows) * width;
        const int bandStart = b * bandRows, bandEnd = std::min(height, bandStart + bandRows);
        detail::parallelFor(
            bandEnd - bandStart, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
                for (std::int64_t r = r0; r < r1; ++r)
                    for (int x = 0; x < width; ++x) {
                        float f[3][6];
                        for (int c = 0; c < channels; ++c)
                            for (int k = 0; k < 6; ++k)
                                f[c][k] = band.acc[std::size_t(c * 6 + k) * bandPixels + std::size_t(r) * width + x];
                        writePixel(f, design.cholesky.data(), x, bandStart + int(r));
                    }
            });
        bands[std::size_t(b)].reset();  // frees the accumulators
    }
};

Fitter::Fitter(int width, int height, std::span<const Vec3> lights, FitParams options) : impl_(nullptr) {
    detail::checkFitSize(width, height);
    auto impl = std::make_unique<Impl>();
    impl->lights = checkLights(lights);
    impl->n = int(lights.size());
    const int n = impl->n;
    if (options.trimDark < 0 || options.trimBright < 0 || n - options.trimDark - options.trimBright < 6)
        throw Error("trimming " + std::to_string(options.trimDark) + " dark and " + std::to_string(options.trimBright) +
                        " bright samples of " + std::to_string(n) + " leaves fewer than 6",
                    {}, "trim");
    options.gains = detail::checkedGains(std::move(options.gains), n);
    detail::checkColourGains(options.colourGains, n);
    impl->width = width;
    impl->height = height;
    impl->opt = std::move(options);
    if (impl->opt.nearLights) {
        if (impl->trimmed()) throw Error("trimmed fits with near lights are not available", {}, "trim");
        checkNearLights(*impl->opt.nearLights, std::size_t(n), width, height);
        impl->near.emplace(*impl->opt.nearLights, width, height);
        impl->lights = checkLights(nearLightDirections(*impl->opt.nearLights));
    }
    impl->design = detail::makeDesign(impl->lights);
    for (int k = 0; k < 6; ++k) impl->meanRowF[std::size_t(k)] = float(impl->design.meanRow[std::size_t(k)]);
    impl->weights.resize(std::size_t(6) * n);
    for (int k = 0; k < 6; ++k)
        for (int i = 0; i < n; ++i)
            impl->weights[std::size_t(k) * n + i] =
                float(impl->design.pinv[std::size_t(k) * n + i] * impl->opt.gains[std::size_t(i)]);
    for (int i = 0; i < n; ++i) {
        std::array<double, 21> o{};
        const auto& r = impl->design.rows[std::size_t(i)];
        for (int a = 0, q = 0; a < 6; ++a)
            for (int b = a; b < 6; ++b, ++q) o[std::size_t(q)] = r[a] * r[b];
        impl->outer.push_back(o);
    }
    impl->bandRows = std::max(1, std::min(height, kBandPixels / width));
    impl->bands.resize(std::size_t((height + impl->bandRows - 1) / impl->bandRows));
    impl->seen.assign(std::size_t(n) * height, 0);
    impl_ = std::move(impl);
}

Fitter::~Fitter() = default;
Fitter::Fitter(Fitter&&) noexcept = default;
Fitter& Fitter::operator=(Fitter&&) noexcept = default;

int Fitter::bandRows() const noexcept { return impl_->bandRows; }
int Fitter::width() const noexcept { return impl_->width; }
int Fitter::height() const noexcept { return impl_->height; }
int Fitter::lightCount() const noexcept { return impl_->n; }

void Fitter::add(int index, const ImageView& rows, int y0) {
    if (!impl_ || impl_->finished) throw Error("Fitter::add after finish()");
    impl_->add(index, rows, y0);
}

void Fitter::addAll(std::span<const ImageView> views, int y0) {
    if (!impl_ || impl_->finished) throw Error("Fitter::addAll after finish()");
    impl_->addAll(views, y0);
}

Ptm Fitter::finish() {
    if (!impl_ || impl_->finished) throw Error("Fitter::finish called twice");
    auto& im = *impl_;
    for (int i = 0; i < im.n; ++i)
        for (int y = 0; y < im.height; ++y)
            if (!im.seen[std::size_t(i) * im.height + y])
                throw Error("image " + std::to_string(i) + ": row " + std::to_string(y) + " was never added");
    im.finished = true;
    Ptm out = std::move(im.out);
    out.file.format = im.opt.kind == PtmFormat::Lrgb ? FileFormat::Lrgb : FileFormat::Rgb;
    out.attributes["ptm:colorspace"] = im.opt.linearize ? "linear" : "sRGB";
    out.attributes["ptm:fitter"] = std::string("ptmkit ") + (im.opt.kind == PtmFormat::Lrgb ? "LRGB" : "RGB") +
                                   " least squares" +
                                   (im.trimmed() ? ", trimmed " + std::to_string(im.opt.trimDark) + " dark / " +
                                                       std::to_string(im.opt.trimBright) + " bright"
                                                 : std::string());
    out.attributes["ptm:lights"] = std::to_string(im.n);
    if (im.trimmed()) out.attributes["ptm:trim_fallback_pixels"] = std::to_string(im.trimFallbacks.load());
    return out;
}

Ptm fitPtm(std::span<const ImageView> images, std::span<const Vec3> lights, const FitParams& options) {
    if (images.size() != lights.size())
        throw Error(std::to_string(images.size()) + " images for " + std::to_string(lights.size()) + " lights");
    if (images.empty()) throw Error("no images to fit");
    Fitter f(images[0].width, images[0].height, lights, options);
    f.addAll(images, 0);
    return f.finish();
}

}  // namespace ptm
