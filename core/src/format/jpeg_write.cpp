// SPDX-License-Identifier: Apache-2.0
// JPEG_LRGB planes: how each of the nine planes is coded. Every choice is made by the error the
// reader will see (each plane's decoded bytes weighted by how much they move the relit colour)
// against the bytes it costs, at one exchange rate (a Lagrange multiplier) found so that the file
// is no larger than one whose planes are all coded alone at the nominal quality:
//  - a quantisation per plane (each JPEG stream carries its own table, so this is plain baseline
//    JPEG to every reader; flat tables, one step for all frequencies): the constant term a5 and the
//    linear terms carry most of the relit error, the colours much less;
//  - prediction: a plane may be stored as its difference from another plane (optionally that
//    plane inverted), which the format decodes as stored + ref - 128;
//  - side information: exact bytes for the pixels whose error is worth more than 5 bytes.
// The choices are made on a sample of block strips (jpegSample) through a model of the JPEG coder
// (jpeg_model.hpp: the blocks' DCT, the quantisation's error, the Huffman coder's bytes), not by
// coding: each plane is coded once, with what was chosen. A plane is decoded only when the reader's
// exact bytes are needed: a reference plane (the planes predicted from it are coded against it as
// decoded), or a plane whose side information the model says pays (any record paying on the
// sample); elsewhere no side information is looked for.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "format/codec.hpp"
#include "format/jpeg_model.hpp"
#include "format/quantise_kernels.hpp"
#include "model/plane_memory.hpp"
#include "parallel/parallel.hpp"

namespace ptm::detail {
namespace {

constexpr int kPlanes = 9;
// About 1/64 of the pixels, at least 2^14, in patches 64 pixels wide: a 512² plane is judged on
// 32 patches, a 2048² one on 1024; the model's ~13·9 trials then cost less than coding one plane.
// Small patches spread over the whole plane estimate its bytes several times closer than whole
// strips of the same area (measured on tablet1.ptm mirrored out to 1024²-2048²).
constexpr int kJpegSampleFraction = 64;
constexpr int kJpegPatchWidth = 64;
constexpr std::size_t kJpegMinSamplePixels = std::size_t(1) << 14;
constexpr double kSampledBudgetMargin = 0.02;
// A plane's side information is looked for (which takes decoding the plane) only when the model
// says it would lower the plane's error, net of its bytes' price, by more than this share of it.
// Zero: any record that pays on the sample. The records fix rare outliers (highlights, edges),
// which a sample sees only as a hint: skipping planes whose sampled gain was under 1 % took
// buddha's relit error from 1.18x to 1.28x of the raw file's (tests/fit Captures.JpegLrgb*).
constexpr double kSideShare = 0.0;

// Mean over light directions uniform on the upper hemisphere of b_j · b_k for the PTM basis
// b = (lu², lv², lu·lv, lu, lv, 1): a viewer may relight from anywhere above the surface, and the
// writer does not know the capture's lights. Odd moments vanish.
constexpr double kHemisphereMoments[6][6] = {{1.0 / 5, 1.0 / 15, 0, 0, 0, 1.0 / 3},
                                             {1.0 / 15, 1.0 / 5, 0, 0, 0, 1.0 / 3},
                                             {0, 0, 1.0 / 15, 0, 0, 0},
                                             {0, 0, 0, 1.0 / 3, 0, 0},
                                             {0, 0, 0, 0, 1.0 / 3, 0},
                                             {1.0 / 3, 1.0 / 3, 0, 0, 0, 1}};

// How much a byte of error shows relit (squared 8-bit levels, averaged over the hemisphere's
// lights, summed over the colour channels), before the plane's own factor: |C|² for the
// coefficient planes, E[L²] for the colour planes (`colourPlane`); n pixels of image row y from
// column x0. Computed where needed (the sample; a plane's rows when its side information is
// looked for), not for the whole image.
void pixelWeights(const Ptm& ptm, bool colourPlane, std::size_t y, std::size_t x0, std::size_t n, float* out) {
    const std::size_t q0 = y * std::size_t(ptm.width()) + x0;
    if (!colourPlane) {
        quantiseKernels().colourWeights(ptm.plane(6) + q0, ptm.plane(7) + q0, ptm.plane(8) + q0, n, out);
        return;
    }
    const float *a0 = ptm.plane(0) + q0, *a1 = ptm.plane(1) + q0, *a2 = ptm.plane(2) + q0, *a3 = ptm.plane(3) + q0,
                *a4 = ptm.plane(4) + q0, *a5 = ptm.plane(5) + q0;
    for (std::size_t i = 0; i < n; ++i) {
        // A colour byte's error shows times the luminance: its mean square over the lights,
        // Σ_jk moments[j][k]·a_j·a_k with the moments' non-zero entries.
        const double b0 = a0[i], b1 = a1[i], b2 = a2[i], b3 = a3[i], b4 = a4[i], b5 = a5[i];
        const double l2 = (b0 * b0 + b1 * b1) / 5 + 2 * b0 * b1 / 15 + b2 * b2 / 15 + (b3 * b3 + b4 * b4) / 3 +
                          2 * (b0 + b1) * b5 / 3 + b5 * b5;
        out[i] = float(l2);
    }
}

// A plane's bytes: zeroed huge-page memory, so a fresh plane is not faulted in 4 KB pages and
// written twice (model/plane_memory.hpp).
using PlaneBytes = std::vector<std::uint8_t, PlaneAllocator<std::uint8_t>>;

// One plane in the file's raster: the bytes a raw file holds, and (from the PTM, not stored) the
// exact value in byte units (unrounded, unclipped) and the weight of a byte's error there.
struct PlaneTarget {
    PlaneBytes bytes;
    const Ptm* ptm = nullptr;
    int plane = 0;
    double factor = 0, offset = 0,
           weightFactor = 0;  // value = x · factor + offset; weight = pixel weight · weightFactor
    bool colour = false;      // a colour plane: weighted by the luminance (pixelWeights)
    // The sampled rows, one after the other: the bytes, the exact values and the pixel weights.
    int sampleWidth = 0;
    std::vector<std::uint8_t> sampleBytes;
    std::vector<double> sampleValues;
    std::vector<float> sampleWeights;
    // The sampled rows' DCT blocks (for the model) and Σ weight · (value - byte)²: the error the
    // bytes carry before any JPEG.
    JpegBlocks blocks;
    double byteError = 0;
};

std::vector<PlaneTarget> planeTargets(const Ptm& ptm, const std::array<ScaleBias, 6>& sb, const JpegSample& sample) {
    std::vector<PlaneTarget> targets(kPlanes);
    parallelFor(kPlanes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t p = begin; p < end; ++p) {
            PlaneTarget& t = targets[std::size_t(p)];
            const ScaleBias s = planeScaleBias(ptm.kind(), int(p), sb);
            t.bytes.resize(ptm.pixelCount());
            planeToBytes(ptm, int(p), s, t.bytes.data(), {0, 1});
            t.ptm = &ptm;
            t.plane = int(p);
            if (isColourPlane(ptm.kind(), int(p))) {
                t.factor = 255.0, t.offset = 0, t.weightFactor = 1, t.colour = true;
            } else {
                // A coefficient byte is `scale` file units, shown times the colour and its basis term.
                t.factor = 255.0 / double(s.scale), t.offset = s.bias;
                t.weightFactor = kHemisphereMoments[p][p] * double(s.scale) * double(s.scale);
            }
            const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height()),
                              sw = std::size_t(sample.width);
            t.sampleWidth = sample.width;
            t.sampleBytes = sampleRows(t.bytes.data(), ptm.width(), sample);
            t.sampleValues.reserve(t.sampleBytes.size());
            t.sampleWeights.reserve(t.sampleBytes.size());
            for (const JpegSample::Segment& g : sample.segments) {  // file row `row` is image row h - 1 - row
                const float* x = ptm.plane(t.plane) + (h - 1 - std::size_t(g.row)) * w + std::size_t(g.x);
                for (std::size_t i = 0; i < sw; ++i) t.sampleValues.push_back(double(x[i]) * t.factor + t.offset);
                t.sampleWeights.resize(t.sampleWeights.size() + sw);
                pixelWeights(ptm, t.colour, h - 1 - std::size_t(g.row), std::size_t(g.x), sw,
                             t.sampleWeights.data() + t.sampleWeights.size() - sw);
            }
            const int rows = int(sample.segments.size());
            t.blocks = jpegBlocks(t.sampleBytes.data(), sample.width, rows, t.sampleWeights.data());
            for (std::size_t i = 0; i < t.sampleBytes.size(); ++i) {
                const double e = t.sampleValues[i] - double(t.sampleBytes[i]);
                t.byteError += double(t.sampleWeights[i]) * e * e;
            }
        }
    });
    return targets;
}

// How a plane is stored: alone, or as its difference from the decoded plane `reference`
// (inverted to 255 - ref when `invert`).
struct Coding {
    int reference = -1;
    bool invert = false;
};

// The plane's predictor as the reader forms it from the decoded reference.
int predictorAt(const std::uint8_t* ref, bool invert, std::size_t f) {
    if (!ref) return 128;
    return invert ? 255 - int(ref[f]) : int(ref[f]);
}

// A JPEG quantisation: the standard table at a quality, or one step for every frequency.
struct Quantiser {
    int quality = 0, flatStep = 0;
    bool operator==(const Quantiser&) const = default;
};

// A quantisation measured on the sample: the estimated bytes and error of the whole plane.
struct Trial {
    Quantiser quantiser;
    double bytes = 0, error = 0;
};

// What the JPEG of a plane stored against `ref` holds: the residual target - predictor + 128,
// clipped to a byte rather than wrapped (a wrapped residual would jump by 256 and cost a JPEG dearly).
template <class Bytes>
Bytes storedBytes(const Bytes& target, const std::uint8_t* ref, bool invert) {
    Bytes stored(target.size());
    const std::uint8_t *t = target.data(), *r = ref;
    std::uint8_t* out = stored.data();
    // Branch-free loops the compiler vectorises: the predictor is ref, or 255 - ref inverted.
    if (invert)
        for (std::size_t f = 0; f < target.size(); ++f)
            out[f] = std::uint8_t(std::clamp(int(t[f]) + int(r[f]) - 127, 0, 255));
    else
        for (std::size_t f = 0; f < target.size(); ++f)
            out[f] = std::uint8_t(std::clamp(int(t[f]) - int(r[f]) + 128, 0, 255));
    return stored;
}

// What the reader makes of stored bytes: it adds ref - 128 (or 127 - ref) with 8-bit wrap-around.
std::uint8_t readBack(std::uint8_t stored, const std::uint8_t* ref, bool invert, std::size_t f) {
    return std::uint8_t(int(stored) + predictorAt(ref, invert, f) - 128);
}

// The model of target t's sampled rows coded with `quantiser`, alone (refSample nullptr) or
// against refSample (the reference's sampled rows as the reader decodes them): the blocks coded
// and the error the stored bytes carry before the JPEG's own (the residual's clipping included).
struct SampleCoding {
    JpegBlocks residual;  // empty when alone: the target's own blocks
    double byteError = 0;
    const std::vector<std::uint8_t>* refSample = nullptr;
    bool invert = false;
    const JpegBlocks& blocks(const PlaneTarget& t) const { return residual.coefficients.empty() ? t.blocks : residual; }
};
SampleCoding sampleCoding(const PlaneTarget& t, const std::vector<std::uint8_t>* refSample, bool invert) {
    SampleCoding c;
    c.refSample = refSample, c.invert = invert;
    if (!refSample) {
        c.byteError = t.byteError;
        return c;
    }
    const std::vector<std::uint8_t> stored = storedBytes(t.sampleBytes, refSample->data(), invert);
    for (std::size_t f = 0; f < stored.size(); ++f) {
        const double e = t.sampleValues[f] - double(readBack(stored[f], refSample->data(), invert, f));
        c.byteError += double(t.sampleWeights[f]) * e * e;
    }
    c.residual = jpegBlocks(stored.data(), t.sampleWidth, int(stored.size() / std::size_t(t.sampleWidth)),
                            t.sampleWeights.data());
    return c;
}

// The whole plane's bytes and error estimated from the model of its sampled rows. A predicted
// plane's error is measured on the model's decoded residual: the reader adds the predictor with
// 8-bit wrap-around, so JPEG noise on a residual near 0 or 255 (a black or white area) may wrap to
// the other end, which the coefficients' error does not show.
Trial trialOf(const PlaneTarget& t, const SampleCoding& c, Quantiser quantiser, const JpegSample& sample) {
    const JpegSteps steps = jpegSteps(quantiser.quality, quantiser.flatStep);
    const JpegEstimate e = estimateJpeg(c.blocks(t), steps);
    double error = c.byteError + e.error;
    if (c.refSample) {
        std::vector<std::uint8_t> decoded(t.sampleBytes.size());
        reconstructJpeg(c.residual, steps, decoded.data());
        error = 0;
        for (std::size_t f = 0; f < decoded.size(); ++f) {
            const double d = t.sampleValues[f] - double(readBack(decoded[f], c.refSample->data(), c.invert, f));
            error += double(t.sampleWeights[f]) * d * d;
        }
    }
    return {quantiser, e.headerBytes + e.entropyBytes * sample.scale, error * t.weightFactor * sample.scale};
}

// The sampled rows as the model says the reader decodes them (before side information).
std::vector<std::uint8_t> modelledSample(const PlaneTarget& t, const SampleCoding& c,
                                         const std::vector<std::uint8_t>* refSample, bool invert, Quantiser quantiser) {
    std::vector<std::uint8_t> decoded(t.sampleBytes.size());
    reconstructJpeg(c.blocks(t), jpegSteps(quantiser.quality, quantiser.flatStep), decoded.data());
    if (refSample)
        for (std::size_t f = 0; f < decoded.size(); ++f)
            decoded[f] = readBack(decoded[f], refSample->data(), invert, f);
    return decoded;
}

// A plane as the file stores it: its JPEG stream, and (when asked for) what the reader decodes
// from it before side information.
struct Coded {
    std::vector<std::uint8_t> stream;
    PlaneBytes decoded;
};
// The whole plane coded with `quantiser` (ref: the reference as the reader decodes it).
Coded codePlane(const PlaneTarget& t, const PlaneBytes* ref, bool invert, Quantiser quantiser, bool decode) {
    const int w = t.ptm->width(), h = t.ptm->height();
    Coded c;
    const JpegEncoding encoding{quantiser.quality, quantiser.flatStep, true};
    if (ref) {
        const PlaneBytes stored = storedBytes(t.bytes, ref->data(), invert);
        c.stream = encodeJpeg(stored.data(), w, h, std::size_t(w), 1, encoding);
    } else {
        c.stream = encodeJpeg(t.bytes.data(), w, h, std::size_t(w), 1, encoding);  // stored as they are
    }
    if (decode) {
        c.decoded.resize(t.bytes.size());
        decodeGrayJpeg(c.stream, w, h, c.decoded.data(), "<memory>", "JPEG plane");
        if (ref)
            for (std::size_t f = 0; f < c.decoded.size(); ++f)
                c.decoded[f] = readBack(c.decoded[f], ref->data(), invert, f);
    }
    return c;
}

// The quantisations each plane may take.
std::vector<Quantiser> candidateQuantisers(int quality) {
    // The standard table at the nominal quality (what the budget is measured with), then flat steps:
    // measured on the shared captures, flat tables beat the standard ones at every size (the
    // standard tables quantise high frequencies coarsely for the eye; relit error is plain squared error).
    std::vector<Quantiser> out{{quality, 0}};
    for (const int step : {1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24}) out.push_back({quality, step});
    return out;
}

// Per plane the trial minimising error + lambda · bytes, for the smallest lambda whose total fits
// `budget` bytes (the largest lambda's choice when none does).
std::vector<std::size_t> allocate(const std::vector<std::vector<Trial>>& trials, double budget, double& lambda) {
    const auto choose = [&](double l, std::vector<std::size_t>& pick) {
        double total = 0;
        for (std::size_t p = 0; p < trials.size(); ++p) {
            std::size_t best = 0;
            for (std::size_t i = 1; i < trials[p].size(); ++i)
                if (trials[p][i].error + l * double(trials[p][i].bytes) <
                    trials[p][best].error + l * double(trials[p][best].bytes))
                    best = i;
            pick[p] = best;
            total += double(trials[p][best].bytes);
        }
        return total;
    };
    std::vector<std::size_t> pick(trials.size());
    double lo = 1e-12, hi = 1e12;
    for (int it = 0; it < 100; ++it) {
        const double mid = std::sqrt(lo * hi);
        (choose(mid, pick) > budget ? lo : hi) = mid;
    }
    lambda = hi;
    choose(hi, pick);
    return pick;
}

// Side information for a plane: 5-byte records (big-endian index into the file's raster, then the
// exact byte) for the pixels where fixing the byte lowers the error by more than 5 bytes' worth.
std::vector<std::uint8_t> sideInformation(const PlaneTarget& t, const PlaneBytes& decoded, double lambda) {
    struct Fix {
        double gain;
        std::size_t f;
    };
    const Ptm& ptm = *t.ptm;
    const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height());
    std::vector<Fix> fixes;
    std::vector<double> gains(w);
    for (std::size_t row = 0; row < h; ++row) {  // file row `row` is image row h - 1 - row
        const float* x = ptm.plane(t.plane) + (h - 1 - row) * w;
        const std::size_t f0 = row * w;
        // The unweighted gains of a row first (a loop the compiler vectorises), then the weights of
        // the pixels that may pay: a coefficient plane's weight |C|² is at most 3.
        for (std::size_t i = 0; i < w; ++i) {
            const double value = double(x[i]) * t.factor + t.offset, now = value - double(decoded[f0 + i]),
                         fixed = value - double(t.bytes[f0 + i]);
            gains[i] = t.weightFactor * (now * now - fixed * fixed);
        }
        const double bound = t.colour ? 0.0 : 5 * lambda / 3;
        for (std::size_t i = 0; i < w; ++i) {
            if (!(gains[i] > bound)) continue;
            float weight;
            pixelWeights(ptm, t.colour, h - 1 - row, i, 1, &weight);
            if (const double g = double(weight) * gains[i]; g > 5 * lambda) fixes.push_back({g, f0 + i});
        }
    }
    std::sort(fixes.begin(), fixes.end(),
              [](const Fix& a, const Fix& b) { return a.gain > b.gain || (a.gain == b.gain && a.f < b.f); });
    std::vector<std::uint8_t> side;
    side.reserve(fixes.size() * 5);
    for (const Fix& fix : fixes) {
        const std::size_t f = fix.f;
        const std::uint8_t record[5] = {std::uint8_t(f >> 24), std::uint8_t(f >> 16), std::uint8_t(f >> 8),
                                        std::uint8_t(f), t.bytes[f]};
        side.insert(side.end(), record, record + 5);
    }
    return side;
}

// Whether a plane's side information pays for decoding the plane to find it: the net gain of the
// records (error saved less their bytes' price, as sideInformation counts them) on the sampled rows
// as the model decodes them, scaled to the plane, against kSideShare of the plane's error.
bool sideInformationPays(const PlaneTarget& t, const std::vector<std::uint8_t>& decodedSample, double lambda,
                         double planeError, const JpegSample& sample) {
    double gain = 0;
    for (std::size_t f = 0; f < decodedSample.size(); ++f) {
        const double now = t.sampleValues[f] - double(decodedSample[f]),
                     fixed = t.sampleValues[f] - double(t.sampleBytes[f]);
        const double g = double(t.sampleWeights[f]) * t.weightFactor * (now * now - fixed * fixed);
        if (g > 5 * lambda) gain += g - 5 * lambda;
    }
    return gain * sample.scale > kSideShare * planeError;
}

// Sum of squared differences between neighbours: what a JPEG spends its bytes on.
double roughness(const std::vector<std::uint8_t>& bytes, int width) {
    double sum = 0;
    for (std::size_t f = 1; f < bytes.size(); ++f) {
        const double dx = double(bytes[f]) - double(bytes[f - 1]);
        const double dy = f >= std::size_t(width) ? double(bytes[f]) - double(bytes[f - std::size_t(width)]) : 0.0;
        sum += dx * dx + dy * dy;
    }
    return sum;
}

bool sameGroup(const Ptm& ptm, int a, int b) { return isColourPlane(ptm.kind(), a) == isColourPlane(ptm.kind(), b); }

}  // namespace

JpegSample jpegSample(int width, int height) {
    JpegSample s;
    const std::size_t w = std::size_t(std::max(width, 1)), n = w * std::size_t(std::max(height, 0));
    const int strips = height / 8;  // whole strips (a partial last one is padded by the codec)
    const int patchWidth = std::min(width, kJpegPatchWidth), columns = (width - patchWidth) / 8 + 1;
    const std::size_t wanted = std::max(n / kJpegSampleFraction, kJpegMinSamplePixels),
                      patchPixels = std::size_t(8) * std::size_t(std::max(patchWidth, 1));
    const std::size_t count = (wanted + patchPixels - 1) / patchPixels;
    s.width = std::max(width, 0);
    if (n <= wanted || strips < 1 || count >= std::size_t(strips) * std::size_t(columns)) {
        for (int r = 0; r < height; ++r) s.segments.push_back({r, 0});
        return s;
    }
    // Patch i in the middle of its share of the strips, at a column spread by the golden ratio
    // (a fixed sequence: the sample does not depend on anything but the size).
    std::vector<std::pair<int, int>> patches;
    for (std::size_t i = 0; i < count; ++i) {
        const int strip = int((2 * i + 1) * std::size_t(strips) / (2 * count));
        const double spread = std::fmod((double(i) + 0.5) * 0.6180339887498949, 1.0);
        patches.push_back({strip, 8 * std::min(columns - 1, int(spread * columns))});
    }
    std::sort(patches.begin(), patches.end());  // raster order
    for (const auto& [strip, x] : patches)
        for (int r = 0; r < 8; ++r) s.segments.push_back({8 * strip + r, x});
    s.width = patchWidth;
    s.scale = double(n) / double(s.segments.size() * std::size_t(patchWidth));
    s.whole = false;
    return s;
}

std::vector<std::uint8_t> sampleRows(const std::uint8_t* plane, int width, const JpegSample& sample) {
    const std::size_t sw = std::size_t(sample.width);
    std::vector<std::uint8_t> out(sample.segments.size() * sw);
    for (std::size_t r = 0; r < sample.segments.size(); ++r) {
        const JpegSample::Segment& g = sample.segments[r];
        std::copy_n(plane + std::size_t(g.row) * std::size_t(width) + std::size_t(g.x), sw, out.data() + r * sw);
    }
    return out;
}

JpegPlaneSet encodeJpegPlanes(const Ptm& ptm, const std::array<ScaleBias, 6>& sb, int quality) {
    const int w = ptm.width();
    const JpegSample sample = jpegSample(w, ptm.height());
    const std::vector<PlaneTarget> targets = planeTargets(ptm, sb, sample);
    const std::vector<Quantiser> qualities = candidateQuantisers(quality);
    const auto sampled = [&](const PlaneBytes& plane) { return sampleRows(plane.data(), w, sample); };

    // 1. Every plane alone at every candidate quality; the budget is the nominal quality's total.
    std::vector<std::vector<Trial>> alone(kPlanes, std::vector<Trial>(qualities.size()));
    parallelFor(kPlanes * std::int64_t(qualities.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t k = begin; k < end; ++k) {
            const std::size_t p = std::size_t(k) / qualities.size(), i = std::size_t(k) % qualities.size();
            alone[p][i] = trialOf(targets[p], sampleCoding(targets[p], nullptr, false), qualities[i], sample);
        }
    });
    const std::size_t nominal =
        std::size_t(std::find(qualities.begin(), qualities.end(), Quantiser{quality, 0}) - qualities.begin());
    double budget = 0, uniformError = 0;
    for (const auto& a : alone) budget += a[nominal].bytes, uniformError += a[nominal].error;
    // The model's bytes are within ~2 % of libjpeg's (tests/format/test_jpeg_model.cpp), and the
    // file's estimate from the sample within 0.1-2.3 % (tablet1.ptm mirrored out to 512²-2048²):
    // aim 2 % lower, so the file stays within the nominal quality's size
    // (tests/format/test_jpeg_write.cpp).
    budget *= 1 - kSampledBudgetMargin;
    double lambda = 0;
    const std::vector<std::size_t> pick = allocate(alone, budget, lambda);
    std::vector<Trial> chosenTrial(kPlanes);
    std::vector<std::vector<std::uint8_t>> chosenSample(kPlanes);  // as the model decodes it
    parallelFor(kPlanes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t p = begin; p < end; ++p) {
            const std::size_t q = std::size_t(p);
            chosenTrial[q] = alone[q][pick[q]];
            chosenSample[q] = modelledSample(targets[q], sampleCoding(targets[q], nullptr, false), nullptr, false,
                                             chosenTrial[q].quantiser);
        }
    });
    std::vector<double> smoothness(kPlanes);
    for (int p = 0; p < kPlanes; ++p)
        smoothness[std::size_t(p)] = roughness(targets[std::size_t(p)].sampleBytes, sample.width);

    // 2. Prediction: each plane may be stored against another plane of its group (coefficients or
    // colours), decoded at that plane's chosen quality; a link is kept when it lowers
    // error + lambda · bytes. References are never predicted themselves (no chains, no cycles).
    struct Link {
        double gain;
        int plane, reference;
        bool invert;
    };
    std::vector<Link> links(kPlanes * kPlanes * 2, Link{0, -1, -1, false});
    parallelFor(kPlanes * kPlanes * 2, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t k = begin; k < end; ++k) {
            const int p = int(k / (kPlanes * 2)), r = int(k / 2 % kPlanes);
            const bool invert = k % 2 == 1;
            if (p == r || !sameGroup(ptm, p, r)) continue;
            const std::vector<std::uint8_t>& ref = chosenSample[std::size_t(r)];
            // Only residuals smoother than the plane can pay: skip the trial of the others.
            const std::vector<std::uint8_t>& bytes = targets[std::size_t(p)].sampleBytes;
            if (!(roughness(storedBytes(bytes, ref.data(), invert), sample.width) < smoothness[std::size_t(p)]))
                continue;
            const Trial& base = chosenTrial[std::size_t(p)];
            const Trial t = trialOf(targets[std::size_t(p)], sampleCoding(targets[std::size_t(p)], &ref, invert),
                                    base.quantiser, sample);
            const double gain = (base.error + lambda * base.bytes) - (t.error + lambda * t.bytes);
            if (gain > 0) links[std::size_t(k)] = {gain, p, r, invert};
        }
    });
    std::sort(links.begin(), links.end(), [](const Link& a, const Link& b) {
        return a.gain > b.gain ||
               (a.gain == b.gain && (a.plane < b.plane || (a.plane == b.plane && a.reference < b.reference)));
    });
    std::vector<Coding> coding(kPlanes);
    std::vector<bool> isReference(kPlanes, false);
    for (const Link& l : links) {
        if (l.plane < 0 || coding[std::size_t(l.plane)].reference >= 0 || isReference[std::size_t(l.plane)] ||
            coding[std::size_t(l.reference)].reference >= 0)
            continue;
        coding[std::size_t(l.plane)] = {l.reference, l.invert};
        isReference[std::size_t(l.reference)] = true;
    }

    // 3. The final planes: references (and unpredicted planes) first, as chosen; then each
    // predicted plane re-measured at every quality against its reference as decoded, and the
    // qualities of the predicted planes re-allocated within what is left of the budget.
    JpegPlaneSet set;
    set.quality = quality;
    set.transform.assign(kPlanes, 0);
    set.motionX.assign(kPlanes, 0);
    set.motionY.assign(kPlanes, 0);
    set.order.assign(kPlanes, 0);
    set.reference.assign(kPlanes, -1);
    set.streams.resize(kPlanes);
    set.side.resize(kPlanes);
    std::vector<int> predicted, alonePlanes;
    std::vector<Coded> final(kPlanes);
    double spent = 0, total = 0;
    for (int p = 0; p < kPlanes; ++p) {
        if (coding[std::size_t(p)].reference >= 0) {
            predicted.push_back(p);
            continue;
        }
        alonePlanes.push_back(p);
        spent += chosenTrial[std::size_t(p)].bytes, total += chosenTrial[std::size_t(p)].error;
    }
    // Codes plane p alone or against its reference's final decoded bytes, with its side
    // information when that pays (the reader predicts from a reference after its side information).
    const auto finishPlane = [&](std::size_t p, const Trial& trial, const std::vector<std::uint8_t>& modelled) {
        const Coding c = coding[p];
        const PlaneBytes* ref = c.reference >= 0 ? &final[std::size_t(c.reference)].decoded : nullptr;
        const bool side = !modelled.empty() && sideInformationPays(targets[p], modelled, lambda, trial.error, sample);
        final[p] = codePlane(targets[p], ref, c.invert, trial.quantiser, side || isReference[p]);
        set.side[p] = side ? sideInformation(targets[p], final[p].decoded, lambda) : std::vector<std::uint8_t>{};
        if (isReference[p])
            applySideInformation(final[p].decoded.data(), final[p].decoded.size(), set.side[p].data(),
                                 set.side[p].size());
    };
    parallelFor(std::int64_t(alonePlanes.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t j = begin; j < end; ++j) {
            const std::size_t p = std::size_t(alonePlanes[std::size_t(j)]);
            finishPlane(p, chosenTrial[p], chosenSample[p]);
        }
    });
    if (!predicted.empty()) {
        std::vector<std::vector<std::uint8_t>> refSample(kPlanes);
        for (const int p : predicted) {
            const int r = coding[std::size_t(p)].reference;
            if (refSample[std::size_t(r)].empty()) refSample[std::size_t(r)] = sampled(final[std::size_t(r)].decoded);
        }
        std::vector<SampleCoding> codings(predicted.size());
        for (std::size_t j = 0; j < predicted.size(); ++j) {
            const Coding c = coding[std::size_t(predicted[j])];
            codings[j] =
                sampleCoding(targets[std::size_t(predicted[j])], &refSample[std::size_t(c.reference)], c.invert);
        }
        std::vector<std::vector<Trial>> trials(predicted.size(), std::vector<Trial>(qualities.size()));
        parallelFor(
            std::int64_t(predicted.size() * qualities.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
                for (std::int64_t k = begin; k < end; ++k) {
                    const std::size_t j = std::size_t(k) / qualities.size(), i = std::size_t(k) % qualities.size();
                    trials[j][i] = trialOf(targets[std::size_t(predicted[j])], codings[j], qualities[i], sample);
                }
            });
        double restLambda = 0;
        const std::vector<std::size_t> restPick = allocate(trials, budget - spent, restLambda);
        for (std::size_t j = 0; j < predicted.size(); ++j) total += trials[j][restPick[j]].error;
        parallelFor(std::int64_t(predicted.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
            for (std::int64_t j = begin; j < end; ++j) {
                const std::size_t p = std::size_t(predicted[std::size_t(j)]);
                const Coding c = coding[p];
                const Trial& trial = trials[std::size_t(j)][restPick[std::size_t(j)]];
                const std::vector<std::uint8_t>& ref = refSample[std::size_t(c.reference)];
                finishPlane(p, trial,
                            modelledSample(targets[p], codings[std::size_t(j)], &ref, c.invert, trial.quantiser));
            }
        });
    }

    // Never worse than every plane alone at the nominal quality (the allocation is a convex-hull
    // choice and could in principle land above it): then exactly those planes, without side
    // information, so the file is also no larger than theirs.
    if (!(total <= uniformError)) {
        coding.assign(kPlanes, Coding{});
        isReference.assign(kPlanes, false);
        parallelFor(kPlanes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
            for (std::int64_t p = begin; p < end; ++p) finishPlane(std::size_t(p), alone[std::size_t(p)][nominal], {});
        });
    }

    int rank = 0;
    for (const bool references : {true, false})
        for (int p = 0; p < kPlanes; ++p)
            if ((coding[std::size_t(p)].reference < 0) == references) set.order[std::size_t(p)] = rank++;
    for (int p = 0; p < kPlanes; ++p) {
        set.reference[std::size_t(p)] = coding[std::size_t(p)].reference;
        set.transform[std::size_t(p)] = coding[std::size_t(p)].invert ? 1 : 0;
        set.streams[std::size_t(p)] = std::move(final[std::size_t(p)].stream);
    }
    return set;
}

}  // namespace ptm::detail
