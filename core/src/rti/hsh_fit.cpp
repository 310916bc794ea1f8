// SPDX-License-Identifier: Apache-2.0
// The streaming HSH fitter and its evaluator (see hsh_fit.hpp and docs/fitting.md, "HSH").
//
// The fitter runs in three steps, each its own part below:
//   design       the basis row of each light (hshDesign) and the normal matrix AᵀA of a pixel
//                (Impl::gramOf: shared by all pixels, or rebuilt from the samples a trimmed pixel
//                kept, or, with near lights, from the pixel's own light directions);
//   accumulation the photos' samples into the per-pixel sums b = Aᵀ·I (planar, one plane per
//                band and term; 16-bit and whitened for integer photos, see Impl::packed)
//                through the PTM fitter's SIMD kernels, and Σ|I|² per photo row;
//   finish       ridge and clip chosen on a sample of pixels by the error of the bytes as
//                written; then one pass over every pixel for the term ranges at that ridge
//                (the clipped tails, exact, among the values beyond thresholds the sample gives)
//                and one that hands each pixel's bytes to the file, a batch at a time.
#include "ptm/hsh_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <functional>
#include <future>
#include <mutex>
#include <numeric>
#include <optional>
#include <span>
#include <string>

#include "fit/accumulate.hpp"
#include "fit/fit_detail.hpp"
#include "rti/hsh_kernels.hpp"
#include "fit/near_lights.hpp"
#include "format/codec.hpp"
#include "rti/rti_internal.hpp"
#include "model/plane_memory.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"

namespace ptm {
namespace {

using detail::kBlock;
using detail::kValues;

constexpr int kMaxTerms = 9;
// Terms the accumulation kernel sums per call (the PTM fitter's 6 polynomial terms).
constexpr int kKernelTerms = 6;
// A terms × terms matrix (row-major, terms ≤ 9) on the stack.
struct MatK {
    int size = 0;
    std::array<double, kMaxTerms * kMaxTerms> a{};
    double& operator()(int i, int j) { return a[std::size_t(i * size + j)]; }
    double operator()(int i, int j) const { return a[std::size_t(i * size + j)]; }
    double trace() const {
        double t = 0;
        for (int i = 0; i < size; ++i) t += (*this)(i, i);
        return t;
    }
    void addOuter(const double* v) {
        for (int i = 0; i < size; ++i)
            for (int j = 0; j < size; ++j) (*this)(i, j) += v[i] * v[j];
    }
    // y = M·x; the HSH sizes unrolled (the passes over every pixel are mostly these products).
    void apply(const double* x, double* y) const {
        if (size == 9) return applyFixed<9>(x, y);
        if (size == 4) return applyFixed<4>(x, y);
        for (int i = 0; i < size; ++i) {
            double s = 0;
            for (int j = 0; j < size; ++j) s += (*this)(i, j) * x[j];
            y[i] = s;
        }
    }
    // Column by column, reading row j as column j (every matrix applied is symmetric: AᵀA and
    // the inverses of its regularised forms): N independent sums over contiguous memory rather
    // than one chain of N dependent additions.
    template <int N>
    void applyFixed(const double* x, double* y) const {
        double s[N] = {};
        for (int j = 0; j < N; ++j)
            for (int i = 0; i < N; ++i) s[i] += a[std::size_t(j * N + i)] * x[j];
        for (int i = 0; i < N; ++i) y[i] = s[i];
    }
    // Inverse of a symmetric positive definite matrix (Gauss-Jordan; the jitter of
    // regularised() keeps every pivot positive).
    MatK inverse() const {
        MatK m = *this, inv;
        inv.size = size;
        for (int i = 0; i < size; ++i) inv(i, i) = 1;
        for (int k = 0; k < size; ++k) {
            const double d = 1 / m(k, k);
            for (int j = 0; j < size; ++j) m(k, j) *= d, inv(k, j) *= d;
            for (int i = 0; i < size; ++i) {
                if (i == k) continue;
                const double f = m(i, k);
                for (int j = 0; j < size; ++j) m(i, j) -= f * m(k, j), inv(i, j) -= f * inv(k, j);
            }
        }
        return inv;
    }
};

// Ridge ladder (relative to the mean diagonal of AᵀA) and clip fractions tried by finish().
const std::vector<double> kDefaultRidges = {0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1};
constexpr double kClips[] = {0, 1e-5, 1e-4, 1e-3};
// Ridge and clip are chosen on every k-th pixel, k chosen so about this many are used.
constexpr std::size_t kSelectionPixels = 1 << 15;
// Keeps a ridge-0 solve defined where the kept lights of a trimmed pixel are degenerate.
constexpr double kJitter = 1e-9;
// Pixels loaded and solved together in the passes over every pixel.
constexpr int kRun = detail::kHshRun;
// Pixels per chunk of the passes over every pixel in finish() (fixed: results per chunk are
// summed in chunk order, whatever the thread count).
constexpr std::int64_t kPassGrain = 1 << 14;

int termsOfOrder(int order) {
    if (order == 2) return 4;
    if (order == 3) return 9;
    throw Error("HSH order " + std::to_string(order) + ": expected 2 (4 terms) or 3 (9 terms)", {}, "order");
}

std::int64_t rowGrain(int width) { return std::max(1, 4096 / std::max(width, 1)); }

// One row of a photo as three planar float rows in [0,1] (gray copied to all three), times `gain`.
class RowReader {
public:
    explicit RowReader(bool linearize) : linearize_(linearize) {}
    void load(const ImageView& v, int row, float gain, float* const* dst) {
        auto& conv = converters_[std::size_t(v.type)];
        if (!conv) conv.emplace(v.type, linearize_);
        conv->load(v, row, 0, v.width, dst, true);
        if (v.channels == 1) std::copy(dst[0], dst[0] + v.width, dst[1]), std::copy(dst[0], dst[0] + v.width, dst[2]);
        if (gain != 1.0f)
            for (int c = 0; c < 3; ++c)
                for (int x = 0; x < v.width; ++x) dst[c][x] *= gain;
    }

private:
    bool linearize_;
    std::array<std::optional<detail::SampleConverter>, 3> converters_;
};

// The design step: the basis rows of the lights, N × terms, in double.
std::vector<double> hshDesign(std::span<const Vec3> lights, int terms) {
    std::vector<double> a(lights.size() * std::size_t(terms));
    for (std::size_t i = 0; i < lights.size(); ++i) {
        const auto h = hshBasis(lights[i]);
        for (int t = 0; t < terms; ++t) a[i * std::size_t(terms) + std::size_t(t)] = h[std::size_t(t)];
    }
    return a;
}

void checkRows(int index, int n, int y0, int rows, int height) {
    if (index < 0 || index >= n)
        throw Error("image index " + std::to_string(index) + " outside 0.." + std::to_string(n - 1));
    if (y0 < 0 || y0 + rows > height)
        throw Error("image " + std::to_string(index) + ": rows " + std::to_string(y0) + ".." +
                    std::to_string(y0 + rows) + " outside the " + std::to_string(height) + "-row image");
}

double sumInOrder(const std::vector<double>& parts) { return std::accumulate(parts.begin(), parts.end(), 0.0); }

// Σ v² of `count` samples of one type (integers unscaled).
double sumOfSquares(const std::uint8_t* src, SampleType type, int count) {
    if (type == SampleType::U8) {
        std::uint32_t s = 0;  // count ≤ kValues: no overflow
        for (int k = 0; k < count; ++k) s += std::uint32_t(src[k]) * src[k];
        return double(s);
    }
    if (type == SampleType::U16) {
        std::uint64_t s = 0;
        for (int k = 0; k < count; ++k) {
            std::uint16_t v;
            std::memcpy(&v, src + 2 * k, 2);
            s += std::uint64_t(v) * v;
        }
        return double(s);
    }
    double s = 0;
    for (int k = 0; k < count; ++k) {
        float v;
        std::memcpy(&v, src + 4 * k, 4);
        s += double(v) * v;
    }
    return s;
}

// Which sorted positions of `count` values bound the range when a fraction `clip` is left out
// at each end (the same positions for the sample and for every pixel).
std::size_t lowPosition(double clip, std::size_t count) { return std::size_t(std::floor(clip * double(count - 1))); }
std::size_t highPosition(double clip, std::size_t count) {
    return std::size_t(std::ceil((1 - clip) * double(count - 1)));
}

}  // namespace

namespace detail {

// Near either end (the clipped tails of a range) through a heap of the few values beyond the
// position, which most values pass with one comparison; else nth_element on a copy.
float valueAtPosition(std::span<const float> values, std::size_t position) {
    const std::size_t n = values.size(), fromTop = n - 1 - position;
    if (std::min(position, fromTop) >= n / 16) {
        std::vector<float> copy(values.begin(), values.end());
        std::nth_element(copy.begin(), copy.begin() + std::ptrdiff_t(position), copy.end());
        return copy[position];
    }
    auto tail = [&](std::size_t kept, auto before) {  // the kept values first in `before` order
        std::vector<float> heap(values.begin(), values.begin() + std::ptrdiff_t(kept));
        std::make_heap(heap.begin(), heap.end(), before);
        for (std::size_t i = kept; i < n; ++i)
            if (before(values[i], heap.front())) {
                std::pop_heap(heap.begin(), heap.end(), before);
                heap.back() = values[i];
                std::push_heap(heap.begin(), heap.end(), before);
            }
        return heap.front();
    };
    return position <= fromTop ? tail(position + 1, std::less<>()) : tail(fromTop + 1, std::greater<>());
}

}  // namespace detail

struct HshFitter::Impl {
    int width = 0, height = 0, n = 0, terms = 0;
    HshFitParams opt;
    std::vector<double> design;  // N × terms
    int channels = 0;            // fixed by the first image
    // b = Aᵀ·I, plane (band·terms + t) of pixels() values, in one of two forms chosen by the
    // first image (`compact`):
    //  - floats `sums` (32-bit float samples, which have no bound; near lights, whose design
    //    differs per pixel);
    //  - `packed`, 16-bit: u = L⁻¹·b with AᵀA = L·Lᵀ (Cholesky), in steps of `unit`. Then
    //    |u|² = IᵀA(AᵀA)⁻¹AᵀI ≤ |I|² ≤ Σ gain² (a projection of samples in [0, 1]; trimmed pixels
    //    zero the samples they leave out, the same bound), so 16 bits hold every u, and the
    //    rounding moves a fit's error at the input lights by |δu|² ≤ terms·(unit/2)² per pixel
    //    and band. The photos are accumulated straight into u (weights L⁻¹·aᵢ / unit) and each
    //    row is rounded once, when its last photo is added: until then it waits in `openRows`
    //    as floats, so the bytes are the same however the rows arrive.
    bool compact = false, storageChosen = false;
    std::vector<float, PlaneAllocator<float>> sums;
    std::vector<std::int16_t, PlaneAllocator<std::int16_t>> packed;
    MatK cholesky;                             // L
    double unit = 0;                           // the value of one step of `packed`
    std::vector<double> whitenedDesign;        // N × terms: L⁻¹·aᵢ / unit
    std::vector<std::vector<float>> openRows;  // per row, while some photos have not added it
    std::vector<int> rowPhotos;                // per row: photos added
    // Σ|I|² of the samples each photo row contributed, N × height (trimmed fits: each row's
    // kept samples of all photos, in image 0's entries). Only the reported errors need it.
    std::vector<double> squares;
    std::vector<std::uint64_t> kept;  // trimmed: bit i of pixel p = sample i was used
    int words = 0;                    // 64-bit words of `kept` per pixel
    std::vector<std::uint8_t> seen;   // N × height
    std::array<std::optional<detail::SampleConverter>, 3> converters;
    std::optional<detail::NearGeometry> near;  // lamps at finite distance (HshFitParams::nearLights)
    bool finished = false;

    bool trimmed() const { return opt.trimDark + opt.trimBright > 0; }
    // Every pixel has the same normal matrix AᵀA (one set of lights, all samples kept): the
    // solves share inverses, the errors come from moments, eight pixels quantise at once. A fit
    // whose design differs per pixel (trimming; near lights) says false here and supplies its
    // matrix through gramOf.
    bool sharedGram() const { return !trimmed() && !near; }
    std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
    float& sum(std::size_t p, int band, int t) { return sums[std::size_t(band * terms + t) * pixels() + p]; }
    // The rows the photos accumulate into: floats of plane `plane` of row y, either the sums
    // themselves or (compact) the row's staging, `stage` (plane-major rows of `width`).
    float* planeRow(float* stage, int plane, std::size_t y) {
        return stage ? stage + std::size_t(plane) * std::size_t(width)
                     : sums.data() + std::size_t(plane) * pixels() + y * std::size_t(width);
    }
    // Compact: the floats row y accumulates into during this call (`local` when the call brings
    // its last photos and it had none before).
    float* stageFor(std::size_t y, std::vector<float>& local) {
        if (!compact) return nullptr;
        const std::size_t size = std::size_t(3 * terms) * std::size_t(width);
        auto& open = openRows[y];
        if (open.empty() && rowPhotos[y] == n) {
            local.assign(size, 0.0f);
            return local.data();
        }
        if (open.empty()) open.assign(size, 0.0f);
        return open.data();
    }
    // Compact: row y's staging rounded into `packed` once all photos are in.
    void closeRow(std::size_t y, const float* stage) {
        if (!compact || rowPhotos[y] != n) return;
        for (int plane = 0; plane < 3 * terms; ++plane) {
            const float* src = stage + std::size_t(plane) * std::size_t(width);
            std::int16_t* dst = packed.data() + std::size_t(plane) * pixels() + y * std::size_t(width);
            detail::hshKernels().toSteps(src, 1, width, dst);
        }
        openRows[y] = {};
    }

    const detail::SampleConverter& converter(SampleType t) {
        auto& c = converters[std::size_t(t)];
        if (!c) c.emplace(t, opt.linearize);
        return *c;
    }

    void prepare(const ImageView& v, int index, int rows) {
        detail::checkView(v, width, rows, "image " + std::to_string(index));
        if (channels == 0) channels = v.channels;
        if (v.channels != channels)
            throw Error("image " + std::to_string(index) + " has " + std::to_string(v.channels) +
                        " channels, the first image had " + std::to_string(channels));
        if (!storageChosen) {
            storageChosen = true;
            compact = compact && v.type != SampleType::F32;
            if (compact)
                packed.resize(pixels() * 3 * std::size_t(terms)), openRows.resize(std::size_t(height));
            else
                sums.resize(pixels() * 3 * std::size_t(terms));
        }
        if (compact && v.type == SampleType::F32)
            throw Error("image " + std::to_string(index) +
                        ": 32-bit float samples after integer ones (give every photo one sample type)");
        if (trimmed() && kept.empty()) kept.assign(pixels() * std::size_t(words), 0);
    }

    void markRows(int index, int y0, int rows) {
        detail::markRows(seen, height, index, y0, rows);
        for (int y = y0; y < y0 + rows; ++y) ++rowPhotos[std::size_t(y)];
    }
    // The design rows the photos are accumulated with (see `packed`).
    const std::vector<double>& accumulationDesign() const { return compact ? whitenedDesign : design; }

    // The 16-bit form of the sums (see `packed`): L, the step and the whitened design; false
    // (floats) if AᵀA is not positive definite in double.
    void chooseCompactForm() {
        MatK g;
        g.size = terms;
        for (int i = 0; i < n; ++i) g.addOuter(design.data() + std::size_t(i) * terms);
        MatK l;
        l.size = terms;
        for (int j = 0; j < terms; ++j) {
            double d = g(j, j);
            for (int k = 0; k < j; ++k) d -= l(j, k) * l(j, k);
            if (!(d > 0)) return;
            l(j, j) = std::sqrt(d);
            for (int i = j + 1; i < terms; ++i) {
                double s = g(i, j);
                for (int k = 0; k < j; ++k) s -= l(i, k) * l(j, k);
                l(i, j) = s / l(j, j);
            }
        }
        double bound = 0;  // |u| ≤ |I| ≤ sqrt(Σ gain²)
        for (float gain : opt.gains) bound += double(gain) * gain;
        // Margin for the float accumulation's rounding; closeRow clamps at ±32767 in any case.
        unit = std::sqrt(bound) / 32000.0;
        whitenedDesign.assign(design.size(), 0.0);
        for (int i = 0; i < n; ++i) {  // forward substitution: L·w = aᵢ
            const double* a = design.data() + std::size_t(i) * terms;
            double* w = whitenedDesign.data() + std::size_t(i) * terms;
            for (int t = 0; t < terms; ++t) {
                double s = a[t];
                for (int k = 0; k < t; ++k) s -= l(t, k) * w[k];
                w[t] = s / l(t, t);
            }
            for (int t = 0; t < terms; ++t) w[t] /= unit;
        }
        cholesky = l;
        compact = true;
    }

    // ---- accumulation ----

    // Rows [y0, y0 + rows) of the photos `images` (views[j] is photo images[j]) into the sums,
    // through the PTM fitter's kernels: kKernelTerms sums of every sample value per call, so a
    // 9-term fit takes two. Samples are read in place when no conversion is needed (weights
    // pre-scaled by 1/255 or 1/65535), else through planar float scratch.
    void accumulate(std::span<const ImageView> views, std::span<const int> images, int y0) {
        const int m = int(views.size()), nc = channels, rows = views[0].height;
        const SampleType type = views[0].type;
        const bool bgr = views[0].order == ChannelOrder::Bgr;
        bool direct = !opt.linearize;
        for (const auto& v : views) direct = direct && v.order == views[0].order && v.type == type;
        const float scale = direct ? converter(type).rawScale() : 1.0f;
        for (const auto& v : views) converter(v.type);  // created here, read by the workers
        const int groups = (terms + kKernelTerms - 1) / kKernelTerms;
        // Group g's weights, photo-major: w[(g·m + j)·6 + k] = H_{6g+k}(light of photo j) · gain · scale.
        std::vector<float> w(std::size_t(groups) * m * kKernelTerms, 0.0f);
        std::vector<double> squareScale(static_cast<std::size_t>(m));
        for (int j = 0; j < m; ++j) {
            const int i = images[std::size_t(j)];
            const float gain = opt.gains[std::size_t(i)];
            for (int t = 0; t < terms; ++t)
                w[(std::size_t(t / kKernelTerms) * m + j) * kKernelTerms + std::size_t(t % kKernelTerms)] =
                    float(accumulationDesign()[std::size_t(i) * terms + t]) * gain * scale;
            // A gray sample stands for three equal bands.
            squareScale[std::size_t(j)] = double(gain) * gain * double(scale) * scale * (nc == 1 ? 3 : 1);
        }
        const detail::AccumulateKernels& kernels = detail::accumulateKernels();
        const detail::HshKernels& hsh = detail::hshKernels();
        const std::size_t P = pixels();
        detail::parallelFor(rows, rowGrain(width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            std::vector<float> acc(std::size_t(kKernelTerms) * kValues);
            std::vector<float> scratch(direct ? 0 : std::size_t(m) * nc * kBlock);
            std::vector<const std::uint8_t*> src(std::size_t(m), nullptr);
            std::vector<double> rowSquares(static_cast<std::size_t>(m));
            std::vector<float> local;
            for (std::int64_t r = r0; r < r1; ++r) {
                const std::size_t y = std::size_t(y0 + r);
                // A row that gets all its photos in this call is rounded straight from the kernel's sums.
                const bool straight = compact && openRows[y].empty() && rowPhotos[y] == n;
                float* stage = straight ? nullptr : stageFor(y, local);
                auto store = [&](int plane, int x0, int count, const float* a, int stride) {
                    if (straight) {
                        std::int16_t* d = packed.data() + std::size_t(plane) * P + y * std::size_t(width) + x0;
                        hsh.toSteps(a, stride, count, d);
                    } else {
                        float* d = planeRow(stage, plane, y) + x0;
                        for (int q = 0; q < count; ++q) d[q] += a[q * stride];
                    }
                };
                std::fill(rowSquares.begin(), rowSquares.end(), 0.0);
                for (int x0 = 0; x0 < width; x0 += kBlock) {
                    const int count = std::min(kBlock, width - x0);
                    int values, pixelStride, channelStride;
                    SampleType srcType = type;
                    if (direct) {
                        const std::ptrdiff_t blockBytes =
                            std::ptrdiff_t(kBlock) * nc * std::ptrdiff_t(views[0].sampleBytes());
                        for (int j = 0; j < m; ++j) {
                            const auto& v = views[std::size_t(j)];
                            src[std::size_t(j)] = static_cast<const std::uint8_t*>(v.data) +
                                                  std::ptrdiff_t(r) * v.stride() +
                                                  std::ptrdiff_t(x0) * nc * std::ptrdiff_t(v.sampleBytes());
                            // N photos are N streams, more than the hardware prefetcher follows.
                            for (std::ptrdiff_t b = 0; b < blockBytes; b += 64)
                                __builtin_prefetch(src[std::size_t(j)] + 2 * blockBytes + b);
                        }
                        values = count * nc, pixelStride = nc, channelStride = 1;
                    } else {
                        for (int j = 0; j < m; ++j) {
                            float* base = scratch.data() + std::size_t(j) * nc * kBlock;
                            float* dst[3];
                            for (int c = 0; c < nc; ++c) dst[c] = base + std::size_t(c) * kBlock;
                            converter(views[std::size_t(j)].type)
                                .load(views[std::size_t(j)], int(r), x0, count, dst, true);
                            for (int c = 0; c < nc; ++c) std::fill(dst[c] + count, dst[c] + kBlock, 0.0f);
                            src[std::size_t(j)] = reinterpret_cast<const std::uint8_t*>(base);
                        }
                        values = nc * kBlock, pixelStride = 1, channelStride = kBlock, srcType = SampleType::F32;
                    }
                    for (int j = 0; j < m; ++j)
                        rowSquares[std::size_t(j)] += sumOfSquares(src[std::size_t(j)], srcType, values);
                    for (int g = 0; g < groups; ++g) {
                        const float* wg = w.data() + std::size_t(g) * m * kKernelTerms;
                        const bool three = terms - g * kKernelTerms <= 3;  // order 3's last group: 9 = 6 + 3
                        if (srcType == SampleType::U8)
                            (three ? kernels.accumulateThree.u8 : kernels.accumulateU8)(src.data(), m, wg, values,
                                                                                        acc.data());
                        else if (srcType == SampleType::U16)
                            (three ? kernels.accumulateThree.u16 : kernels.accumulateU16)(src.data(), m, wg, values,
                                                                                          acc.data());
                        else
                            (three ? kernels.accumulateThree.f32 : kernels.accumulateFloat)(src.data(), m, wg, values,
                                                                                            acc.data());
                        for (int k = 0; k < kKernelTerms && g * kKernelTerms + k < terms; ++k) {
                            const int t = g * kKernelTerms + k;
                            const float* a = acc.data() + std::size_t(k) * kValues;
                            for (int c = 0; c < nc; ++c) {
                                const int band = nc == 3 && bgr && direct ? 2 - c : c;
                                store(band * terms + t, x0, count, a + c * channelStride, pixelStride);
                            }
                            if (nc == 1)
                                for (int band = 1; band < 3; ++band) store(band * terms + t, x0, count, a, pixelStride);
                        }
                    }
                }
                for (int j = 0; j < m; ++j)
                    squares[std::size_t(images[std::size_t(j)]) * height + std::size_t(y0 + r)] =
                        rowSquares[std::size_t(j)] * squareScale[std::size_t(j)];
                if (stage) closeRow(y, stage);
            }
        });
    }

    // Near lights: photo `index`'s lamp has its own direction and (d/d₀)² correction at every
    // pixel (NearGeometry, as in the PTM fitter), so each corrected sample enters b with its own
    // basis row, and Σ|I|² counts the corrected samples (the values the fit approximates).
    void accumulateNear(const ImageView& v, int index, int y0) {
        const float gain = opt.gains[std::size_t(index)];
        detail::parallelFor(v.height, rowGrain(width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            RowReader reader(opt.linearize);
            std::vector<float> buf(std::size_t(3) * width);
            float* dst[3] = {buf.data(), buf.data() + width, buf.data() + 2 * width};
            for (std::int64_t r = r0; r < r1; ++r) {
                const int y = y0 + int(r);
                reader.load(v, int(r), gain, dst);
                double rowSquares = 0;
                for (int x = 0; x < width; ++x) {
                    Vec3 l;
                    double correction;
                    near->light(index, x + 0.5, y + 0.5, l, correction);
                    const auto h = hshBasis(l);
                    const std::size_t p = std::size_t(y) * width + std::size_t(x);
                    for (int c = 0; c < 3; ++c) {
                        const double s = double(dst[c][x]) * correction;
                        rowSquares += s * s;
                        for (int t = 0; t < terms; ++t) sum(p, c, t) += float(double(h[std::size_t(t)]) * s);
                    }
                }
                squares[std::size_t(index) * height + std::size_t(y)] = rowSquares;
            }
        });
    }

    void add(int index, const ImageView& v, int y0) {
        if (trimmed()) throw Error("a trimmed fit needs all samples of a pixel at once: use HshFitter::addAll");
        checkRows(index, n, y0, v.height, height);
        prepare(v, index, v.height);
        markRows(index, y0, v.height);
        if (v.height > 0 && near)
            accumulateNear(v, index, y0);
        else if (v.height > 0)
            accumulate({&v, 1}, {&index, 1}, y0);
    }

    void addAll(std::span<const ImageView> views, int y0) {
        if (int(views.size()) != n)
            throw Error("addAll got " + std::to_string(views.size()) + " images for " + std::to_string(n) + " lights");
        const int rows = views[0].height;
        for (int i = 0; i < n; ++i) checkRows(i, n, y0, rows, height), prepare(views[std::size_t(i)], i, rows);
        for (int i = 0; i < n; ++i) markRows(i, y0, rows);
        if (rows == 0) return;
        if (near) {
            for (int i = 0; i < n; ++i) accumulateNear(views[std::size_t(i)], i, y0);
            return;
        }
        if (!trimmed()) {
            std::vector<int> images(static_cast<std::size_t>(n));
            std::iota(images.begin(), images.end(), 0);
            accumulate(views, images, y0);
            return;
        }
        detail::parallelFor(rows, rowGrain(width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            RowReader reader(opt.linearize);
            std::vector<float> buf(std::size_t(3) * n * width);  // [image][band][x]
            std::vector<float> lum(static_cast<std::size_t>(n));
            std::vector<int> order(static_cast<std::size_t>(n));
            std::vector<float> local;
            const std::vector<double>& weights = accumulationDesign();
            for (std::int64_t r = r0; r < r1; ++r) {
                float* stage = stageFor(std::size_t(y0 + r), local);
                for (int i = 0; i < n; ++i) {
                    float* base = buf.data() + std::size_t(3 * i) * width;
                    float* dst[3] = {base, base + width, base + 2 * width};
                    reader.load(views[std::size_t(i)], int(r), opt.gains[std::size_t(i)], dst);
                }
                const std::size_t row = std::size_t(y0 + r) * width;
                double rowSquares = 0;
                for (int x = 0; x < width; ++x) {
                    auto sample = [&](int i, int c) { return buf[(std::size_t(3 * i + c)) * width + x]; };
                    for (int i = 0; i < n; ++i) lum[std::size_t(i)] = sample(i, 0) + sample(i, 1) + sample(i, 2);
                    std::iota(order.begin(), order.end(), 0);
                    // Stable by index on ties, so the kept set is deterministic.
                    std::stable_sort(order.begin(), order.end(),
                                     [&](int a, int b) { return lum[std::size_t(a)] < lum[std::size_t(b)]; });
                    std::uint64_t* bits = kept.data() + (row + x) * std::size_t(words);
                    for (int j = opt.trimDark; j < n - opt.trimBright; ++j) {
                        const int i = order[std::size_t(j)];
                        bits[i / 64] |= std::uint64_t(1) << (i % 64);
                        const double* a = weights.data() + std::size_t(i) * terms;
                        for (int c = 0; c < 3; ++c) {
                            const float v = sample(i, c);
                            for (int t = 0; t < terms; ++t)
                                planeRow(stage, c * terms + t, std::size_t(y0 + r))[x] += float(a[t]) * v;
                            rowSquares += double(v) * v;
                        }
                    }
                }
                squares[std::size_t(y0 + r)] = rowSquares;
                closeRow(std::size_t(y0 + r), stage);
            }
        });
    }

    // ---- design: the normal matrix of a pixel ----

    // AᵀA over the samples pixel p used: `all` itself for untrimmed fits, else built in `local`
    // (near lights: from the basis rows of the directions seen from the pixel's centre).
    const MatK& gramOf(std::size_t p, const MatK& all, MatK& local) const {
        if (sharedGram()) return all;
        MatK& g = local;
        g = MatK{};
        g.size = terms;
        if (near) {
            const double x = double(p % std::size_t(width)) + 0.5, y = double(p / std::size_t(width)) + 0.5;
            for (int i = 0; i < n; ++i) {
                Vec3 l;
                double correction;
                near->light(i, x, y, l, correction);
                const auto h = hshBasis(l);
                double row[kMaxTerms];
                for (int t = 0; t < terms; ++t) row[t] = h[std::size_t(t)];
                g.addOuter(row);
            }
            return g;
        }
        const std::uint64_t* bits = kept.data() + p * std::size_t(words);
        for (int i = 0; i < n; ++i)
            if (bits[i / 64] >> (i % 64) & 1) g.addOuter(design.data() + std::size_t(i) * terms);
        return g;
    }

    // The regularised normal matrix AᵀA + ridge·mean(diag)·D, D = identity but for H0.
    MatK regularised(const MatK& g, double ridge) const {
        MatK m = g;
        const double mu = g.trace() / terms;
        for (int t = 0; t < terms; ++t) m(t, t) += mu * (kJitter + (t > 0 ? ridge : 0.0));
        return m;
    }

    // One pixel's statistics: b (3 bands × terms, band-major) and its normal matrix.
    struct Pixel {
        double b[3 * kMaxTerms];
        const MatK* gram;
        MatK own;  // trimmed fits
    };
    static_assert(sizeof(Pixel) % sizeof(double) == 0, "loadAndSolve strides over Pixel::b in doubles");
    void load(std::size_t p, const MatK& shared, Pixel& px) const {
        const std::size_t P = pixels();
        if (compact) {
            for (int band = 0; band < 3; ++band) {
                double u[kMaxTerms];
                for (int k = 0; k < terms; ++k) u[k] = packed[std::size_t(band * terms + k) * P + p] * unit;
                for (int t = 0; t < terms; ++t) {  // b = L·u
                    double s = 0;
                    for (int k = 0; k <= t; ++k) s += cholesky(t, k) * u[k];
                    px.b[band * terms + t] = s;
                }
            }
        } else {
            for (int band = 0; band < 3; ++band)
                for (int t = 0; t < terms; ++t) px.b[band * terms + t] = sums[std::size_t(band * terms + t) * P + p];
        }
        px.gram = &gramOf(p, shared, px.own);
    }

    // Coefficients (3 bands × terms, band-major) of a pixel for each ridge (inverse per ridge for
    // untrimmed fits, where the matrix is shared).
    struct Solver {
        const Impl& im;
        MatK gram;
        std::vector<MatK> inverses;  // untrimmed
        Solver(const Impl& impl, const std::vector<double>& ridges) : im(impl) {
            gram.size = im.terms;
            for (int i = 0; i < im.n; ++i) gram.addOuter(im.design.data() + std::size_t(i) * im.terms);
            if (im.sharedGram())
                for (double r : ridges) inverses.push_back(im.regularised(gram, r).inverse());
        }
        void solve(const Pixel& px, int ridgeIndex, double ridge, double* out) const {
            if (im.sharedGram()) return solveWith(inverses[std::size_t(ridgeIndex)], px, out);
            solveWith(im.regularised(*px.gram, ridge).inverse(), px, out);
        }
        void solveWith(const MatK& inv, const Pixel& px, double* out) const {
            for (int c = 0; c < 3; ++c) inv.apply(px.b + c * im.terms, out + c * im.terms);
        }
        // For a shared normal matrix: the error of the ridge fit c = M·b is bᵀ(MGM − 2M)b
        // (but for Σ|I|²), so the error summed over pixels is this matrix's inner product with
        // Σ b·bᵀ, the second moment of the sums.
        MatK errorForm(int ridgeIndex) const {
            const MatK& m = inverses[std::size_t(ridgeIndex)];
            const int T = im.terms;
            MatK gm, form;
            gm.size = form.size = T;
            for (int i = 0; i < T; ++i)
                for (int j = 0; j < T; ++j) {
                    double s = 0;
                    for (int k = 0; k < T; ++k) s += gram(i, k) * m(k, j);
                    gm(i, j) = s;
                }
            for (int i = 0; i < T; ++i)
                for (int j = 0; j < T; ++j) {
                    double s = 0;
                    for (int k = 0; k < T; ++k) s += m(i, k) * gm(k, j);
                    form(i, j) = s - 2 * m(i, j);
                }
            return form;
        }
    };

    // The solve of one band of pixels [p0, p0 + count) of a compact fit with a shared matrix
    // (planes: its term planes' storage); b and c pixel-major as loadAndSolve gives them.
    // steps: planes of planeSize values (the sums, or the sample's gathered from them).
    detail::HshSolveRun solveRunOf(int band, std::size_t p0, int count, const Solver& solver, std::size_t ridgeIndex,
                                   const std::int16_t** planes, double* b, double* c, double* stepMoments,
                                   const std::int16_t* steps = nullptr, std::size_t planeSize = 0) const {
        if (!steps) steps = packed.data(), planeSize = pixels();
        for (int k = 0; k < terms; ++k) planes[k] = steps + std::size_t(band * terms + k) * planeSize + p0;
        return {terms,
                count,
                planes,
                unit,
                cholesky.a.data(),
                solver.inverses[ridgeIndex].a.data(),
                b,
                c,
                sizeof(Pixel) / sizeof(double),
                std::size_t(3 * terms),
                stepMoments};
    }

    // Pixels [p0, p0 + count), count ≤ kRun: their statistics (px) and coefficients at ridge
    // `ridgeIndex` (3·terms per pixel in c), as load() and Solver::solve give them. A compact fit
    // with a shared matrix computes them plane by plane across the pixels (the kernel solveRun:
    // the same products summed in the same order, so the same values, in vector loops).
    void loadAndSolve(std::size_t p0, int count, const Solver& solver, std::size_t ridgeIndex, double ridge, Pixel* px,
                      double* c) const {
        if (!compact || !sharedGram()) {
            for (int q = 0; q < count; ++q) {
                load(p0 + std::size_t(q), solver.gram, px[q]);
                solver.solve(px[q], int(ridgeIndex), ridge, c + std::size_t(q) * 3 * terms);
            }
            return;
        }
        const int T = terms;
        for (int band = 0; band < 3; ++band) {
            const std::int16_t* planes[kMaxTerms];
            detail::hshKernels().solveRun(
                solveRunOf(band, p0, count, solver, ridgeIndex, planes, px[0].b + band * T, c + band * T, nullptr));
        }
        for (int q = 0; q < count; ++q) px[q].gram = &solver.gram;
    }

    // moment += b·bᵀ over the three bands (the upper triangle).
    template <int N>
    static void addMoment(const double* b, MatK& moment) {
        for (int band = 0; band < 3; ++band)
            for (int i = 0; i < N; ++i)
                for (int j = i; j < N; ++j) moment.a[std::size_t(i * N + j)] += b[band * N + i] * b[band * N + j];
    }

    // Pixels [r0, r0 + count) of a compact fit with a shared matrix solved and quantised by the
    // kernel, band by band, their bytes (3·terms each) to `bytes`; returns their error summed in
    // pixel order. steps, planeSize: as solveRunOf.
    double solveAndQuantise(std::size_t r0, int count, const Solver& solver, std::size_t ridgeIndex,
                            const detail::HshGrid& lanes, std::uint8_t* bytes, const std::int16_t* steps = nullptr,
                            std::size_t planeSize = 0) const {
        double errors[kRun] = {};
        for (int band = 0; band < 3; ++band) {
            const std::int16_t* planes[kMaxTerms];
            detail::hshKernels().solveQuantiseRun(
                solveRunOf(band, r0, count, solver, ridgeIndex, planes, nullptr, nullptr, nullptr, steps, planeSize),
                lanes, band, bytes, std::size_t(3 * terms), errors);
        }
        double e = 0;
        for (int q = 0; q < count; ++q) e += errors[q];
        return e;
    }

    // Compact sums: Σ b·bᵀ from `su`, the integer moment Σ u·uᵀ of the steps u (b = unit·L·u)
    // that solveRun sums (upper triangle): whole numbers below 2⁵³ per chunk, so exact in any
    // order.
    MatK momentOfSteps(MatK su) const {
        const int T = terms;
        for (int i = 0; i < T; ++i)
            for (int j = 0; j < i; ++j) su(i, j) = su(j, i);
        MatK m;  // unit²·L·Su·Lᵀ, upper triangle as addMoment leaves it
        m.size = T;
        for (int i = 0; i < T; ++i)
            for (int j = i; j < T; ++j) {
                double s = 0;
                for (int k = 0; k <= i; ++k)
                    for (int l = 0; l <= j; ++l) s += cholesky(i, k) * su(k, l) * cholesky(j, l);
                m(i, j) = s * unit * unit;
            }
        return m;
    }

    // Squared error at the pixel's samples of coefficients c (3 × terms) but for Σ|I|²:
    // cᵀGc − 2cᵀb per band.
    double error(const Pixel& px, const double* c) const {
        double e = 0;
        for (int band = 0; band < 3; ++band) {
            const double* x = c + band * terms;
            double gx[kMaxTerms], quad = 0, cb = 0;
            px.gram->apply(x, gx);
            for (int t = 0; t < terms; ++t) quad += x[t] * gx[t], cb += x[t] * px.b[band * terms + t];
            e += quad - 2 * cb;
        }
        return e;
    }

    // Per term [lo, hi] of `values` (term-major blocks of `count` values each) with a fraction
    // `clip` left out at each end; the terms side by side.
    static void ranges(const std::vector<float>& values, std::size_t count, int terms, double clip,
                       std::vector<float>& scale, std::vector<float>& bias, const Exec& exec) {
        scale.assign(std::size_t(terms), 0.0f), bias.assign(std::size_t(terms), 0.0f);
        detail::parallelFor(terms, 1, exec, [&](std::int64_t t0, std::int64_t t1) {
            for (std::int64_t t = t0; t < t1; ++t) {
                const std::span<const float> term(values.data() + std::size_t(t) * count, count);
                const float vlo = detail::valueAtPosition(term, lowPosition(clip, count));
                const float vhi = detail::valueAtPosition(term, highPosition(clip, count));
                bias[std::size_t(t)] = vlo;
                scale[std::size_t(t)] = std::max(0.0f, vhi - vlo);
            }
        });
    }

    // The byte-grid values (3 × terms) written for the float coefficients c of a pixel: each
    // rounded to the nearest step of its term's grid (scale, bias), then moved by at most one
    // step where that lowers the pixel's error at the input lights (coordinate descent on
    // cᵀGc − 2cᵀb, a few sweeps). Rounding alone ignores that the ill-conditioned terms' errors
    // add up along AᵀA; the one-step bound keeps the result next to the regularised fit.
    // Returns the pixel's squared error at the input lights with the values written, but for
    // Σ|I|²; the bytes go to `bytes` (3 × terms, band-major as the file) unless null.
    // A term grid's 256 values as the file's reader computes them (float), and the factor from
    // a coefficient to its byte position.
    struct Grid {
        std::vector<float> scale, bias;
        std::vector<std::array<double, 256>> value;
        std::vector<double> perUnit;     // 255 / scale, 0 for an empty range
        std::vector<double> biasValues;  // bias in double, for the kernel
        // The kernels' view of the grid with normal matrix `gram`.
        detail::HshGrid lanes(int terms, const double* gram) const {
            return {terms, gram, biasValues.data(), perUnit.data(), scale.data(), bias.data()};
        }
        Grid(std::vector<float> s, std::vector<float> b) : scale(std::move(s)), bias(std::move(b)) {
            for (std::size_t t = 0; t < scale.size(); ++t) {
                auto& v = value.emplace_back();
                for (int k = 0; k < 256; ++k) v[std::size_t(k)] = double(float(k) / 255.0f * scale[t] + bias[t]);
                perUnit.push_back(scale[t] > 0 ? 255.0 / scale[t] : 0.0);
                biasValues.push_back(bias[t]);
            }
        }
    };

    double quantise(const Pixel& px, const double* c, const Grid& grid, std::uint8_t* bytes) const {
        return terms == 9 ? quantiseFixed<9>(px, c, grid, bytes) : quantiseFixed<4>(px, c, grid, bytes);
    }
    template <int T>
    double quantiseFixed(const Pixel& px, const double* c, const Grid& grid, std::uint8_t* bytes) const {
        const MatK& g = *px.gram;
        double error = 0;
        for (int band = 0; band < 3; ++band) {
            const double* b = px.b + band * T;
            int byte[kMaxTerms], rounded[kMaxTerms];
            double x[kMaxTerms], r[kMaxTerms];
            for (int t = 0; t < T; ++t) {
                // The nearest byte, halves up (std::nearbyint is a library call on the portable build).
                const double v = std::clamp(
                    (c[band * T + t] - grid.bias[std::size_t(t)]) * grid.perUnit[std::size_t(t)], 0.0, 255.0);
                rounded[t] = byte[t] = int(v + 0.5);
                x[t] = grid.value[std::size_t(t)][std::size_t(byte[t])];
            }
            g.applyFixed<T>(x, r);  // r = G·x − b, the half-gradient
            for (int t = 0; t < T; ++t) r[t] -= b[t];
            for (int sweep = 0; sweep < 2; ++sweep) {
                bool moved = false;
                for (int t = 0; t < T; ++t) {
                    // Only the step against the gradient can lower the error (G's diagonal is ≥ 0).
                    const int nb = byte[t] + (r[t] > 0 ? -1 : 1);
                    if (nb < 0 || nb > 255 || std::abs(nb - rounded[t]) > 1 || !(grid.perUnit[std::size_t(t)] > 0))
                        continue;
                    const double d = grid.value[std::size_t(t)][std::size_t(nb)] - x[t];
                    if (2 * d * r[t] + d * d * g.a[std::size_t(t * T + t)] >= 0) continue;
                    byte[t] = nb, x[t] += d, moved = true;
                    for (int k = 0; k < T; ++k) r[k] += d * g.a[std::size_t(k * T + t)];
                }
                if (!moved) break;
            }
            // xᵀGx − 2xᵀb with r = Gx − b.
            for (int t = 0; t < T; ++t) error += x[t] * (r[t] - b[t]);
            if (bytes)
                for (int t = 0; t < T; ++t) bytes[band * T + t] = std::uint8_t(byte[t]);
        }
        return error;
    }

    // The written-file error of pixels [begin, end) of `pixels` (their coefficients c), summed in
    // order; bytes of pixel k to bytes(k) unless null. kHshQuantiseLanes at a time where the matrix is shared.
    template <typename PixelAt, typename CoeffsAt, typename BytesAt>
    double quantiseRun(std::int64_t begin, std::int64_t end, const Grid& grid, PixelAt pixelAt, CoeffsAt coeffsAt,
                       BytesAt bytesAt) const {
        double e = 0;
        std::int64_t k = begin;
        if (sharedGram()) {
            const detail::HshGrid shared = grid.lanes(terms, pixelAt(begin).gram->a.data());
            const detail::HshKernels& kernels = detail::hshKernels();
            constexpr int L = detail::kHshQuantiseLanes;
            for (; k + L <= end; k += L) {
                const double* b[L];
                const double* c[L];
                std::uint8_t* bytes[L];
                for (int q = 0; q < L; ++q) b[q] = pixelAt(k + q).b, c[q] = coeffsAt(k + q), bytes[q] = bytesAt(k + q);
                double errors[L];
                kernels.quantiseLanes(shared, b, c, bytes, errors);
                for (double err : errors) e += err;
            }
        }
        for (; k < end; ++k) e += quantise(pixelAt(k), coeffsAt(k), grid, bytesAt(k));
        return e;
    }

    // ---- finish ----

    // The fit: ridge, ranges, then the file's bytes in order, a batch of pixels at a time, to `sink`.
    HshFitSummary finish(const detail::ByteSink& sink) {
        for (int i = 0; i < n; ++i)
            for (int y = 0; y < height; ++y)
                if (!seen[std::size_t(i) * height + y])
                    throw Error("image " + std::to_string(i) + ": row " + std::to_string(y) + " was never added");
        finished = true;
        const std::vector<double> ridges = opt.ridges.empty() ? kDefaultRidges : opt.ridges;
        const Solver solver(*this, ridges);
        const int T = terms, perPixel = 3 * T;
        const std::size_t P = pixels(), step = std::max<std::size_t>(1, P / kSelectionPixels);
        const std::size_t S = (P + step - 1) / step;
        const std::int64_t grain = 1024;
        const std::size_t chunks = std::size_t(detail::chunkCount(std::int64_t(S), grain));

        // Selection on the sample pixels, by the error as written: every ridge at a middle clip
        // fraction, then every clip fraction at the best ridge, then that ridge's neighbours at
        // the best clip (the two interact little; the full grid costs three times as much).
        // Compact sums with a shared matrix: the sample's steps are gathered into planes of S
        // values, which the kernels solve and quantise as they do the image's runs (the same
        // values as the per-pixel path, which the other fits take).
        const bool sampleRuns = compact && sharedGram();
        std::vector<std::int16_t> sampleSteps(sampleRuns ? std::size_t(perPixel) * S : 0);
        std::vector<Pixel> sample(sampleRuns ? 0 : S);
        detail::parallelFor(std::int64_t(S), grain, opt.exec, [&](std::int64_t s0, std::int64_t s1) {
            for (std::int64_t s = s0; s < s1; ++s)
                if (sampleRuns)
                    for (int plane = 0; plane < perPixel; ++plane)
                        sampleSteps[std::size_t(plane) * S + std::size_t(s)] =
                            packed[std::size_t(plane) * P + std::size_t(s) * step];
                else
                    load(std::size_t(s) * step, solver.gram, sample[std::size_t(s)]);
        });
        // Runs of sample pixels [r0, r1) within [s0, s1), for the kernels.
        auto sampleRunsOf = [](std::int64_t s0, std::int64_t s1, auto each) {
            for (std::int64_t r0 = s0; r0 < s1; r0 += kRun) each(r0, int(std::min<std::int64_t>(kRun, s1 - r0)));
        };
        std::vector<double> coeffs(S * std::size_t(perPixel));
        std::vector<float> termMajor(S * 3 * std::size_t(T));
        std::size_t solvedRidge = ridges.size();
        // The sample's coefficients at ridge j, pixel-major (coeffs) and term-major (termMajor).
        auto solveSample = [&](std::size_t j) {
            if (solvedRidge == j) return;
            detail::parallelFor(std::int64_t(S), grain, opt.exec, [&](std::int64_t s0, std::int64_t s1) {
                if (sampleRuns)
                    sampleRunsOf(s0, s1, [&](std::int64_t r0, int count) {
                        const std::int16_t* planes[kMaxTerms];
                        for (int band = 0; band < 3; ++band)
                            detail::hshKernels().solveRun(solveRunOf(
                                band, std::size_t(r0), count, solver, j, planes, nullptr,
                                coeffs.data() + std::size_t(r0) * perPixel + band * T, nullptr, sampleSteps.data(), S));
                    });
                for (std::int64_t s = s0; s < s1; ++s) {
                    double* c = coeffs.data() + std::size_t(s) * perPixel;
                    if (!sampleRuns) solver.solve(sample[std::size_t(s)], int(j), ridges[j], c);
                    for (int band = 0; band < 3; ++band)
                        for (int t = 0; t < T; ++t)
                            termMajor[std::size_t(t) * 3 * S + std::size_t(band) * S + std::size_t(s)] =
                                float(c[band * T + t]);
                }
            });
            solvedRidge = j;
        };
        auto writtenError = [&](std::size_t j, double clip) {
            solveSample(j);
            std::vector<float> scale, bias;
            ranges(termMajor, 3 * S, T, clip, scale, bias, opt.exec);
            const Grid grid(std::move(scale), std::move(bias));
            const detail::HshGrid lanes = grid.lanes(T, solver.gram.a.data());
            std::vector<double> parts(chunks, 0.0);
            detail::parallelFor(std::int64_t(S), grain, opt.exec, [&](std::int64_t s0, std::int64_t s1) {
                if (!sampleRuns) {
                    parts[std::size_t(s0 / grain)] = quantiseRun(
                        s0, s1, grid, [&](std::int64_t k) -> const Pixel& { return sample[std::size_t(k)]; },
                        [&](std::int64_t k) { return coeffs.data() + std::size_t(k) * perPixel; },
                        [](std::int64_t) -> std::uint8_t* { return nullptr; });
                    return;
                }
                double e = 0;
                std::vector<std::uint8_t> bytes(std::size_t(kRun) * perPixel);  // not kept
                sampleRunsOf(s0, s1, [&](std::int64_t r0, int count) {
                    e +=
                        solveAndQuantise(std::size_t(r0), count, solver, j, lanes, bytes.data(), sampleSteps.data(), S);
                });
                parts[std::size_t(s0 / grain)] = e;
            });
            return sumInOrder(parts);
        };
        std::size_t bestRidge = 0;
        double bestClip = kClips[2], bestError = INFINITY;
        for (std::size_t j = 0; j < ridges.size(); ++j)
            if (const double e = writtenError(j, bestClip); e < bestError) bestError = e, bestRidge = j;
        for (double clip : kClips)
            if (clip != kClips[2])
                if (const double e = writtenError(bestRidge, clip); e < bestError) bestError = e, bestClip = clip;
        // The ridges next to the best one again, at the clip chosen.
        const std::size_t centre = bestRidge;
        for (std::size_t j : {centre - 1, centre + 1})
            if (j < ridges.size() && bestClip != kClips[2])
                if (const double e = writtenError(j, bestClip); e < bestError) bestError = e, bestRidge = j;

        // Every pixel at the chosen ridge: each term's range over all pixels and bands (its
        // clipped tails, exact), and the float errors of that fit and of plain least squares.
        // The tails are found among the values beyond thresholds read off the sample at the
        // chosen ridge, at a position where the whole image holds about twice the values the
        // clip needs: the sample's values are the whole image's, so at least as many as the
        // sample has lie beyond; a pass that finds too few (never seen) retries looser.
        const Solver lsSolver(*this, {0.0});
        const std::size_t count = 3 * P, sampleCount = 3 * S;
        const std::size_t low = lowPosition(bestClip, count) + 1, high = count - highPosition(bestClip, count);
        // The thresholds come from S pixels spread over the image, one at a varying place in each
        // step: the selection's every step-th pixel covers only a few columns when the step
        // divides the width (2048 wide: 16 columns), and its tails say little about the image's
        // (a term's threshold then let a sixth of all values through, measured).
        sample = {}, sampleSteps = {}, coeffs = {}, termMajor = {};
        std::vector<std::vector<float>> sampleValues(static_cast<std::size_t>(T), std::vector<float>(sampleCount));
        detail::parallelFor(std::int64_t(S), grain, opt.exec, [&](std::int64_t s0, std::int64_t s1) {
            Pixel px;
            double c[3 * kMaxTerms];
            for (std::int64_t s = s0; s < s1; ++s) {
                const std::size_t at = std::size_t(s) * step + std::size_t(s) * 40503u % step;
                load(std::min(at, P - 1), solver.gram, px);
                solver.solve(px, int(bestRidge), ridges[bestRidge], c);
                for (int band = 0; band < 3; ++band)
                    for (int t = 0; t < T; ++t)
                        sampleValues[std::size_t(t)][std::size_t(band) * S + std::size_t(s)] = float(c[band * T + t]);
            }
        });
        detail::parallelFor(T, 1, opt.exec, [&](std::int64_t t0, std::int64_t t1) {
            for (std::int64_t t = t0; t < t1; ++t)
                std::sort(sampleValues[std::size_t(t)].begin(), sampleValues[std::size_t(t)].end());
        });
        const std::size_t passChunks = std::size_t(detail::chunkCount(std::int64_t(P), kPassGrain));
        std::vector<double> floatParts(passChunks, 0.0), lsParts(passChunks, 0.0);
        std::vector<MatK> moments(sharedGram() ? passChunks : 0);  // Σ b·bᵀ per chunk
        std::vector<float> scale(static_cast<std::size_t>(T)), bias(static_cast<std::size_t>(T));
        for (double margin = 2;; margin *= 8) {
            const bool last = margin > 1e6;
            auto position = [&](std::size_t needed) {
                return std::min(sampleCount - 1,
                                std::size_t(std::ceil(margin * double(needed) * double(S) / double(P))) + 32);
            };
            std::vector<float> below(static_cast<std::size_t>(T)), above(static_cast<std::size_t>(T));
            for (int t = 0; t < T; ++t) {
                const auto& v = sampleValues[std::size_t(t)];
                below[std::size_t(t)] = last ? INFINITY : v[position(low)];
                above[std::size_t(t)] = last ? -INFINITY : v[sampleCount - 1 - position(high)];
            }
            // The thresholds of each of a pixel's values (band-major, term i mod T).
            std::vector<float> belowAll(static_cast<std::size_t>(perPixel)), aboveAll(belowAll.size());
            for (std::size_t i = 0; i < belowAll.size(); ++i)
                belowAll[i] = below[i % std::size_t(T)], aboveAll[i] = above[i % std::size_t(T)];
            const detail::HshKernels& kernels = detail::hshKernels();
            // Values strictly beyond each threshold, and how many equal it (a flat background
            // puts many pixels on one value: counted, not collected).
            std::vector<std::vector<float>> lows(static_cast<std::size_t>(T)), highs(static_cast<std::size_t>(T));
            std::vector<std::size_t> atLow(static_cast<std::size_t>(T), 0), atHigh(static_cast<std::size_t>(T), 0);
            std::mutex tailsMutex;
            const bool firstPass = margin == 2;
            detail::parallelFor(std::int64_t(P), kPassGrain, opt.exec, [&](std::int64_t p0, std::int64_t p1) {
                std::vector<std::vector<float>> localLows(static_cast<std::size_t>(T)),
                    localHighs(static_cast<std::size_t>(T));
                std::vector<std::size_t> localAtLow(static_cast<std::size_t>(T), 0),
                    localAtHigh(static_cast<std::size_t>(T), 0);
                // Pixels' statistics are needed only for float or per-pixel sums; without them a
                // run is solved and tested plane by plane.
                const bool coefficientsOnly = compact && sharedGram();
                std::vector<Pixel> run(coefficientsOnly ? 0 : kRun);
                std::vector<double> coeffs(std::size_t(kRun) * perPixel);
                MatK moment, stepSums;
                moment.size = stepSums.size = T;
                double ls[3 * kMaxTerms], ef = 0, el = 0;
                // Values on a threshold, per band and term (per term: the runs' kernel).
                std::vector<std::uint32_t> atLowAll(belowAll.size(), 0), atHighAll(belowAll.size(), 0);
                auto collect = [&](int t, float v) {  // a value beyond a threshold
                    if (v < below[std::size_t(t)]) localLows[std::size_t(t)].push_back(v);
                    if (v > above[std::size_t(t)]) localHighs[std::size_t(t)].push_back(v);
                };
                for (std::int64_t r0 = p0; coefficientsOnly && r0 < p1; r0 += kRun) {
                    // One kernel per band: solve, count the values on a threshold, mark the pixels
                    // holding one beyond; those alone are read value by value.
                    const int count = int(std::min<std::int64_t>(kRun, p1 - r0));
                    std::uint64_t beyond = 0;
                    for (int band = 0; band < 3; ++band) {
                        const std::int16_t* planes[kMaxTerms];
                        beyond |=
                            kernels.solveTailsRun(solveRunOf(band, std::size_t(r0), count, solver, bestRidge, planes,
                                                             nullptr, nullptr, firstPass ? stepSums.a.data() : nullptr),
                                                  below.data(), above.data(), atLowAll.data(), atHighAll.data(),
                                                  coeffs.data() + std::size_t(band * T) * kRun);
                    }
                    for (; beyond; beyond &= beyond - 1) {
                        const int q = __builtin_ctzll(beyond);
                        for (int band = 0; band < 3; ++band)
                            for (int t = 0; t < T; ++t)
                                collect(t, float(coeffs[(std::size_t(band * T + t)) * kRun + std::size_t(q)]));
                    }
                }
                for (std::int64_t p = p0; !coefficientsOnly && p < p1; ++p) {
                    const std::size_t k = std::size_t((p - p0) % kRun);
                    if (k == 0)
                        loadAndSolve(std::size_t(p), int(std::min<std::int64_t>(kRun, p1 - p)), solver, bestRidge,
                                     ridges[bestRidge], run.data(), coeffs.data());
                    const Pixel& px = run[k];
                    const double* c = coeffs.data() + k * std::size_t(perPixel);
                    if (firstPass && !sharedGram()) {
                        lsSolver.solve(px, 0, 0.0, ls);
                        ef += error(px, c), el += error(px, ls);
                    } else if (firstPass && !compact) {
                        if (T == 9)
                            addMoment<9>(px.b, moment);
                        else
                            addMoment<4>(px.b, moment);
                    }
                    // Most pixels have no value beyond: one test of all of a pixel's values first.
                    if (!kernels.tailTest(c, belowAll.data(), aboveAll.data(), std::size_t(perPixel), atLowAll.data(),
                                          atHighAll.data()))
                        continue;
                    for (int i = 0; i < perPixel; ++i) collect(i % T, float(c[i]));
                }
                if (firstPass) {
                    if (sharedGram() && compact) moment = momentOfSteps(stepSums);
                    if (sharedGram()) moments[std::size_t(p0 / kPassGrain)] = moment;
                    floatParts[std::size_t(p0 / kPassGrain)] = ef, lsParts[std::size_t(p0 / kPassGrain)] = el;
                }
                for (std::size_t i = 0; i < atLowAll.size(); ++i)
                    localAtLow[i % std::size_t(T)] += atLowAll[i], localAtHigh[i % std::size_t(T)] += atHighAll[i];
                const std::lock_guard lock(tailsMutex);
                for (int t = 0; t < T; ++t) {
                    atLow[std::size_t(t)] += localAtLow[std::size_t(t)],
                        atHigh[std::size_t(t)] += localAtHigh[std::size_t(t)];
                    lows[std::size_t(t)].insert(lows[std::size_t(t)].end(), localLows[std::size_t(t)].begin(),
                                                localLows[std::size_t(t)].end());
                    highs[std::size_t(t)].insert(highs[std::size_t(t)].end(), localHighs[std::size_t(t)].begin(),
                                                 localHighs[std::size_t(t)].end());
                }
            });
            bool enough = true;
            for (int t = 0; t < T; ++t)
                enough = enough && lows[std::size_t(t)].size() + atLow[std::size_t(t)] >= low &&
                         highs[std::size_t(t)].size() + atHigh[std::size_t(t)] >= high;
            if (!enough && !last) continue;
            // The low-th smallest and high-th largest (the threshold itself when the values
            // strictly beyond are fewer): the same whatever order the chunks came in.
            for (int t = 0; t < T; ++t) {
                auto& lo = lows[std::size_t(t)];
                auto& hi = highs[std::size_t(t)];
                float vlo = below[std::size_t(t)], vhi = above[std::size_t(t)];
                if (lo.size() >= low)
                    std::nth_element(lo.begin(), lo.begin() + std::ptrdiff_t(low - 1), lo.end()), vlo = lo[low - 1];
                if (hi.size() >= high)
                    std::nth_element(hi.begin(), hi.begin() + std::ptrdiff_t(high - 1), hi.end(), std::greater<>()),
                        vhi = hi[high - 1];
                bias[std::size_t(t)] = vlo;
                scale[std::size_t(t)] = std::max(0.0f, vhi - vlo);
            }
            break;
        }
        if (sharedGram()) {
            const MatK floatForm = solver.errorForm(int(bestRidge)), lsForm = lsSolver.errorForm(0);
            for (std::size_t k = 0; k < passChunks; ++k) {
                double ef = 0, el = 0;
                for (int i = 0; i < T; ++i)
                    for (int j = i; j < T; ++j) {
                        const double w = (i == j ? 1 : 2) * moments[k](i, j);
                        ef += w * floatForm(i, j), el += w * lsForm(i, j);
                    }
                floatParts[k] = ef, lsParts[k] = el;
            }
        }

        // Each pixel onto the grid (quantise), its bytes straight into the file, a batch of
        // chunks at a time (the chunks the same whatever the batches: batches are whole chunks).
        sink(detail::rtiPrefix(width, height, 3, T, scale, bias));
        const Grid grid(std::move(scale), std::move(bias));
        const detail::HshGrid lanes = grid.lanes(T, solver.gram.a.data());
        std::vector<double> writtenParts(passChunks, 0.0);
        constexpr std::int64_t kBatch = 16 * kPassGrain;
        // Two batches: the file takes one (on its own thread) while the next is computed.
        std::array<std::vector<std::uint8_t>, 2> batches;
        std::future<void> writing;
        for (std::int64_t b0 = 0; b0 < std::int64_t(P); b0 += kBatch) {
            const std::int64_t b1 = std::min(std::int64_t(P), b0 + kBatch);
            auto& batch = batches[std::size_t(b0 / kBatch % 2)];
            batch.resize(std::size_t(b1 - b0) * std::size_t(perPixel));
            detail::parallelFor(b1 - b0, kPassGrain, opt.exec, [&](std::int64_t q0, std::int64_t q1) {
                const std::int64_t p0 = b0 + q0, p1 = b0 + q1;
                std::vector<Pixel> px(kRun);
                std::vector<double> c(std::size_t(kRun) * perPixel);
                double e = 0;
                for (std::int64_t r0 = p0; r0 < p1; r0 += kRun) {
                    const std::int64_t r1 = std::min(p1, r0 + kRun);
                    if (compact && sharedGram()) {  // solved and quantised in one kernel, plane by plane
                        e += solveAndQuantise(std::size_t(r0), int(r1 - r0), solver, bestRidge, lanes,
                                              batch.data() + std::size_t(r0 - b0) * perPixel);
                        continue;
                    }
                    loadAndSolve(std::size_t(r0), int(r1 - r0), solver, bestRidge, ridges[bestRidge], px.data(),
                                 c.data());
                    e += quantiseRun(
                        r0, r1, grid, [&](std::int64_t k) -> const Pixel& { return px[std::size_t(k - r0)]; },
                        [&](std::int64_t k) { return c.data() + std::size_t(k - r0) * perPixel; },
                        [&](std::int64_t k) { return batch.data() + std::size_t(k - b0) * perPixel; });
                }
                writtenParts[std::size_t(p0 / kPassGrain)] = e;
            });
            if (writing.valid()) writing.get();  // in order, and its errors here
            writing = std::async(std::launch::async, [&sink, &batch] { sink(batch); });
        }
        if (writing.valid()) writing.get();
        const double squareSum = sumInOrder(squares);
        const double samples = double(P) * 3 * (n - opt.trimDark - opt.trimBright);
        auto rmse = [&](const std::vector<double>& parts) {
            return std::sqrt(std::max(0.0, sumInOrder(parts) + squareSum) / samples);
        };
        HshFitSummary out;
        out.ridge = ridges[bestRidge];
        out.clip = bestClip;
        out.writtenRmse = rmse(writtenParts);
        out.floatRmse = rmse(floatParts);
        out.leastSquaresRmse = rmse(lsParts);
        sums = {}, packed = {}, kept = {};
        return out;
    }
};

HshFitter::HshFitter(int width, int height, std::span<const Vec3> lights, HshFitParams options) : impl_(nullptr) {
    detail::checkFitSize(width, height);
    auto impl = std::make_unique<Impl>();
    impl->terms = termsOfOrder(options.order);
    const std::vector<Vec3> checked = checkLights(lights);
    impl->n = int(checked.size());
    const int n = impl->n;
    if (options.trimDark < 0 || options.trimBright < 0 || n - options.trimDark - options.trimBright < impl->terms)
        throw Error("trimming " + std::to_string(options.trimDark) + " dark and " + std::to_string(options.trimBright) +
                        " bright samples of " + std::to_string(n) + " leaves fewer than the " +
                        std::to_string(impl->terms) + " HSH terms",
                    {}, "trim");
    options.gains = detail::checkedGains(std::move(options.gains), n);
    for (double r : options.ridges)
        if (!(r >= 0) || !std::isfinite(r)) throw Error("ridge strengths must be finite and >= 0", {}, "ridge");
    impl->width = width, impl->height = height;
    impl->opt = std::move(options);
    std::vector<Vec3> directions = checked;
    if (impl->opt.nearLights) {
        if (impl->trimmed()) throw Error("trimmed fits with near lights are not available", {}, "trim");
        checkNearLights(*impl->opt.nearLights, std::size_t(n), width, height);
        impl->near.emplace(*impl->opt.nearLights, width, height);
        directions = checkLights(nearLightDirections(*impl->opt.nearLights));
    }
    impl->design = hshDesign(directions, impl->terms);
    if (!impl->near) impl->chooseCompactForm();
    impl->rowPhotos.assign(std::size_t(height), 0);
    impl->words = (n + 63) / 64;
    impl->seen.assign(std::size_t(n) * height, 0);
    impl->squares.assign(std::size_t(n) * height, 0.0);
    impl_ = std::move(impl);
}

HshFitter::~HshFitter() = default;
HshFitter::HshFitter(HshFitter&&) noexcept = default;
HshFitter& HshFitter::operator=(HshFitter&&) noexcept = default;
int HshFitter::width() const noexcept { return impl_->width; }
int HshFitter::height() const noexcept { return impl_->height; }
int HshFitter::terms() const noexcept { return impl_->terms; }

void HshFitter::add(int index, const ImageView& rows, int y0) {
    if (!impl_ || impl_->finished) throw Error("HshFitter::add after finish()");
    impl_->add(index, rows, y0);
}
void HshFitter::addAll(std::span<const ImageView> views, int y0) {
    if (!impl_ || impl_->finished) throw Error("HshFitter::addAll after finish()");
    impl_->addAll(views, y0);
}
HshFitFile HshFitter::finishFile() {
    if (!impl_ || impl_->finished) throw Error("HshFitter::finish called twice");
    HshFitFile out;
    out.summary = impl_->finish([&](std::span<const std::uint8_t> bytes) {
        if (out.bytes.empty()) out.bytes.reserve(bytes.size() + impl_->pixels() * 3 * std::size_t(impl_->terms));
        out.bytes.insert(out.bytes.end(), bytes.begin(), bytes.end());
    });
    return out;
}
HshFitSummary HshFitter::finishFile(const std::string& path) {
    if (!impl_ || impl_->finished) throw Error("HshFitter::finish called twice");
    HshFitSummary summary;
    detail::writeFileAtomically(path, [&](const detail::ByteSink& sink) { summary = impl_->finish(sink); });
    return summary;
}
HshFit HshFitter::finish() {
    HshFitFile file = finishFile();
    HshFit out;
    out.rti = decodeRti(file.bytes, "<fitted .rti>");
    out.summary = file.summary;
    return out;
}

HshFit fitHsh(std::span<const ImageView> images, std::span<const Vec3> lights, const HshFitParams& options) {
    if (images.size() != lights.size())
        throw Error(std::to_string(images.size()) + " images for " + std::to_string(lights.size()) + " lights");
    if (images.empty()) throw Error("no images to fit");
    HshFitter f(images[0].width, images[0].height, lights, options);
    f.addAll(images, 0);
    return f.finish();
}

struct HshEvaluator::Impl {
    const Rti& rti;
    HshFitParams opt;
    std::vector<std::array<float, 9>> basis;  // per light
    std::vector<double> rowSse;               // N × height
    std::vector<float> errorSum;              // per pixel, if asked
    std::vector<std::uint8_t> seen;
};

HshEvaluator::HshEvaluator(const Rti& rti, std::span<const Vec3> lights, const HshFitParams& options, bool errorImage)
    : impl_(nullptr) {
    if (rti.bands != 3 || rti.pixelCount() == 0 || rti.coeffs.size() != rti.pixelCount() * 3 * std::size_t(rti.terms))
        throw Error("HshEvaluator: not a valid HSH image");
    const std::vector<Vec3> checked = checkLights(lights);
    if (!options.gains.empty() && options.gains.size() != checked.size())
        throw Error(std::to_string(options.gains.size()) + " gains for " + std::to_string(checked.size()) + " images",
                    {}, "gains");
    auto impl = std::make_unique<Impl>(Impl{rti, options, {}, {}, {}, {}});
    if (impl->opt.gains.empty()) impl->opt.gains.assign(checked.size(), 1.0f);
    for (const auto& l : checked) impl->basis.push_back(hshBasis(l));
    impl->rowSse.assign(checked.size() * std::size_t(rti.height), 0.0);
    impl->seen.assign(checked.size() * std::size_t(rti.height), 0);
    if (errorImage) impl->errorSum.assign(rti.pixelCount(), 0.0f);
    impl_ = std::move(impl);
}
HshEvaluator::~HshEvaluator() = default;

void HshEvaluator::add(int index, const ImageView& v, int y0) {
    auto& im = *impl_;
    const Rti& rti = im.rti;
    const int n = int(im.basis.size()), w = rti.width;
    checkRows(index, n, y0, v.height, rti.height);
    detail::checkView(v, w, v.height, "image " + std::to_string(index));
    detail::markRows(im.seen, rti.height, index, y0, v.height);
    const auto& h = im.basis[std::size_t(index)];
    detail::parallelFor(v.height, rowGrain(w), im.opt.exec, [&](std::int64_t r0, std::int64_t r1) {
        RowReader reader(im.opt.linearize);
        std::vector<float> buf(std::size_t(3) * w);
        float* dst[3] = {buf.data(), buf.data() + w, buf.data() + 2 * w};
        for (std::int64_t r = r0; r < r1; ++r) {
            const int y = y0 + int(r);
            reader.load(v, int(r), im.opt.gains[std::size_t(index)], dst);
            double sse = 0;
            for (int x = 0; x < w; ++x) {
                const std::size_t p = std::size_t(y) * w + x;
                double pixel = 0;
                for (int b = 0; b < 3; ++b) {
                    float relit = 0;
                    for (int t = 0; t < rti.terms; ++t) relit += rti.plane(b, t)[p] * h[std::size_t(t)];
                    const double e = double(std::clamp(relit, 0.0f, 1.0f)) - dst[b][x];
                    pixel += e * e;
                }
                sse += pixel;
                if (!im.errorSum.empty()) im.errorSum[p] += float(pixel);
            }
            im.rowSse[std::size_t(index) * rti.height + y] = sse;
        }
    });
}

FitReport HshEvaluator::report() const {
    const auto& im = *impl_;
    const int n = int(im.basis.size()), hgt = im.rti.height;
    for (std::size_t k = 0; k < im.seen.size(); ++k)
        if (!im.seen[k])
            throw Error("image " + std::to_string(k / hgt) + ": row " + std::to_string(k % hgt) +
                        " was never evaluated");
    FitReport r;
    r.width = im.rti.width, r.height = hgt;
    const double perImage = double(im.rti.pixelCount()) * 3;
    double total = 0;
    for (int i = 0; i < n; ++i) {
        double s = 0;
        for (int y = 0; y < hgt; ++y) s += im.rowSse[std::size_t(i) * hgt + y];
        r.imageRmse.push_back(std::sqrt(s / perImage));
        total += s;
    }
    r.rmse = std::sqrt(total / (perImage * n));
    for (float e : im.errorSum) r.errorImage.push_back(std::sqrt(e / float(3 * n)));
    return r;
}

}  // namespace ptm
