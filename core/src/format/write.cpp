// SPDX-License-Identifier: Apache-2.0
// .ptm writing: scale/bias choice, quantisation, LRGB / RGB / JPEG_LRGB payloads.
#include <algorithm>
#include <charconv>
#include <functional>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <optional>
#include <tuple>

#include "basis/split.hpp"
#include "format/codec.hpp"
#include "format/jpeg_model.hpp"
#include "format/quantise_kernels.hpp"
#include "format/text.hpp"
#include "parallel/parallel.hpp"

namespace ptm {
namespace detail {

ScaleBias chooseScaleBias(double lo, double hi) {
    // Widen to include 0: then bias = -lo/scale lies in 0..255 and never needs clamping
    // (clamping it would shift every value of the plane).
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
    if (!(hi - lo > 0)) return {};  // an all-zero plane: any scale works, keep 1

    // For an integer bias b the smallest scale that maps [lo, hi] into 0..255 is
    // max(-lo / b, hi / (255 - b)); the best b is the floor or the ceiling of the real optimum.
    const auto needed = [&](int b) {
        const double inf = std::numeric_limits<double>::infinity();
        const double below = lo < 0 ? (b > 0 ? -lo / b : inf) : 0.0;
        const double above = hi > 0 ? (b < 255 ? hi / (255 - b) : inf) : 0.0;
        return std::max(below, above);
    };
    const double ideal = 255.0 * -lo / (hi - lo);
    int bias = std::clamp(int(std::floor(ideal)), 0, 255);
    const int other = std::clamp(int(std::ceil(ideal)), 0, 255);
    if (needed(other) < needed(bias)) bias = other;
    const double scale = needed(bias);
    // The scale goes to the file as a float: round up so the range still fits.
    float f = float(scale);
    if (double(f) < scale) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    if (f <= 0) f = std::numeric_limits<float>::denorm_min();
    return {f, bias};
}

void planeRowsToBytes(const Ptm& ptm, int p, ScaleBias sb, int y0, int rows, std::uint8_t* dst,
                      std::size_t pixelStride) {
    const int w = ptm.width();
    const bool colour = isColourPlane(ptm.kind(), p);
    const double factor = colour ? 255.0 : 255.0 / double(sb.scale);
    const double offset = colour ? 0.0 : double(sb.bias);
    const QuantiseKernels& kernels = quantiseKernels();
    for (int y = y0; y < y0 + rows; ++y) {
        const float* src = ptm.plane(p) + std::size_t(y) * w;
        std::uint8_t* row = dst + std::size_t(y0 + rows - 1 - y) * w * pixelStride;  // bottom-up
        kernels.toBytes(src, std::size_t(w), factor, offset, row, pixelStride);
    }
}

void planeToBytes(const Ptm& ptm, int p, ScaleBias sb, std::uint8_t* dst, PlaneLayout layout) {
    planeRowsToBytes(ptm, p, sb, 0, ptm.height(), dst + layout.offset, layout.pixelStride);
}

void appendBaseHeader(const FileInfo& info, int width, int height, std::vector<std::uint8_t>& out) {
    std::string text = info.version + "\n" + fileFormatName(info.format) + "\n" + std::to_string(width) + "\n" +
                       std::to_string(height) + "\n";
    for (int i = 0; i < 6; ++i) {
        char buf[32];
        // Shortest text that parses back to exactly this float.
        const auto res = std::to_chars(buf, buf + sizeof buf, info.scale[i]);
        text.append(buf, res.ptr);
        text += i < 5 ? ' ' : '\n';
    }
    for (int i = 0; i < 6; ++i) text += std::to_string(info.bias[i]) + (i < 5 ? " " : "\n");
    out.insert(out.end(), text.begin(), text.end());
}

namespace {

FileFormat resolveFormat(const Ptm& ptm, const WriteParams& o) {
    const FileFormat f = o.format != FileFormat::Unknown
                             ? o.format
                             : (ptm.kind() == PtmFormat::Lrgb ? FileFormat::Lrgb : FileFormat::Rgb);
    const bool ok =
        ptm.kind() == PtmFormat::Lrgb ? (f == FileFormat::Lrgb || f == FileFormat::JpegLrgb) : f == FileFormat::Rgb;
    if (!ok)
        throw Error(std::string("cannot write ") + (ptm.kind() == PtmFormat::Lrgb ? "an LRGB" : "an RGB") + " PTM as " +
                        fileFormatName(f) +
                        " (writable: LRGB PTMs as PTM_FORMAT_LRGB or PTM_FORMAT_JPEG_LRGB, RGB PTMs as "
                        "PTM_FORMAT_RGB)",
                    {}, "format");
    return f;
}

void checkWriteParams(const Ptm& ptm, FileFormat f, const WriteParams& o) {
    if (ptm.empty()) throw Error("cannot write an empty PTM", {}, "size");
    if (o.version != "PTM_1.0" && o.version != "PTM_1.1" && o.version != "PTM_1.2")
        throw Error("version '" + o.version + "' is not PTM_1.0, PTM_1.1 or PTM_1.2", {}, "version");
    if (f == FileFormat::JpegLrgb) {
        if (o.jpegQuality < 1 || o.jpegQuality > 100)
            throw Error("JPEG quality " + std::to_string(o.jpegQuality) + " is outside 1..100", {}, "JPEG quality");
        if (ptm.width() % 4 != 0)
            throw Error("width " + std::to_string(ptm.width()) +
                            " is not a multiple of 4, which JPEG PTM viewers require; crop or pad the PTM, or "
                            "write PTM_FORMAT_LRGB",
                        {}, "width");
    }
}

}  // namespace

bool readFromFile(const Ptm& ptm) {
    // A PTM that was never read from a file carries the default scale 1, bias 0: no grid.
    return ptm.file.scale != FileInfo{}.scale || ptm.file.bias != FileInfo{}.bias;
}

// Squared error, in file units², of writing the values xs (file units) with sb and reading them
// back (the writer's rounding, the reader's decoding), weighted per value.
double quantisationError(std::span<const float> xs, std::span<const float> weights, ScaleBias sb) {
    return quantiseKernels().quantisationError(xs.data(), weights.data(), xs.size(), sb.scale, sb.bias);
}

// Weighted squared error (file units²) of pixel q of plane p when the reader gets `byte` there.
double byteError(const Ptm& ptm, int p, ScaleBias sb, std::size_t q, std::uint8_t byte, float weight) {
    const double e = (double(ptm.plane(p)[q]) - double(units::coeffFromByte(byte, sb.scale, sb.bias))) * 255.0;
    return double(weight) * e * e;
}

// Index in the file's raster (rows bottom-up) of the Ptm's pixel q.
std::size_t fileIndexOf(const Ptm& ptm, std::size_t q) {
    const std::size_t w = std::size_t(ptm.width());
    return (std::size_t(ptm.height()) - 1 - q / w) * w + q % w;
}

namespace {

// At most this many pixels judge the candidate ranges of a coefficient (a fixed stride, so the
// choice does not depend on the thread count); the full range always stays a candidate.
constexpr std::size_t kJudgedPixels = std::size_t(1) << 18;
// For JPEG files, whose noise blurs the raw optimum, half as many: the range search is the
// writer's largest cost below 1024² (measured on the shared captures: relit error within 1.19x of
// the raw file's, files smaller, against 1.24x at 2^18 and 1.24-1.25x at 2^14-2^16).
constexpr std::size_t kJpegJudgedPixels = std::size_t(1) << 17;

// A value's bits made to order as unsigned integers (-0 and +0 equal).
std::uint32_t orderKey(float v) {
    const float x = v + 0.0f;  // -0 + 0 is +0 (round to nearest), every other value unchanged
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    return bits & 0x80000000u ? ~bits : bits | 0x80000000u;
}

// The indices of xs (finite) in ascending order of value, equal values by index: a stable radix
// sort (4 passes of 8 bits) of orderKey, several times faster than the comparison sort of 64-bit
// (value, index) keys it replaced, with the same order.
std::vector<std::size_t> ascendingOrder(const std::vector<float>& xs) {
    static_assert(3 * kJudgedPixels < (std::uint64_t(1) << 32), "an index must fit 32 bits");
    const std::size_t n = xs.size();
    std::vector<std::uint32_t> keys(n), index(n), keys2(n), index2(n);
    for (std::size_t i = 0; i < n; ++i) keys[i] = orderKey(xs[i]), index[i] = std::uint32_t(i);
    for (int shift = 0; shift < 32; shift += 8) {
        std::size_t start[257] = {};
        for (std::size_t i = 0; i < n; ++i) ++start[(keys[i] >> shift & 0xFFu) + 1];
        for (int b = 0; b < 256; ++b) start[b + 1] += start[b];
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t to = start[keys[i] >> shift & 0xFFu]++;
            keys2[to] = keys[i], index2[to] = index[i];
        }
        keys.swap(keys2), index.swap(index2);
    }
    return std::vector<std::size_t>(index.begin(), index.end());
}

// The clippings the range search tries: shares of the weight clipped at one end.
constexpr double kTails[] = {0.0, 1e-6, 1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2};

// Coordinate descent over the clipping at either end, which trades against the step almost
// separately: consider(l, h) for the full range and each clipped quantile at one end, the other
// end held at the best so far (bestLo, bestHi, which consider updates). lowAt(t) is the value
// below which the share t of the weight lies, highAt(t) the value above which it lies.
template <class LowAt, class HighAt, class Consider>
void clippingDescent(double lo, double hi, const LowAt& lowAt, const HighAt& highAt, const Consider& consider,
                     const double& bestLo, const double& bestHi) {
    for (int round = 0; round < 2; ++round) {
        const double fixedLo = bestLo;
        for (double t : kTails) consider(fixedLo, t == 0 ? hi : highAt(t));
        const double fixedHi = bestHi;
        for (double t : kTails) consider(t == 0 ? lo : lowAt(t), fixedHi);
    }
}

bool sameRange(ScaleBias a, ScaleBias b) { return a.scale == b.scale && a.bias == b.bias; }

// Whether `previous` is a range a file was read with (scale 0: none).
bool isPreviousRange(ScaleBias previous) {
    return std::isfinite(previous.scale) && previous.scale > 0 && previous.bias >= 0 && previous.bias <= 255;
}

// The scale and bias of one coefficient that minimise the written file's error over the judged
// values (file units, weighted by how much the coefficient's error shows when relit). Candidates:
// the full range [lo, hi], the scale and bias the PTM was read with, and ranges that clip weighted quantiles of the
// values at either end; a few outliers that would coarsen every pixel's step are clipped when that lowers the total.
// `noise` adds a byte-level noise of that variance to every value (the JPEG model below; 0 for raw).
// `order` is ascendingOrder(xs).
ScaleBias chooseMinimalError(const std::vector<float>& xs, const std::vector<float>& weights,
                             const std::vector<std::size_t>& order, double lo, double hi, ScaleBias previous,
                             double noise = 0) {
    ScaleBias best = chooseScaleBias(lo, hi);
    if (xs.empty()) return best;
    const double totalWeight = std::accumulate(weights.begin(), weights.end(), 0.0);
    // The coordinate descent below meets the same scale and bias again (a round repeats the
    // previous round's clipping at one end): each is summed over the values once.
    std::vector<std::pair<ScaleBias, double>> seen;
    const auto errorOf = [&](ScaleBias sb) {
        for (const auto& [s, e] : seen)
            if (sameRange(s, sb)) return e;
        const double e = quantisationError(xs, weights, sb) + noise * double(sb.scale) * double(sb.scale) * totalWeight;
        seen.push_back({sb, e});
        return e;
    };
    double bestError = errorOf(best);
    // The scale and bias of the file the values were read from (convert, a read-modify-write)
    // reproduce them exactly when they are still on its grid.
    if (isPreviousRange(previous))
        if (const double e = errorOf(previous); e < bestError) best = previous, bestError = e;
    std::vector<double> cumulative(xs.size());
    double total = 0;
    for (std::size_t i = 0; i < order.size(); ++i) cumulative[i] = total += double(weights[order[i]]);
    if (!(total > 0)) return best;
    // The value below which `fraction` of the weight lies.
    const auto quantile = [&](double fraction) {
        const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), fraction * total);
        return double(
            xs[order[std::size_t(std::min<std::ptrdiff_t>(it - cumulative.begin(), std::ptrdiff_t(xs.size()) - 1))]]);
    };
    double bestLo = lo, bestHi = hi;
    // Clipping may lower the total, but never by more than one step where it shows: a pixel's
    // clipped value, times sqrt(weight) (its colour, for LRGB), stays within one step of the value.
    // Otherwise a few bright outliers would relight far off (a raw file keeps every pixel within
    // its quantisation promise, not only the average). JPEG noise (noise > 0) makes no per-pixel
    // promise: there the total alone decides.
    const auto keepsEveryPixel = [&](ScaleBias sb) {
        if (noise > 0) return true;
        const double step = double(sb.scale), below = -double(sb.bias) * step, above = (255.0 - double(sb.bias)) * step;
        for (auto it = order.rbegin(); it != order.rend() && double(xs[*it]) > above; ++it)
            if (std::sqrt(double(weights[*it])) * (double(xs[*it]) - above) > step) return false;
        for (auto it = order.begin(); it != order.end() && double(xs[*it]) < below; ++it)
            if (std::sqrt(double(weights[*it])) * (below - double(xs[*it])) > step) return false;
        return true;
    };
    const auto consider = [&](double l, double h) {
        if (!(h >= l)) return;
        const ScaleBias sb = chooseScaleBias(l, h);
        if (!keepsEveryPixel(sb)) return;
        const double e = errorOf(sb);
        if (e < bestError) best = sb, bestError = e, bestLo = l, bestHi = h;
    };
    clippingDescent(
        lo, hi, quantile, [&](double t) { return quantile(1 - t); }, consider, bestLo, bestHi);
    return best;
}

// How close two candidates' modelled errors must be, as a share of the larger modelled rounding
// term, for their exact sums to decide (the smallest margin at which every tested PTM gets the full
// sort's choices: tests/format/test_jpeg_write.cpp; 0.01 and 0.02 do not).
constexpr double kModelMargin = 0.05;

// The judged values nearest either end of their order, enough at each end to hold the largest
// share of the weight kTails clips, with their running weights: all the range search under JPEG
// noise needs of the order. Found by a histogram of the values' top 16 bits and a sort of the few
// values in the end buckets, not a sort of them all.
struct ValueTails {
    struct End {
        std::vector<float> values, weights;  // from the end inwards
        std::vector<double> running;         // Σ weight up to and including each value
    };
    End low, high;     // low: ascending, equal values by index; high: descending, equal values by index from the last
    double total = 0;  // Σ weight, in index order
    // About every 32nd value outside the end buckets (which no candidate clips), scattered by a hash
    // of the index: a fixed stride would alias with the judged pixels' own stride and the image's
    // structure. Their rounding error per weight stands for every unclipped value's.
    std::vector<float> middleValues, middleWeights;
    double middleWeight = 0;
};
ValueTails valueTails(const std::vector<float>& xs, const std::vector<float>& weights) {
    constexpr int kShift = 16;
    constexpr std::size_t kBuckets = std::size_t(1) << (32 - kShift);
    const std::size_t n = xs.size();
    std::vector<double> bucketWeight(kBuckets, 0.0);
    ValueTails t;
    for (std::size_t i = 0; i < n; ++i) {
        bucketWeight[orderKey(xs[i]) >> kShift] += double(weights[i]);
        t.total += double(weights[i]);
    }
    // The buckets' sums round differently from the tails' running sums: a margin far above that.
    const double wanted = kTails[std::size(kTails) - 1] * t.total * (1 + 1e-6);
    std::size_t lowEnd = 0, highStart = kBuckets;
    for (double sum = 0; lowEnd < kBuckets && !(sum > wanted);) sum += bucketWeight[lowEnd++];
    for (double sum = 0; highStart > 0 && !(sum > wanted);) sum += bucketWeight[--highStart];
    const std::uint64_t lowKeys = std::uint64_t(lowEnd) << kShift, highKeys = std::uint64_t(highStart) << kShift;
    std::vector<std::uint64_t> low, high;  // the key, then the index
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint64_t key = orderKey(xs[i]);
        if (key < lowKeys) low.push_back(key << 32 | i);
        if (key >= highKeys) high.push_back(key << 32 | i);
        if (key >= lowKeys && key < highKeys && std::uint32_t(i * 0x9E3779B1u) >> 27 == 0) {
            t.middleValues.push_back(xs[i]);
            t.middleWeights.push_back(weights[i]);
            t.middleWeight += double(weights[i]);
        }
    }
    std::sort(low.begin(), low.end());
    std::sort(high.begin(), high.end(), std::greater<>());
    for (const auto& [keysOfEnd, end] : {std::pair{&low, &t.low}, std::pair{&high, &t.high}}) {
        double sum = 0;
        for (const std::uint64_t key : *keysOfEnd) {
            const std::size_t i = std::size_t(key & 0xFFFFFFFFu);
            end->values.push_back(xs[i]);
            end->weights.push_back(weights[i]);
            end->running.push_back(sum += double(weights[i]));
        }
    }
    return t;
}

// The range chooseMinimalError chooses, from the tails where that decides: each candidate's error
// is first modelled, the values it clips summed exactly and every other value's rounding error
// taken at the middle values' rate per weight (a sample far smaller than the judged values). Only
// when two candidates' modelled errors differ by less than kModelMargin of their rounding term are
// both summed exactly over the judged values (`exactError`, cached), as chooseMinimalError sums every
// candidate; against the file's previous range (whose values may lie on its grid, where the model
// does not hold) every comparison is exact. The quantiles: the value at which the running weight
// from the low end reaches t of the total, or from the high end exceeds it.
template <class ExactError>
ScaleBias chooseFromTails(const ValueTails& tails, double lo, double hi, ScaleBias previous, double noise,
                          const ExactError& exactError) {
    const double total = tails.total;
    ScaleBias best = chooseScaleBias(lo, hi);
    const auto lowAt = [&](double t) {
        const ValueTails::End& e = tails.low;
        const auto it = std::lower_bound(e.running.begin(), e.running.end(), t * total);
        return double(e.values[std::size_t(
            std::min<std::ptrdiff_t>(it - e.running.begin(), std::ptrdiff_t(e.values.size()) - 1))]);
    };
    const auto highAt = [&](double t) {
        const ValueTails::End& e = tails.high;
        const auto it = std::upper_bound(e.running.begin(), e.running.end(), t * total);
        return double(e.values[std::size_t(
            std::min<std::ptrdiff_t>(it - e.running.begin(), std::ptrdiff_t(e.values.size()) - 1))]);
    };
    // Calls f(value, weight) for the values below `below` and above `above`: those the range clips.
    const auto forClipped = [&](double below, double above, auto f) {
        const ValueTails::End &l = tails.low, &h = tails.high;
        for (std::size_t k = 0; k < l.values.size() && double(l.values[k]) < below; ++k)
            f(below - double(l.values[k]), double(l.weights[k]));
        for (std::size_t k = 0; k < h.values.size() && double(h.values[k]) > above; ++k)
            f(double(h.values[k]) - above, double(h.weights[k]));
    };
    const auto errorOf = [&](ScaleBias sb) {
        const double step = double(sb.scale), below = -double(sb.bias) * step, above = (255.0 - double(sb.bias)) * step;
        double clipped = 0, clippedWeight = 0;
        forClipped(below, above, [&](double d, double w) { clipped += w * d * d, clippedWeight += w; });
        const double rounding =
            tails.middleWeight > 0 ? quantisationError(tails.middleValues, tails.middleWeights, sb) / tails.middleWeight
                                   : step * step / 12;
        const double unclipped = (total - clippedWeight) * rounding;
        return std::pair{clipped + unclipped + noise * step * step * total, unclipped};
    };
    // As chooseMinimalError: without JPEG noise, no clipped pixel may move more than one step where it shows.
    const auto keepsEveryPixel = [&](ScaleBias sb) {
        if (noise > 0) return true;
        const double step = double(sb.scale), below = -double(sb.bias) * step, above = (255.0 - double(sb.bias)) * step;
        bool keeps = true;
        forClipped(below, above, [&](double d, double w) { keeps = keeps && !(std::sqrt(w) * d > step); });
        return keeps;
    };
    std::vector<std::pair<ScaleBias, double>> seen;  // exact sums
    const auto exactOf = [&](ScaleBias sb) {
        for (const auto& [r, e] : seen)
            if (sameRange(r, sb)) return e;
        const double e = exactError(sb);
        seen.push_back({sb, e});
        return e;
    };
    double bestModel, bestRounding;  // not a structured binding: the lambda below captures them
    std::tie(bestModel, bestRounding) = errorOf(best);
    double bestLo = lo, bestHi = hi;
    bool bestIsPrevious = false;
    if (isPreviousRange(previous) && !sameRange(previous, best) && exactOf(previous) < exactOf(best)) {
        best = previous, bestIsPrevious = true;
        std::tie(bestModel, bestRounding) = errorOf(previous);
    }
    if (!(total > 0)) return best;
    const auto consider = [&](double l, double h) {
        if (!(h >= l)) return;
        const ScaleBias sb = chooseScaleBias(l, h);
        if (sameRange(sb, best) || !keepsEveryPixel(sb)) return;
        const auto [e, rounding] = errorOf(sb);
        // Only the rounding terms are modelled: the exact sums decide when they could.
        const bool close =
            bestIsPrevious || std::fabs(e - bestModel) <= kModelMargin * std::max(rounding, bestRounding);
        if (close ? exactOf(sb) < exactOf(best) : e < bestModel)
            best = sb, bestModel = e, bestRounding = rounding, bestLo = l, bestHi = h, bestIsPrevious = false;
    };
    clippingDescent(lo, hi, lowAt, highAt, consider, bestLo, bestHi);
    return best;
}

// The sampled rows (jpegSample) on which a coefficient's JPEG error is estimated, with the colour
// weights of their pixels.
struct JpegErrorSample {
    JpegSample sample;
    std::vector<float> weights;  // per sampled pixel, rows one after the other
    double weightSum = 0;        // scaled to the whole plane
};
JpegErrorSample jpegErrorSample(const Ptm& ptm) {
    JpegErrorSample s;
    s.sample = jpegSample(ptm.width(), ptm.height());
    const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height());
    const std::size_t sw = std::size_t(s.sample.width);
    s.weights.resize(s.sample.segments.size() * sw);
    for (std::size_t r = 0; r < s.sample.segments.size(); ++r) {  // file row `row` is image row h - 1 - row
        const JpegSample::Segment& g = s.sample.segments[r];
        const std::size_t q0 = (h - 1 - std::size_t(g.row)) * w + std::size_t(g.x);
        quantiseKernels().colourWeights(ptm.plane(6) + q0, ptm.plane(7) + q0, ptm.plane(8) + q0, sw,
                                        s.weights.data() + r * sw);
    }
    s.weightSum = std::accumulate(s.weights.begin(), s.weights.end(), 0.0) * s.sample.scale;
    return s;
}

// Weighted squared error (file units²) of coefficient plane p written with sb as a JPEG of these
// steps, estimated on the sampled rows: the bytes' own error exactly, the JPEG's by its model.
double jpegPlaneError(const Ptm& ptm, int p, ScaleBias sb, const JpegSteps& steps, const JpegErrorSample& s) {
    const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height()), sw = std::size_t(s.sample.width),
                      rows = s.sample.segments.size();
    const QuantiseKernels& kernels = quantiseKernels();
    std::vector<std::uint8_t> bytes(rows * sw);
    double sum = 0;
    for (std::size_t r = 0; r < rows; ++r) {
        const JpegSample::Segment& g = s.sample.segments[r];
        const float* x = ptm.plane(p) + (h - 1 - std::size_t(g.row)) * w + std::size_t(g.x);
        std::uint8_t* b = bytes.data() + r * sw;
        kernels.toBytes(x, sw, 255.0 / double(sb.scale), double(sb.bias), b, 1);  // as planeRowsToBytes
        sum += kernels.byteError(x, b, s.weights.data() + r * sw, sw, sb.scale, sb.bias);
    }
    // A byte of JPEG error is `scale` file units.
    const JpegEstimate e = estimateJpeg(jpegBlocks(bytes.data(), int(sw), int(rows), s.weights.data()), steps);
    sum += e.error * double(sb.scale) * double(sb.scale);
    return sum * s.sample.scale;
}

}  // namespace

// Per coefficient (RGB: all three channels share the 6 scales and biases), the scale and bias
// that minimise the written file's error; rejects non-finite values and ranges whose scale a
// float cannot hold, naming the plane and pixel.
std::array<ScaleBias, 6> chooseAll(const Ptm& ptm, int jpegQuality, RangeSearch search) {
    std::vector<PlaneRange> ranges(std::size_t(ptm.planes()));
    parallelFor(ptm.planes(), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t p = begin; p < end; ++p)
            ranges[std::size_t(p)] = quantiseKernels().range(ptm.plane(int(p)), ptm.pixelCount());
    });
    // The first pixel of plane p whose value fails `is`, for the messages.
    const auto firstPixel = [&](int p, auto is) {
        return std::size_t(std::find_if(ptm.plane(p), ptm.plane(p) + ptm.pixelCount(), is) - ptm.plane(p));
    };
    const auto pixelName = [&](std::size_t i) {
        return "pixel (" + std::to_string(i % std::size_t(ptm.width())) + ", " +
               std::to_string(i / std::size_t(ptm.width())) + ")";
    };
    std::array<double, 6> lo, hi;
    lo.fill(0.0);
    hi.fill(0.0);
    for (int p = 0; p < ptm.planes(); ++p) {
        const PlaneRange& r = ranges[std::size_t(p)];
        if (!r.finite)
            throw Error("plane " + std::to_string(p) + " holds NaN or infinite values (first at " +
                            pixelName(firstPixel(p, [](float v) { return !std::isfinite(v); })) + ")",
                        {}, "coefficients");
        if (isColourPlane(ptm.kind(), p)) continue;
        const int i = coefficientOf(ptm.kind(), p);
        lo[i] = std::min(lo[i], double(r.lo));
        hi[i] = std::max(hi[i], double(r.hi));
        // The reader accepts a scale only while scale · max(|bias|, |255 - bias|) (the largest
        // coefficient it can decode, file units) stays within kMaxFileCoefficient.
        const ScaleBias full =
            chooseScaleBias(std::min(0.0, double(r.lo)) * 255.0, std::max(0.0, double(r.hi)) * 255.0);
        if (!(double(full.scale) * std::max(full.bias, 255 - full.bias) <= kMaxFileCoefficient)) {
            const std::size_t extreme =
                firstPixel(p, [&](float v) { return std::fabs(v) == r.maxAbs; });  // the first largest |value|
            throw Error("plane " + std::to_string(p) + ": coefficient " + std::to_string(ptm.plane(p)[extreme]) +
                            " at " + pixelName(extreme) +
                            " is too large for a .ptm scale (|value| must stay below about " +
                            std::to_string(kMaxFileCoefficient / (2 * 255.0)) + ")",
                        {}, "coefficients");
        }
    }
    // The judged pixels and their weights: an LRGB coefficient's error shows multiplied by the
    // pixel's colour (as written), so a black pixel's coefficients may be clipped freely.
    const bool jpeg = jpegQuality > 0 && ptm.kind() == PtmFormat::Lrgb;
    const std::size_t judged = jpeg ? kJpegJudgedPixels : kJudgedPixels;
    const std::size_t n = ptm.pixelCount(), stride = std::max<std::size_t>(1, (n + judged - 1) / judged);
    const std::size_t judgedCount = (n + stride - 1) / stride;
    std::vector<float> colourWeight;
    if (ptm.kind() == PtmFormat::Lrgb) {  // the judged pixels' colours side by side, then one pass
        std::vector<float> colours(3 * judgedCount);
        for (int c = 0; c < 3; ++c)
            for (std::size_t q = 0, j = 0; q < n; q += stride, ++j) colours[c * judgedCount + j] = ptm.plane(6 + c)[q];
        colourWeight.resize(judgedCount);
        quantiseKernels().colourWeights(colours.data(), colours.data() + judgedCount, colours.data() + 2 * judgedCount,
                                        judgedCount, colourWeight.data());
    }
    const JpegErrorSample errorSample = jpeg ? jpegErrorSample(ptm) : JpegErrorSample{};
    const JpegSteps steps = jpeg ? jpegSteps(jpegQuality, 0) : JpegSteps{};
    std::array<ScaleBias, 6> sb;
    parallelFor(6, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t i = begin; i < end; ++i) {
            std::vector<float> xs, weights;
            for (int p = 0; p < ptm.planes(); ++p) {
                if (isColourPlane(ptm.kind(), p) || coefficientOf(ptm.kind(), p) != int(i)) continue;
                const std::size_t at = xs.size();
                xs.resize(at + judgedCount);
                for (std::size_t q = 0, j = at; q < n; q += stride, ++j) xs[j] = ptm.plane(p)[q] * 255.0f;
                if (colourWeight.empty())
                    weights.resize(at + judgedCount, 1.0f);
                else
                    weights.insert(weights.end(), colourWeight.begin(), colourWeight.end());
            }
            const ScaleBias previous = readFromFile(ptm)
                                           ? ScaleBias{ptm.file.scale[std::size_t(i)], ptm.file.bias[std::size_t(i)]}
                                           : ScaleBias{0.0f, 0};  // scale 0: not a candidate
            const double l = lo[std::size_t(i)] * 255.0, h = hi[std::size_t(i)] * 255.0;
            if (!jpeg) {
                sb[std::size_t(i)] = chooseMinimalError(xs, weights, ascendingOrder(xs), l, h, previous);
                continue;
            }
            // JPEG adds noise of roughly fixed variance in bytes, so its error grows with the
            // step: a tighter range (more clipping) pays more than for raw bytes. The noise is
            // measured by the JPEG model on the sample, the range re-chosen under that noise, and
            // the choice kept only when the model confirms it lowers the error. The re-choices
            // judge every 4th judged value: they only propose candidates (re-choices on all of them
            // clip more, which the model accepts on its sample, but the relit error of the shared
            // captures rose from 1.15-1.19x to 1.31-1.35x of the raw file's: tests/fit Captures.JpegLrgb*).
            std::vector<float> someXs, someWeights;
            for (std::size_t k = 0; k < xs.size(); k += 4) someXs.push_back(xs[k]), someWeights.push_back(weights[k]);
            ScaleBias best;
            std::function<ScaleBias(double)> rechoose;
            ValueTails tails, someTails;
            std::vector<std::size_t> someOrder;
            if (search == RangeSearch::Tails) {
                tails = valueTails(xs, weights);
                someTails = valueTails(someXs, someWeights);
                best = chooseFromTails(tails, l, h, previous, 0,
                                       [&](ScaleBias r) { return quantisationError(xs, weights, r); });
                rechoose = [&](double noise) {
                    return chooseFromTails(someTails, l, h, previous, noise, [&](ScaleBias r) {
                        return quantisationError(someXs, someWeights, r) +
                               noise * double(r.scale) * double(r.scale) * someTails.total;
                    });
                };
            } else {
                const std::vector<std::size_t> order = ascendingOrder(xs);
                for (const std::size_t k : order)
                    if (k % 4 == 0) someOrder.push_back(k / 4);
                best = chooseMinimalError(xs, weights, order, l, h, previous);
                rechoose = [&](double noise) {
                    return chooseMinimalError(someXs, someWeights, someOrder, l, h, previous, noise);
                };
            }
            double bestError = jpegPlaneError(ptm, int(i), best, steps, errorSample);
            const double allWeight = errorSample.weightSum;
            for (int round = 0; round < 2 && allWeight > 0; ++round) {
                const double noise = bestError / (allWeight * double(best.scale) * double(best.scale));
                const ScaleBias candidate = rechoose(noise);
                if (sameRange(candidate, best)) break;  // its error would be the same
                const double e = jpegPlaneError(ptm, int(i), candidate, steps, errorSample);
                if (!(e < bestError)) break;
                best = candidate, bestError = e;
            }
            sb[std::size_t(i)] = best;
        }
    });
    return sb;
}

namespace {

// A run of the raw payload holding `stride` planes interleaved per pixel, rows bottom-up
// (LRGB 1.2: the a0..a5 block and the RGB block; RGB: one block per colour; 1.0/1.1: one).
struct Section {
    std::size_t offset = 0, stride = 0;
    std::vector<int> planes;  // planes[k] sits at byte k of each pixel
};

std::vector<Section> sectionsOf(const std::vector<PlaneLayout>& layout) {
    std::vector<int> order(layout.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return layout[a].offset < layout[b].offset; });
    std::vector<Section> sections;
    for (const int p : order) {
        if (sections.empty() || sections.back().planes.size() == sections.back().stride)
            sections.push_back({layout[p].offset, layout[p].pixelStride, {}});
        sections.back().planes.push_back(p);
    }
    return sections;
}

}  // namespace

// Streams the raw payload to `sink` in chunks of about 1 MB: the rows of the next chunk are
// quantised in parallel while the calling thread hands the previous one to the sink, so
// writing a file overlaps encoding it and no payload-sized buffer is ever allocated.
void streamRawPayload(const Ptm& ptm, const PtmHeader& h, const std::array<ScaleBias, 6>& sb,
                      const std::function<void(std::span<const std::uint8_t>)>& sink) {
    const int w = ptm.width(), height = ptm.height();
    struct Chunk {
        const Section* section;
        int firstFileRow, rows;
    };
    std::vector<Chunk> chunks;
    const std::vector<Section> sections = sectionsOf(rawLayout(h));
    for (const Section& sec : sections) {
        const int rows = int(
            std::clamp<std::size_t>((std::size_t(1) << 20) / (std::size_t(w) * sec.stride), 1, std::size_t(height)));
        for (int r = 0; r < height; r += rows) chunks.push_back({&sec, r, std::min(rows, height - r)});
    }
    constexpr int kRowsPerTask = 8;
    std::vector<std::uint8_t> buffers[2];
    const auto chunkBytes = [&](const Chunk& c) { return std::size_t(c.rows) * w * c.section->stride; };
    // Step k encodes chunk k (tasks 1..) and sinks chunk k-1 (task 0).
    for (std::size_t k = 0; k <= chunks.size(); ++k) {
        std::vector<std::uint8_t>& next = buffers[k % 2];
        const std::vector<std::uint8_t>& previous = buffers[(k + 1) % 2];
        const Chunk* c = k < chunks.size() ? &chunks[k] : nullptr;
        if (c) next.resize(chunkBytes(*c));
        const std::int64_t encodeTasks = c ? (c->rows + kRowsPerTask - 1) / kRowsPerTask : 0;
        parallelFor(1 + encodeTasks, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
            for (std::int64_t t = begin; t < end; ++t) {
                if (t == 0) {
                    if (k > 0) sink(previous);
                    continue;
                }
                const int r0 = int(t - 1) * kRowsPerTask, r1 = std::min(c->rows, r0 + kRowsPerTask);
                const std::size_t stride = c->section->stride;
                // Chunk rows are file rows (bottom-up): image row = height - 1 - file row.
                const int y = height - 1 - (c->firstFileRow + r1 - 1);
                for (std::size_t q = 0; q < c->section->planes.size(); ++q) {
                    const int p = c->section->planes[q];
                    planeRowsToBytes(ptm, p, planeScaleBias(ptm.kind(), p, sb), y, r1 - r0,
                                     next.data() + std::size_t(r0) * w * stride + q, stride);
                }
            }
        });
    }
}

}  // namespace detail

namespace {

// The header of the file `ptm` is written as, with the scales and biases chosen from the data;
// `resplit` holds the PTM actually written when some LRGB colours had to be brought into range.
struct Prepared {
    PtmHeader header;
    std::array<detail::ScaleBias, 6> sb;
    std::optional<Ptm> resplit;
    const Ptm& source(const Ptm& given) const { return resplit ? *resplit : given; }
};

// A colour byte holds [0, 1]: an LRGB pixel whose colour exceeds 1 (the canonical split of
// synthesis, other fitters' files) is written in the fitter's bounded split instead, C / max(C)
// and L · max(C), which relights the same; clamping the colour would not. Other pixels keep their
// split, so their coefficients read back as given. nullopt when no pixel changes.
std::optional<Ptm> coloursInRange(const Ptm& ptm) {
    if (ptm.kind() != PtmFormat::Lrgb) return std::nullopt;
    // Non-finite values are left for chooseAll to report.
    const auto changes = [&](std::size_t q) {
        const float top = detail::colourPeak(ptm, q);
        return std::isfinite(top) && top > 1.0f;
    };
    std::size_t q = 0;
    while (q < ptm.pixelCount() && !changes(q)) ++q;
    if (q == ptm.pixelCount()) return std::nullopt;
    Ptm out = ptm;
    for (; q < ptm.pixelCount(); ++q) {
        if (!changes(q)) continue;
        const float m = detail::colourPeak(ptm, q);
        detail::splitAtColourPeak(out, q, m);
        for (int k = 0; k < 6; ++k)
            // A huge colour times the luminance overflows: name the colour, not the product.
            if (!std::isfinite(out.plane(k)[q]) && std::isfinite(ptm.plane(k)[q])) {
                const int c = ptm.plane(6)[q] == m ? 6 : ptm.plane(7)[q] == m ? 7 : 8;
                throw Error("plane " + std::to_string(c) + ": colour " + detail::shortNumber(m) + " at pixel (" +
                                std::to_string(q % std::size_t(ptm.width())) + ", " +
                                std::to_string(q / std::size_t(ptm.width())) +
                                ") times its luminance is too large for a float",
                            {}, "coefficients");
            }
    }
    return out;
}

Prepared prepare(const Ptm& given, const WriteParams& options) {
    using namespace detail;
    const FileFormat format = resolveFormat(given, options);
    checkWriteParams(given, format, options);
    Prepared p;
    const int jpegQuality = format == FileFormat::JpegLrgb ? options.jpegQuality : 0;
    p.resplit = coloursInRange(given);
    const Ptm& ptm = p.source(given);
    p.sb = chooseAll(ptm, jpegQuality);
    p.header.width = ptm.width();
    p.header.height = ptm.height();
    p.header.kind = ptm.kind();
    p.header.info.version = options.version;
    p.header.info.format = format;
    for (int i = 0; i < 6; ++i) p.header.info.scale[i] = p.sb[i].scale, p.header.info.bias[i] = p.sb[i].bias;
    return p;
}

std::vector<std::uint8_t> encodePrepared(const Ptm& ptm, const Prepared& prep, const WriteParams& options) {
    std::vector<std::uint8_t> out;
    detail::appendBaseHeader(prep.header.info, prep.header.width, prep.header.height, out);
    if (prep.header.info.format == FileFormat::JpegLrgb) {
        detail::appendJpegPayload(detail::encodeJpegPlanes(ptm, prep.sb, options.jpegQuality), out);
        return out;
    }
    out.reserve(out.size() + detail::rawPayloadBytes(prep.header));
    detail::streamRawPayload(ptm, prep.header, prep.sb, [&](std::span<const std::uint8_t> bytes) {
        out.insert(out.end(), bytes.begin(), bytes.end());
    });
    return out;
}

}  // namespace

std::vector<std::uint8_t> encodePtm(const Ptm& ptm, const WriteParams& options) {
    const Prepared prep = prepare(ptm, options);
    return encodePrepared(prep.source(ptm), prep, options);
}

void writePtm(const std::string& path, const Ptm& given, const WriteParams& options) {
    try {
        const Prepared prep = prepare(given, options);
        const Ptm& ptm = prep.source(given);
        if (prep.header.info.format == FileFormat::JpegLrgb) {
            writeFileAtomically(path, encodePrepared(ptm, prep, options));
            return;
        }
        // Raw formats are streamed: no payload-sized buffer (37 MB for a 2048² LRGB) is filled first.
        detail::writeFileAtomically(path, [&](const detail::ByteSink& sink) {
            std::vector<std::uint8_t> header;
            detail::appendBaseHeader(prep.header.info, prep.header.width, prep.header.height, header);
            sink(header);
            detail::streamRawPayload(ptm, prep.header, prep.sb, sink);
        });
    } catch (const Error& e) {
        if (!e.file().empty()) throw;
        throw Error(e.reason(), path, e.field());
    }
}

}  // namespace ptm
