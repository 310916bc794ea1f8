// SPDX-License-Identifier: Apache-2.0
#include "search/spectral.hpp"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <memory>
#include <mutex>

#include "parallel/parallel.hpp"
#include "search/search.hpp"
#include "search/search_kernels.hpp"

namespace ptm::detail {
namespace {

constexpr int L = kFftLanes;
constexpr double kUnit = DBL_EPSILON / 2;       // unit roundoff u
constexpr double kFloatUnit = FLT_EPSILON / 2;  // of the stored spectra
// FFT tiles per parallel chunk: fixed, so nothing depends on the thread count.
constexpr std::int64_t kTileGrain = 2;  // tiles per chunk: small regions need fine chunks to share

double gamma(int n) { return double(n) * kUnit / (1 - double(n) * kUnit); }

// Eigen-decomposition of a small symmetric matrix a (n x n, row-major) by cyclic Jacobi
// rotations: returns the eigenvalues, and the eigenvectors as the columns of v.
std::vector<double> symmetricEigen(std::vector<double> a, int n, std::vector<double>& v) {
    v.assign(std::size_t(n) * n, 0.0);
    for (int i = 0; i < n; ++i) v[std::size_t(i) * n + i] = 1.0;
    auto at = [n](std::vector<double>& m, int r, int c) -> double& { return m[std::size_t(r) * n + c]; };
    for (int sweep = 0; sweep < 100; ++sweep) {
        double off = 0, diag = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) (i == j ? diag : off) += at(a, i, j) * at(a, i, j);
        if (off <= 1e-30 * diag || off == 0) break;
        for (int p = 0; p < n; ++p)
            for (int q = p + 1; q < n; ++q) {
                const double apq = at(a, p, q);
                if (apq == 0) continue;
                const double theta = (at(a, q, q) - at(a, p, p)) / (2 * apq);
                const double t = (theta >= 0 ? 1 : -1) / (std::abs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < n; ++k) {  // a <- Jᵀ a J, v <- v J
                    const double akp = at(a, k, p), akq = at(a, k, q);
                    at(a, k, p) = c * akp - s * akq;
                    at(a, k, q) = s * akp + c * akq;
                }
                for (int k = 0; k < n; ++k) {
                    const double apk = at(a, p, k), aqk = at(a, q, k);
                    at(a, p, k) = c * apk - s * aqk;
                    at(a, q, k) = s * apk + c * aqk;
                }
                for (int k = 0; k < n; ++k) {
                    const double vkp = at(v, k, p), vkq = at(v, k, q);
                    at(v, k, p) = c * vkp - s * vkq;
                    at(v, k, q) = s * vkp + c * vkq;
                }
            }
    }
    std::vector<double> values(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) values[std::size_t(i)] = at(a, i, i);
    return values;
}

int paddedLength(int n) { return std::max(L, int(std::bit_ceil(unsigned(n)))); }

// |a + ib| as √(a² + b²): a few roundings (within the callers' γ(n + 4) per term) instead of
// hypot's exact result, which cost as much as the rest of the norms. Feature values are O(1),
// far from where the squares could overflow or underflow.
double modulus(double a, double b) { return std::sqrt(a * a + b * b); }

// Tile-local scratch: one complex tile of up to n kFftLanes-wide rows.
// Left uninitialised: every user writes (or zeroes) all of it before reading.
struct Tile {
    std::unique_ptr<double[]> reData, imData;
    double *re, *im;
    explicit Tile(int n)
        : reData(new double[std::size_t(n) * L]),
          imData(new double[std::size_t(n) * L]),
          re(reData.get()),
          im(imData.get()) {}
};

int columnTiles(int w) { return (w + L - 1) / L; }

// First half of a 2-D forward FFT: the columns x < w of the complex plane (re, im) (w x h at the
// origin, row stride `stride`, zero elsewhere on the n1 x n2 grid), transformed along y, in
// tiles of L columns; this call does tiles [tile0, tile1). With `pruned` (an FftTile of length
// m >= h, m < n1) the transform is FftTile::forwardPruned. Output out[x * n1 + k1] (re part,
// then im part at + w * n1).
void forwardColumns(const FftTile& fft, const FftTile* pruned, const double* re, const double* im, int w, int h,
                    int stride, double* out, int tile0, int tile1) {
    const int n1 = fft.size();
    Tile t(n1);
    const int m = pruned ? pruned->size() : n1;
    Tile in(pruned ? m : 0);  // the pruned transform's input; unused by the full one
    const std::unique_ptr<double[]> scratch(pruned ? new double[std::size_t(2) * m * L] : nullptr);
    Tile& dst = pruned ? in : t;
    double* outIm = out + std::size_t(w) * n1;
    for (int x0 = tile0 * L; x0 < std::min(w, tile1 * L); x0 += L) {
        const int lanes = std::min(L, w - x0);
        if (h == 0) {  // nothing of the overlap in these columns
            for (int l = 0; l < lanes; ++l) {
                std::fill_n(out + std::size_t(x0 + l) * n1, n1, 0.0);
                std::fill_n(outIm + std::size_t(x0 + l) * n1, n1, 0.0);
            }
            continue;
        }
        const std::size_t zeroFrom = lanes == L ? std::size_t(h) * L : 0;  // rows below h are overwritten
        std::fill(dst.re + zeroFrom, dst.re + std::size_t(m) * L, 0.0);
        std::fill(dst.im + zeroFrom, dst.im + std::size_t(m) * L, 0.0);
        for (int y = 0; y < h; ++y)
            for (int l = 0; l < lanes; ++l) {
                dst.re[std::size_t(y) * L + l] = re[std::size_t(y) * stride + x0 + l];
                dst.im[std::size_t(y) * L + l] = im ? im[std::size_t(y) * stride + x0 + l] : 0.0;
            }
        if (pruned)
            fft.forwardPruned(in.re, in.im, *pruned, t.re, t.im, scratch.get());
        else
            fft.transform(t.re, t.im, false);
        for (int l = 0; l < lanes; ++l)
            for (int k = 0; k < n1; ++k) {
                out[std::size_t(x0 + l) * n1 + k] = t.re[std::size_t(k) * L + l];
                outIm[std::size_t(x0 + l) * n1 + k] = t.im[std::size_t(k) * L + l];
            }
    }
}

// Second half for the frequency rows k1 = tile + l·tiles, l < L (tiles = n1 / L: strided, so
// that the mirror frequencies −k1 of a tile are one other tile's lanes reversed): transform
// along x of forwardColumns' output (w columns, zero beyond), into tile t (row = rev(k2), the
// bit-reversed order the inverse transform along x starts from; lane = l). With `pruned` (an FftTile of length
// m >= w, m < n2) only m rows are transformed fully (FftTile::forwardPruned); `in` and
// `scratch` then hold m and 2·m rows.
void forwardRowsTile(const FftTile& fft, const FftTile* pruned, const double* columns, int w, int n1, int tile, Tile& t,
                     Tile& in, double* scratch) {
    const int tiles = n1 / L;
    Tile& dst = pruned ? in : t;
    const std::size_t rows = std::size_t(pruned ? pruned->size() : fft.size()) * L;
    std::fill(dst.re + std::size_t(w) * L, dst.re + rows, 0.0);
    std::fill(dst.im + std::size_t(w) * L, dst.im + rows, 0.0);
    const double* colIm = columns + std::size_t(w) * n1;
    for (int x = 0; x < w; ++x)
        for (int l = 0; l < L; ++l) {
            dst.re[std::size_t(x) * L + l] = columns[std::size_t(x) * n1 + tile + std::size_t(l) * tiles];
            dst.im[std::size_t(x) * L + l] = colIm[std::size_t(x) * n1 + tile + std::size_t(l) * tiles];
        }
    if (pruned) {
        fft.forwardPruned(in.re, in.im, *pruned, t.re, t.im, scratch, true);
    } else {
        fft.transform(t.re, t.im, false);
        fft.bitReverse(t.re, t.im);
    }
}

}  // namespace

bool SpectralIndex::fits(int width, int height) {
    return std::int64_t(paddedLength(width)) * paddedLength(height) <= kSpectralMaxPoints;
}

SpectralIndex::SpectralIndex(const FeatureImage& image, int block, const Exec& exec)
    : width_(image.width),
      height_(image.height),
      channels_(image.channels),
      block_(block),
      n1_(paddedLength(image.height)),
      n2_(paddedLength(image.width)),
      used_(0),
      pairs_(0),
      candidatesX_(image.width - block + 1),
      candidatesY_(image.height - block + 1),
      rowsFft_(n1_),
      colsFft_(n2_),
      blockFft_(int(std::bit_ceil(unsigned(block)))) {
    for (int m = 1; m < n1_ && m <= blockFft_.size(); m *= 2) columnFfts_.emplace_back(m);
    const int* reversed = colsFft_.plan().bitReversed;  // its own inverse
    mirrorRow_.resize(std::size_t(n2_));
    for (int r = 0; r < n2_; ++r) mirrorRow_[std::size_t(r)] = reversed[(n2_ - reversed[r]) & (n2_ - 1)];
    const int C = channels_;
    const std::size_t pixels = std::size_t(width_) * height_;
    // Principal channels: eigenvectors of the channel covariance, by decreasing variance.
    std::vector<double>& mean = mean_;
    mean.assign(std::size_t(C), 0.0);
    std::vector<double> cov(std::size_t(C) * C, 0.0);
    for (int c = 0; c < C; ++c) {
        const float* pc = image.plane(c);
        double s = 0;
        for (std::size_t i = 0; i < pixels; ++i) s += pc[i];
        mean[std::size_t(c)] = s / double(pixels);
    }
    // One task per channel pair (b <= a), each summed in pixel order: the same for any thread count.
    parallelFor(std::int64_t(C) * (C + 1) / 2, 1, Exec{exec.threads, {}}, [&](std::int64_t k0, std::int64_t k1) {
        for (std::int64_t k = k0; k < k1; ++k) {
            int a = 0;
            while (std::int64_t(a + 1) * (a + 2) / 2 <= k) ++a;
            const int b = int(k - std::int64_t(a) * (a + 1) / 2);
            const float* pa = image.plane(a);
            const float* pb = image.plane(b);
            const double ma = mean[std::size_t(a)], mb = mean[std::size_t(b)];
            double s = 0;
            for (std::size_t i = 0; i < pixels; ++i) s += (pa[i] - ma) * (pb[i] - mb);
            cov[std::size_t(a) * C + b] = cov[std::size_t(b) * C + a] = s / double(pixels);
        }
    });
    std::vector<double> vectors;
    const std::vector<double> values = symmetricEigen(cov, C, vectors);
    std::vector<int> order(static_cast<std::size_t>(C));
    for (int c = 0; c < C; ++c) order[std::size_t(c)] = c;
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return values[std::size_t(a)] > values[std::size_t(b)]; });
    double total = 0, carried = 0;
    for (double e : values) total += std::max(0.0, e);
    while (used_ < C && (used_ == 0 || carried < kSpectralEnergy * total))
        carried += std::max(0.0, values[std::size_t(order[std::size_t(used_++)])]);
    used_ = std::min(C, used_ + (used_ % 2));  // the other half of the last complex pair is free
    // Fewer channels (a weaker bound, still valid) when the spectra would exceed their budget.
    const std::int64_t maxPairs = std::max<std::int64_t>(1, kSpectralMaxBytes / (16 * std::int64_t(n1_) * n2_));
    used_ = int(std::min<std::int64_t>(used_, 2 * maxPairs));
    pairs_ = (used_ + 1) / 2;
    fftPairs_ = std::min(pairs_, kFftPairs);
    fftUsed_ = std::min(used_, 2 * fftPairs_);
    rotation_.resize(std::size_t(C) * used_);
    for (int c = 0; c < C; ++c)
        for (int j = 0; j < used_; ++j)
            rotation_[std::size_t(c) * used_ + j] = vectors[std::size_t(c) * C + order[std::size_t(j)]];
    // ‖QᵀQ − I‖_F, plus the rounding of computing it.
    double defect = 0;
    for (int i = 0; i < used_; ++i)
        for (int j = 0; j < used_; ++j) {
            double d = i == j ? -1.0 : 0.0;
            for (int c = 0; c < C; ++c)
                d += rotation_[std::size_t(c) * used_ + i] * rotation_[std::size_t(c) * used_ + j];
            defect += d * d;
        }
    rotationDefect_ = std::sqrt(defect) + gamma(C + 2) * used_;

    // Rotated example planes, their energy prefix sums and rounding bounds.
    std::vector<double> rotated(std::size_t(used_) * pixels), energy(pixels);
    // Pixels in parallel chunks (a maximum per chunk); the energy total in pixel order after.
    constexpr std::int64_t kPixelGrain = 1 << 12;
    std::vector<double> chunkMax(std::size_t(chunkCount(std::int64_t(pixels), kPixelGrain)), 0.0);
    parallelFor(std::int64_t(pixels), kPixelGrain, Exec{exec.threads, {}}, [&](std::int64_t i0, std::int64_t i1) {
        double& maxAbs = chunkMax[std::size_t(i0 / kPixelGrain)];
        for (std::size_t i = std::size_t(i0); i < std::size_t(i1); ++i) {
            double e = 0;
            for (int j = 0; j < used_; ++j) {
                double s = 0, a = 0;
                for (int c = 0; c < C; ++c) {
                    const double term =
                        rotation_[std::size_t(c) * used_ + j] * (image.plane(c)[i] - mean_[std::size_t(c)]);
                    s += term;
                    a += std::abs(term);
                }
                rotated[std::size_t(j) * pixels + i] = s;
                maxAbs = std::max(maxAbs, a);
                if (j < fftUsed_) e += s * s;
            }
            energy[i] = e;
        }
    });
    const double maxAbsRotation = *std::max_element(chunkMax.begin(), chunkMax.end());
    double energyTotal = 0;
    for (std::size_t i = 0; i < pixels; ++i) energyTotal += energy[i];
    rotationError_ = gamma(C + 2) * maxAbsRotation;
    const std::int64_t stride = prefixStride();
    energyPrefix_.resize(std::size_t(stride) * (height_ + 1));  // zero: row 0 and column 0 stay so
    for (int y = 0; y < height_; ++y) {
        double row = 0;
        for (int x = 0; x < width_; ++x) {
            row += energy[std::size_t(y) * width_ + x];
            energyPrefix_[std::size_t(y + 1) * stride + x + 1] = energyPrefix_[std::size_t(y) * stride + x + 1] + row;
        }
        // Padding columns repeat the last one: lanes past the last candidate read them.
        for (std::int64_t x = width_ + 1; x < stride; ++x)
            energyPrefix_[std::size_t(y + 1) * stride + x] = energyPrefix_[std::size_t(y + 1) * stride + width_];
    }
    // As SearchSource::guard: each prefix entry carries <= W + H roundings of size <= u·Σ, a box
    // combines four; each energy value carries its own fftUsed_ + 1 roundings.
    energyGuard_ = 4.0 * double(width_ + height_ + 2) * kUnit * energyTotal + gamma(fftUsed_ + 1) * energyTotal;
    direct_.assign(rotated.begin() + std::ptrdiff_t(std::size_t(fftUsed_) * pixels), rotated.end());

    // The FFT pairs' spectra.
    spectrum_.resize(pairSize() * std::size_t(fftPairs_));
    for (int p = 0; p < fftPairs_; ++p) {
        const double* re = rotated.data() + std::size_t(2 * p) * pixels;
        const double* im = 2 * p + 1 < used_ ? rotated.data() + std::size_t(2 * p + 1) * pixels : nullptr;
        double n1 = 0, n2 = 0;
        for (std::size_t i = 0; i < pixels; ++i) {
            const double a = re[i], b = im ? im[i] : 0.0;
            n1 += modulus(a, b);
            n2 += a * a + b * b;
        }
        pairNorm1_.push_back(n1 * (1 + gamma(int(std::min<std::size_t>(pixels, 1 << 30)) + 4)));
        pairNorm2_.push_back(std::sqrt(n2) * (1 + gamma(int(std::min<std::size_t>(pixels, 1 << 30)) + 4)));
        std::vector<double> columns(std::size_t(2) * width_ * n1_);
        forwardColumns(rowsFft_, nullptr, re, im, width_, height_, width_, columns.data(), 0, columnTiles(width_));
        float* out = spectrum_.data() + pairSize() * std::size_t(p);
        parallelFor(n1_ / L, kTileGrain, Exec{exec.threads, {}}, [&](std::int64_t t0, std::int64_t t1) {
            Tile t(n2_);
            for (std::int64_t tile = t0; tile < t1; ++tile) {
                forwardRowsTile(colsFft_, nullptr, columns.data(), width_, n1_, int(tile), t, t, nullptr);
                std::copy(t.re, t.re + std::size_t(n2_) * L, out + std::size_t(tile) * n2_ * L);
                std::copy(t.im, t.im + std::size_t(n2_) * L, out + pairSize() / 2 + std::size_t(tile) * n2_ * L);
            }
        });
    }
}

SpectralQuery SpectralIndex::rawBounds(const std::vector<Rect>& rects, const std::vector<std::vector<float>>& target,
                                       const Exec& exec, double* out) const {
    const int C = channels_, B = block_, nx = candidatesX_, ny = candidatesY_;
    const std::size_t blockArea = std::size_t(B) * B;
    // The rotated target as pair planes on the block, zero outside the overlap.
    // Per-query scratch is reused across queries of this thread (fresh blocks this large would
    // be mapped, and faulted in, every time); workers reach it through pointers only.
    thread_local std::vector<double> mask, columnsData, halfData;
    mask.resize(std::size_t(used_) * blockArea);
    std::int64_t pixels = 0;
    for (const Rect& rc : rects) pixels += rc.area();

    // Cross-correlation error bound (see the header): FFT errors relative to 2-norms, products
    // bounded with ‖M‖∞ <= ‖m‖₁, entries of the result by the 2-norm of its error.
    const double points = double(n1_) * n2_, root = std::sqrt(points);
    // The inverse along x transforms the 2-D Hermitian part of the product (‖H‖ <= ‖Z‖; forming
    // it rounds once per entry: ≤ 2u relative, counted generously). The inverse along y
    // transforms two Hermitian parts at once: its error is relative to ‖H_A‖ + ‖H_B‖ <=
    // √2·‖(H_A, H_B)‖, and forming them adds a few roundings (≤ 8u relative).
    const double delta =
        (1 + std::sqrt(2.0) * rowsFft_.relativeError() + 8 * kUnit) * (1 + colsFft_.relativeError()) * (1 + 2 * kUnit) -
        1;
    double productError = 0, productBound = 0, macTerms = 0;
    const std::size_t columnsSize = std::size_t(2) * B * n1_;  // per pair: forwardColumns' output
    columnsData.resize(columnsSize * std::size_t(fftPairs_));
    double* const columns = columnsData.data();
    double* const maskPlanes = mask.data();  // the caller's thread_local, not the worker's

    // One item per pair and tile of L block columns: rotate the target into the pair's two
    // channels there, sum its norms, and transform those columns along y (pruned to the rows
    // the overlap covers: most columns only cross the top strip). Per-item sums are combined in
    // item order below, so nothing depends on the thread count. (Three items, one per pair,
    // left one of two threads idle a third of the time, and the rotation was serial.) The
    // direct pairs are only rotated: refine() reads them.
    const int tilesPerPair = columnTiles(B);
    const std::int64_t items = std::int64_t(pairs_) * tilesPerPair;
    struct ItemSums {
        double t2 = 0, maxAbs = 0, m1 = 0, m2 = 0;
    };
    std::vector<ItemSums> sums(static_cast<std::size_t>(items));
    parallelFor(items, 1, Exec{exec.threads, {}}, [&](std::int64_t i0, std::int64_t i1) {
        for (std::int64_t item = i0; item < i1; ++item) {
            const int p = int(item / tilesPerPair), tile = int(item % tilesPerPair);
            const int x0 = tile * L, x1 = std::min(B, x0 + L);
            const int j0 = 2 * p, j1 = std::min(used_, j0 + 2);
            double* re = maskPlanes + std::size_t(j0) * blockArea;
            double* im = j1 - j0 == 2 ? re + blockArea : nullptr;
            for (int y = 0; y < B; ++y) {
                std::fill(re + std::size_t(y) * B + x0, re + std::size_t(y) * B + x1, 0.0);
                if (im) std::fill(im + std::size_t(y) * B + x0, im + std::size_t(y) * B + x1, 0.0);
            }
            ItemSums& sum = sums[std::size_t(item)];
            const bool byFft = p < fftPairs_;
            int rows = 0;  // the columns' support along y
            for (std::size_t r = 0; r < rects.size(); ++r) {
                const Rect& rc = rects[r];
                const int cx0 = std::max(x0, rc.x), cx1 = std::min(x1, rc.x + rc.w);
                if (cx0 >= cx1 || rc.h == 0) continue;
                rows = std::max(rows, rc.y + rc.h);
                const std::size_t area = std::size_t(rc.area());
                for (int y = 0; y < rc.h; ++y)
                    for (int x = cx0; x < cx1; ++x) {
                        double v[2] = {0.0, 0.0};
                        for (int j = j0; j < j1; ++j) {
                            double dot = 0, a = 0;
                            for (int c = 0; c < C; ++c) {
                                const double term =
                                    rotation_[std::size_t(c) * used_ + j] *
                                    (target[r][std::size_t(c) * area + std::size_t(y) * rc.w + (x - rc.x)] -
                                     mean_[std::size_t(c)]);
                                dot += term;
                                a += std::abs(term);
                            }
                            v[j - j0] = dot;
                            sum.maxAbs = std::max(sum.maxAbs, a);
                            if (byFft) sum.t2 += dot * dot;
                        }
                        const std::size_t at = std::size_t(rc.y + y) * B + x;
                        re[at] = v[0];
                        if (im) im[at] = v[1];
                        if (byFft) {  // the norms enter only the FFT's error bound
                            sum.m1 += modulus(v[0], v[1]);
                            sum.m2 += v[0] * v[0] + v[1] * v[1];
                        }
                    }
            }
            if (byFft)
                forwardColumns(rowsFft_, prunedFft(rows), re, im, B, rows, B, columns + columnsSize * std::size_t(p),
                               tile, tile + 1);
        }
    });
    double t2 = 0, maxAbsRotation = 0;
    std::vector<double> m1s(static_cast<std::size_t>(fftPairs_), 0.0), m2s(static_cast<std::size_t>(fftPairs_), 0.0);
    for (std::int64_t item = 0; item < items; ++item) {
        const ItemSums& sum = sums[std::size_t(item)];
        t2 += sum.t2;
        maxAbsRotation = std::max(maxAbsRotation, sum.maxAbs);
        if (item / tilesPerPair < fftPairs_) {
            m1s[std::size_t(item / tilesPerPair)] += sum.m1;
            m2s[std::size_t(item / tilesPerPair)] += sum.m2;
        }
    }
    for (int p = 0; p < fftPairs_; ++p) {
        m1s[std::size_t(p)] *= 1 + gamma(int(blockArea) + 4);
        m2s[std::size_t(p)] = std::sqrt(m2s[std::size_t(p)]) * (1 + gamma(int(blockArea) + 4));
    }
    const double t2Error = gamma(int(pixels) * fftUsed_ + 1) * t2;
    const double shift = std::sqrt(double(pixels) * used_) * (gamma(C + 2) * maxAbsRotation + rotationError_);

    for (int p = 0; p < fftPairs_; ++p) {
        const double m1 = m1s[std::size_t(p)], m2 = m2s[std::size_t(p)];
        const double e1 = pairNorm1_[std::size_t(p)], e2 = pairNorm2_[std::size_t(p)];
        // The stored spectrum: the computed one (within δ·√N·‖e‖₂ of the exact one) rounded to
        // float, each entry by at most u_float of its modulus.
        const double storedError = (delta + kFloatUnit * (1 + delta)) * root * e2;
        productError += delta * root * m2 * (e1 + storedError) + m1 * storedError;
        productBound += m1 * root * e2;
        macTerms += (m1 + delta * root * m2) * (1 + delta) * (1 + kFloatUnit) * root * e2;
    }
    const double zError = productError + gamma(2 * fftPairs_ + 2) * std::sqrt(2.0) * macTerms;
    const double crossError = 2.0 * (zError * (1 + delta) + delta * productBound) / root;  // x2: safety

    // Per frequency-row tile: Z = Σ_p conj(M_p)·E_p, then the inverse transform along x. Only the
    // real part of the final inverse is wanted, which is the inverse of Z's 2-D Hermitian part
    // H(k) = (Z(k) + conj(Z(−k))) / 2; the inverse along x of H's row −k1 is the conjugate of its
    // row k1's, so only tiles 0 .. tiles/2 are transformed (with their mirror tiles' products)
    // and the mirror rows are their conjugates (hermitianPair reads them so, from row −k1): half
    // the row transforms. [k1][x] re, then im, x < nxPad (a whole number of tiles, <= n2); the
    // transformed rows are written below, the mirror rows never read, so left uninitialised.
    const int nxPad = (nx + L - 1) / L * L;
    halfData.resize(std::max(halfData.size(), std::size_t(2) * n1_ * nxPad));
    double* half = halfData.data();
    double* halfIm = half + std::size_t(n1_) * nxPad;
    const int rowTiles = n1_ / L;
    parallelFor(std::min(rowTiles, rowTiles / 2 + 1), kTileGrain, Exec{exec.threads, {}},
                [&](std::int64_t t0, std::int64_t t1) {
                    Tile m(n2_), z(n2_), zm(n2_), h(n2_), in(blockFft_.size());
                    const FftTile* pruned = blockFft_.size() < n2_ ? &blockFft_ : nullptr;
                    const std::unique_ptr<double[]> scratch(new double[std::size_t(2) * blockFft_.size() * L]);
                    const SearchKernels& kernels = searchKernels();
                    auto product = [&](int tile, Tile& dst) {
                        for (int p = 0; p < fftPairs_; ++p) {
                            forwardRowsTile(colsFft_, pruned, columns + columnsSize * std::size_t(p), B, n1_, tile, m,
                                            in, scratch.get());
                            const float* __restrict er =
                                spectrum_.data() + pairSize() * std::size_t(p) + std::size_t(tile) * n2_ * L;
                            const float* __restrict ei = er + pairSize() / 2;
                            kernels.crossSpectrum(m.re, m.im, er, ei, dst.re, dst.im, std::size_t(n2_) * L, p > 0);
                        }
                    };
                    for (std::int64_t tile = t0; tile < t1; ++tile) {
                        const int mirror = int((rowTiles - tile) % rowTiles);
                        product(int(tile), z);
                        if (mirror != tile) product(mirror, zm);
                        const Tile& mz = mirror != tile ? zm : z;
                        kernels.hermitianRows(z.re, z.im, mz.re, mz.im, mirrorRow_.data(), n2_, tile == 0, h.re, h.im);
                        colsFft_.transformBitReversed(h.re, h.im, true);  // h's rows are in bit-reversed order
                        for (int l = 0; l < L; ++l) {
                            double* re = half + std::size_t(tile + std::int64_t(l) * rowTiles) * nxPad;
                            double* im = halfIm + std::size_t(tile + std::int64_t(l) * rowTiles) * nxPad;
                            for (int x = 0; x < nxPad; ++x) {
                                re[x] = h.re[std::size_t(x) * L + l];
                                im[x] = h.im[std::size_t(x) * L + l];
                            }
                        }
                    }
                });

    // Per two candidate-column tiles A, B: the inverse transform along y, then the raw values.
    // Only the real part of the result is wanted, which is the transform of the Hermitian part
    // H(k1) = (Y(k1) + conj(Y(−k1))) / 2 of each column; a Hermitian sequence transforms to a
    // real one, so H_A + i·H_B transforms to A's values (real part) and B's (imaginary part):
    // one transform for two tiles.
    const std::shared_ptr<const std::vector<double>> energy = candidateEnergy(rects, exec);
    const double* e2 = energy->data();
    const double scale = 1.0 / points;  // a power of two: exact
    const double fixedMargin = t2Error + double(rects.size()) * energyGuard_ + 2 * crossError;
    const int tiles = nxPad / L;
    parallelFor((tiles + 1) / 2, kTileGrain, Exec{exec.threads, {}},
                [&, t2, scale, fixedMargin, e2](std::int64_t t0, std::int64_t t1) {
                    Tile t(n1_);
                    const SearchKernels& kernels = searchKernels();
                    for (std::int64_t pair = t0; pair < t1; ++pair) {
                        const int xa = int(pair) * 2 * L, xb = xa + L;
                        const bool hasB = xb < nxPad;
                        // Written in bit-reversed order: the inverse then skips its permutation.
                        kernels.hermitianPair(half, halfIm, std::size_t(nxPad), n1_, rowTiles, xa, hasB ? xb : -1,
                                              rowsFft_.plan().bitReversed, t.re, t.im);
                        rowsFft_.transformBitReversed(t.re, t.im, true);
                        kernels.rawValues(t.re, ny, std::min(L, nx - xa), e2 + xa, std::size_t(nxPad), t2, scale,
                                          fixedMargin, out + xa, std::size_t(nx));
                        if (hasB && xb < nx)
                            kernels.rawValues(t.im, ny, std::min(L, nx - xb), e2 + xb, std::size_t(nxPad), t2, scale,
                                              fixedMargin, out + xb, std::size_t(nx));
                    }
                });
    return {shift, maskPlanes + std::size_t(fftUsed_) * blockArea};
}

std::shared_ptr<const std::vector<double>> SpectralIndex::candidateEnergy(const std::vector<Rect>& rects,
                                                                          const Exec& exec) const {
    std::vector<int> layout;
    for (const Rect& rc : rects) layout.insert(layout.end(), {rc.x, rc.y, rc.w, rc.h});
    {
        const std::lock_guard<std::mutex> lock(energyMutex_);
        for (const auto& [cached, energy] : energyCache_)
            if (cached == layout) return energy;
    }
    // e2 of candidate (x, y) = Σ over the rects, in their order, of its box sum of the prefix
    // image, for x < nxPad (whole tiles: the prefix rows are padded for them).
    const int nx = candidatesX_, ny = candidatesY_, nxPad = (nx + L - 1) / L * L;
    const std::int64_t stride = prefixStride();
    const double* prefix = energyPrefix_.data();
    auto energy = std::make_shared<std::vector<double>>(std::size_t(ny) * std::size_t(nxPad), 0.0);
    double* e2 = energy->data();
    parallelFor(ny, kTileGrain * L, Exec{exec.threads, {}}, [&](std::int64_t y0, std::int64_t y1) {
        for (std::int64_t y = y0; y < y1; ++y)
            for (const Rect& rc : rects) {
                const double* p0 = prefix + (y + rc.y) * stride + rc.x;
                const double* p1 = prefix + (y + rc.y + rc.h) * stride + rc.x;
                double* row = e2 + std::size_t(y) * std::size_t(nxPad);
                for (int x = 0; x < nxPad; ++x) row[x] += p1[x + rc.w] - p1[x] - p0[x + rc.w] + p0[x];
            }
    });
    const std::lock_guard<std::mutex> lock(energyMutex_);
    // Keep the layouts of one output's blocks (a handful) within a memory budget; the oldest goes first.
    const std::size_t keep =
        std::clamp<std::size_t>(kEnergyCacheBytes / (energy->size() * sizeof(double) + 1), 1, kEnergyCacheLayouts);
    while (energyCache_.size() >= keep) energyCache_.erase(energyCache_.begin());
    energyCache_.emplace_back(std::move(layout), energy);
    return energy;
}

double SpectralIndex::refine(const SpectralQuery& query, const std::vector<Rect>& rects, double raw, int cx,
                             int cy) const {
    const int B = block_;
    const std::size_t blockArea = std::size_t(B) * B, pixels = std::size_t(width_) * height_;
    double sum = 0;
    std::int64_t terms = 0;
    for (const Rect& rc : rects)
        for (int j = 0; j < used_ - fftUsed_; ++j) {
            const double* t = query.directTarget + std::size_t(j) * blockArea;
            const double* e = direct_.data() + std::size_t(j) * pixels;
            for (int y = 0; y < rc.h; ++y) {
                const double* ty = t + std::size_t(rc.y + y) * B + rc.x;
                const double* ey = e + std::size_t(cy + rc.y + y) * width_ + cx + rc.x;
                for (int x = 0; x < rc.w; ++x) {
                    const double d = ty[x] - ey[x];
                    sum += d * d;
                }
            }
            terms += rc.area();
        }
    // Each term is one subtraction, one square and one addition away from exact (relative to the
    // exact sum of squares of the computed values; their own rotation error is in the shift).
    return raw + sum * (1 - 2 * gamma(int(std::min<std::int64_t>(terms, 1 << 30)) + 2));
}

const FftTile* SpectralIndex::prunedFft(int rows) const {
    const std::size_t k = std::size_t(std::countr_zero(std::bit_ceil(unsigned(std::max(rows, 1)))));
    return k < columnFfts_.size() ? &columnFfts_[k] : nullptr;
}

double SpectralIndex::bound(double raw, double shift) const {
    const double r = raw > 0 ? std::sqrt(raw) - shift : 0.0;
    return r > 0 ? r * r / (1 + rotationDefect_) : 0.0;
}

double SpectralIndex::rejectionLimit(double threshold, double shift) const {
    // bound(raw) > threshold exactly when raw > (√(threshold·(1 + defect)) + shift)²; the factor
    // absorbs this formula's own few roundings.
    const double r = std::sqrt(std::max(threshold, 0.0) * (1 + rotationDefect_)) + shift;
    return r * r * (1 + 1e-9);
}

}  // namespace ptm::detail
