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
// The choices are measured on a sample of block strips (jpegSample), not by coding whole planes:
// each plane is coded whole once, with what was chosen (and decoded once, for its side
// information and for the planes predicted from it), so writing costs about one encode and one
// decode per plane whatever the number of candidates.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "format/codec.hpp"
#include "format/quantise_kernels.hpp"
#include "parallel/parallel.hpp"

namespace ptm::detail {
namespace {

constexpr int kPlanes = 9;
// About 1/64 of the pixels, at least 2^15: a 512² plane is judged on 64 rows, a capture of
// 512×340 on 64 rows; trials then cost ~13·9 sample round trips, less than coding the planes once.
constexpr int kJpegSampleFraction = 64;
constexpr std::size_t kJpegMinSamplePixels = std::size_t(1) << 15;
constexpr double kSampledBudgetMargin = 0.02;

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
// lights, summed over the colour channels), per pixel in the file's raster, before the plane's own
// factor: |C|² for the coefficient planes, E[L²] for the colour planes.
struct PixelWeights {
    std::vector<float> colour, luminance;
};

PixelWeights pixelWeights(const Ptm& ptm) {
    const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height());
    PixelWeights out{std::vector<float>(w * h), std::vector<float>(w * h)};
    parallelFor(std::int64_t(h), std::max<std::int64_t>(1, (1 << 14) / std::int64_t(w)), Exec{},
                [&](std::int64_t begin, std::int64_t end) {
                    for (std::int64_t y = begin; y < end; ++y) {
                        const std::size_t q0 = std::size_t(y) * w,
                                          f0 = (h - 1 - std::size_t(y)) * w;  // the file's rows run bottom-up
                        quantiseKernels().colourWeights(ptm.plane(6) + q0, ptm.plane(7) + q0, ptm.plane(8) + q0, w,
                                                        out.colour.data() + f0);
                        const float *a0 = ptm.plane(0) + q0, *a1 = ptm.plane(1) + q0, *a2 = ptm.plane(2) + q0,
                                    *a3 = ptm.plane(3) + q0, *a4 = ptm.plane(4) + q0, *a5 = ptm.plane(5) + q0;
                        for (std::size_t i = 0; i < w; ++i) {
                            // A colour byte's error shows times the luminance: its mean square over the
                            // lights, Σ_jk moments[j][k]·a_j·a_k with the moments' non-zero entries.
                            const double b0 = a0[i], b1 = a1[i], b2 = a2[i], b3 = a3[i], b4 = a4[i], b5 = a5[i];
                            const double l2 = (b0 * b0 + b1 * b1) / 5 + 2 * b0 * b1 / 15 + b2 * b2 / 15 +
                                              (b3 * b3 + b4 * b4) / 3 + 2 * (b0 + b1) * b5 / 3 + b5 * b5;
                            out.luminance[f0 + i] = float(l2);
                        }
                    }
                });
    return out;
}

// One plane in the file's raster: the bytes a raw file holds, and (from the PTM, not stored) the
// exact value in byte units (unrounded, unclipped) and the weight of a byte's error there.
struct PlaneTarget {
    std::vector<std::uint8_t> bytes;
    const Ptm* ptm = nullptr;
    int plane = 0;
    double factor = 0, offset = 0,
           weightFactor = 0;  // value = x · factor + offset; weight = pixel weight · weightFactor
    const std::vector<float>* weights = nullptr;
    // The sampled rows, one after the other: the bytes, the exact values and the pixel weights.
    std::vector<std::uint8_t> sampleBytes;
    std::vector<double> sampleValues;
    std::vector<float> sampleWeights;
};

std::vector<PlaneTarget> planeTargets(const Ptm& ptm, const std::array<ScaleBias, 6>& sb, const PixelWeights& weights,
                                      const JpegSample& sample) {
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
                t.factor = 255.0, t.offset = 0, t.weightFactor = 1, t.weights = &weights.luminance;
            } else {
                // A coefficient byte is `scale` file units, shown times the colour and its basis term.
                t.factor = 255.0 / double(s.scale), t.offset = s.bias;
                t.weightFactor = kHemisphereMoments[p][p] * double(s.scale) * double(s.scale);
                t.weights = &weights.colour;
            }
            const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height());
            t.sampleBytes = sampleRows(t.bytes.data(), ptm.width(), sample);
            t.sampleValues.reserve(t.sampleBytes.size());
            t.sampleWeights.reserve(t.sampleBytes.size());
            for (const int row : sample.rows) {  // file row `row` is image row h - 1 - row
                const float* x = ptm.plane(t.plane) + (h - 1 - std::size_t(row)) * w;
                const float* wt = t.weights->data() + std::size_t(row) * w;
                for (std::size_t i = 0; i < w; ++i) t.sampleValues.push_back(double(x[i]) * t.factor + t.offset);
                t.sampleWeights.insert(t.sampleWeights.end(), wt, wt + w);
            }
        }
    });
    return targets;
}

// The weighted error of the sampled rows decoded as `decoded`, scaled to the whole plane.
double sampleErrorOf(const PlaneTarget& t, const std::uint8_t* decoded, const JpegSample& sample) {
    const std::size_t w = std::size_t(t.ptm->width());
    double sum = 0;
    for (std::size_t r = 0, f0 = 0; r < sample.rows.size(); ++r, f0 += w) {
        double rowSum = 0;
        for (std::size_t i = f0; i < f0 + w; ++i) {
            const double e = t.sampleValues[i] - double(decoded[i]);
            rowSum += double(t.sampleWeights[i]) * e * e;
        }
        sum += rowSum;
    }
    return sum * t.weightFactor * sample.scale;
}

// How a plane is stored: alone, or as its difference from the decoded plane `reference`
// (inverted to 255 - ref when `invert`).
struct Coding {
    int reference = -1;
    bool invert = false;
};

// The plane's predictor as the reader forms it from the decoded reference.
int predictorAt(const std::vector<std::uint8_t>* ref, bool invert, std::size_t f) {
    if (!ref) return 128;
    return invert ? 255 - int((*ref)[f]) : int((*ref)[f]);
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

// The JPEG of `target` stored against `predictor` (per pixel, what the reader adds back),
// and the plane the reader decodes from it (before side information).
struct Coded {
    std::vector<std::uint8_t> stream, decoded;
};
Coded codeBytes(const std::vector<std::uint8_t>& target, const std::vector<std::uint8_t>* ref, bool invert,
                Quantiser quantiser, int width, int height) {
    const std::size_t n = target.size();
    std::vector<std::uint8_t> stored(n);
    // The reader adds ref - 128 (or 127 - ref) with 8-bit wrap-around; the residual is clipped
    // to a byte rather than wrapped, since a wrapped residual would jump by 256 and cost a JPEG dearly.
    for (std::size_t f = 0; f < n; ++f)
        stored[f] = std::uint8_t(std::clamp(int(target[f]) - predictorAt(ref, invert, f) + 128, 0, 255));
    JpegRoundTrip trip = jpegRoundTrip(std::move(stored), width, height, quantiser.quality, quantiser.flatStep);
    std::vector<std::uint8_t>& decoded = trip.bytes;  // reused: the stored bytes are no longer needed
    for (std::size_t f = 0; f < n; ++f)
        decoded[f] = std::uint8_t(int(trip.decoded[f]) + predictorAt(ref, invert, f) - 128);
    return {std::move(trip.stream), std::move(decoded)};
}

// Target t's sampled rows predicted from refSample (the reference's sampled rows as the reader
// decodes them; nullptr: alone) with `quantiser`.
Trial trialOf(const PlaneTarget& t, const std::vector<std::uint8_t>* refSample, bool invert, Quantiser quantiser,
              const JpegSample& sample) {
    const int width = t.ptm->width();
    const Coded c = codeBytes(t.sampleBytes, refSample, invert, quantiser, width, int(sample.rows.size()));
    return {quantiser, estimatedJpegBytes(c.stream, sample), sampleErrorOf(t, c.decoded.data(), sample)};
}

// The whole plane coded with `quantiser` (ref: the reference as the reader decodes it).
Coded codePlane(const PlaneTarget& t, const std::vector<std::uint8_t>* ref, bool invert, Quantiser quantiser) {
    return codeBytes(t.bytes, ref, invert, quantiser, t.ptm->width(), t.ptm->height());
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
std::vector<std::uint8_t> sideInformation(const PlaneTarget& t, const std::vector<std::uint8_t>& decoded,
                                          double lambda) {
    struct Fix {
        double gain;
        std::size_t f;
    };
    const Ptm& ptm = *t.ptm;
    const std::size_t w = std::size_t(ptm.width()), h = std::size_t(ptm.height());
    const float* weights = t.weights->data();
    std::vector<Fix> fixes;
    std::vector<double> gains(w);
    for (std::size_t row = 0; row < h; ++row) {  // file row `row` is image row h - 1 - row
        const float* x = ptm.plane(t.plane) + (h - 1 - row) * w;
        const std::size_t f0 = row * w;
        // The gains of a row first (a loop the compiler vectorises), then the few that pay.
        for (std::size_t i = 0; i < w; ++i) {
            const double value = double(x[i]) * t.factor + t.offset, now = value - double(decoded[f0 + i]),
                         fixed = value - double(t.bytes[f0 + i]);
            gains[i] = double(weights[f0 + i]) * t.weightFactor * (now * now - fixed * fixed);
        }
        for (std::size_t i = 0; i < w; ++i)
            if (gains[i] > 5 * lambda) fixes.push_back({gains[i], f0 + i});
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
    const std::size_t wanted = std::max(n / kJpegSampleFraction, kJpegMinSamplePixels);
    const int count = int(std::min<std::size_t>(std::size_t(strips), (wanted + 8 * w - 1) / (8 * w)));
    if (n <= wanted || count >= strips) {
        s.rows.resize(std::size_t(std::max(height, 0)));
        std::iota(s.rows.begin(), s.rows.end(), 0);
        return s;
    }
    for (int i = 0; i < count; ++i) {
        const int strip = int((2 * std::int64_t(i) + 1) * strips / (2 * std::int64_t(count)));  // centred in its share
        for (int r = 0; r < 8; ++r) s.rows.push_back(8 * strip + r);
    }
    s.scale = double(height) / double(s.rows.size());
    s.whole = false;
    return s;
}

std::vector<std::uint8_t> sampleRows(const std::uint8_t* plane, int width, const JpegSample& sample) {
    std::vector<std::uint8_t> out(sample.rows.size() * std::size_t(width));
    for (std::size_t r = 0; r < sample.rows.size(); ++r)
        std::copy_n(plane + std::size_t(sample.rows[r]) * std::size_t(width), std::size_t(width),
                    out.data() + r * std::size_t(width));
    return out;
}

double estimatedJpegBytes(const std::vector<std::uint8_t>& stream, const JpegSample& sample) {
    if (sample.whole) return double(stream.size());
    // The entropy-coded data runs from the end of the start-of-scan segment to the end marker.
    std::size_t pos = 2;  // after SOI
    while (pos + 4 <= stream.size() && stream[pos] == 0xFF) {
        const std::size_t length = std::size_t(stream[pos + 2]) << 8 | stream[pos + 3];
        const bool scan = stream[pos + 1] == 0xDA;
        pos += 2 + length;
        if (scan) break;
    }
    const double headers = double(std::min(pos, stream.size())) + 2;
    return headers + std::max(0.0, double(stream.size()) - headers) * sample.scale;
}

JpegPlaneSet encodeJpegPlanes(const Ptm& ptm, const std::array<ScaleBias, 6>& sb, int quality) {
    const int w = ptm.width();
    const JpegSample sample = jpegSample(w, ptm.height());
    const PixelWeights weights = pixelWeights(ptm);
    const std::vector<PlaneTarget> targets = planeTargets(ptm, sb, weights, sample);
    const std::vector<Quantiser> qualities = candidateQuantisers(quality);
    const auto sampled = [&](const std::vector<std::uint8_t>& plane) { return sampleRows(plane.data(), w, sample); };

    // 1. Every plane alone at every candidate quality; the budget is the nominal quality's total.
    std::vector<std::vector<Trial>> alone(kPlanes, std::vector<Trial>(qualities.size()));
    parallelFor(kPlanes * std::int64_t(qualities.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t k = begin; k < end; ++k) {
            const std::size_t p = std::size_t(k) / qualities.size(), i = std::size_t(k) % qualities.size();
            alone[p][i] = trialOf(targets[p], nullptr, false, qualities[i], sample);
        }
    });
    const std::size_t nominal =
        std::size_t(std::find(qualities.begin(), qualities.end(), Quantiser{quality, 0}) - qualities.begin());
    double budget = 0, uniformError = 0;
    for (const auto& a : alone) budget += a[nominal].bytes, uniformError += a[nominal].error;
    // A sampled plane's bytes are estimated within ~1.5 % (measured on the shared captures and
    // tablet1.ptm): aim that much lower, so the file stays within the nominal quality's size.
    if (!sample.whole) budget *= 1 - kSampledBudgetMargin;
    double lambda = 0;
    const std::vector<std::size_t> pick = allocate(alone, budget, lambda);
    std::vector<Trial> chosenTrial(kPlanes);
    std::vector<Coded> chosen(kPlanes);
    parallelFor(kPlanes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t p = begin; p < end; ++p) {
            chosenTrial[std::size_t(p)] = alone[std::size_t(p)][pick[std::size_t(p)]];
            chosen[std::size_t(p)] =
                codePlane(targets[std::size_t(p)], nullptr, false, chosenTrial[std::size_t(p)].quantiser);
        }
    });
    std::vector<double> smoothness(kPlanes);
    for (int p = 0; p < kPlanes; ++p) smoothness[std::size_t(p)] = roughness(targets[std::size_t(p)].sampleBytes, w);

    // 2. Prediction: each plane may be stored against another plane of its group (coefficients or
    // colours), decoded at that plane's chosen quality; a link is kept when it lowers
    // error + lambda · bytes. References are never predicted themselves (no chains, no cycles).
    struct Link {
        double gain;
        int plane, reference;
        bool invert;
    };
    std::vector<std::vector<std::uint8_t>> chosenSample(kPlanes);
    for (int p = 0; p < kPlanes; ++p) chosenSample[std::size_t(p)] = sampled(chosen[std::size_t(p)].decoded);
    std::vector<Link> links(kPlanes * kPlanes * 2, Link{0, -1, -1, false});
    parallelFor(kPlanes * kPlanes * 2, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t k = begin; k < end; ++k) {
            const int p = int(k / (kPlanes * 2)), r = int(k / 2 % kPlanes);
            const bool invert = k % 2 == 1;
            if (p == r || !sameGroup(ptm, p, r)) continue;
            const std::vector<std::uint8_t>& ref = chosenSample[std::size_t(r)];
            // Only residuals smoother than the plane can pay: skip the JPEG trial of the others.
            const std::vector<std::uint8_t>& bytes = targets[std::size_t(p)].sampleBytes;
            std::vector<std::uint8_t> residual(ref.size());
            for (std::size_t f = 0; f < ref.size(); ++f)
                residual[f] = std::uint8_t(std::clamp(int(bytes[f]) - predictorAt(&ref, invert, f) + 128, 0, 255));
            if (!(roughness(residual, w) < smoothness[std::size_t(p)])) continue;
            const Trial& base = chosenTrial[std::size_t(p)];
            const Trial t = trialOf(targets[std::size_t(p)], &ref, invert, base.quantiser, sample);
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
        final[std::size_t(p)] = std::move(chosen[std::size_t(p)]);
        spent += chosenTrial[std::size_t(p)].bytes, total += chosenTrial[std::size_t(p)].error;
    }
    // The reader predicts from a reference after its side information is applied.
    parallelFor(std::int64_t(alonePlanes.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t j = begin; j < end; ++j) {
            const std::size_t p = std::size_t(alonePlanes[std::size_t(j)]);
            set.side[p] = sideInformation(targets[p], final[p].decoded, lambda);
            if (isReference[p])
                applySideInformation(final[p].decoded.data(), final[p].decoded.size(), set.side[p].data(),
                                     set.side[p].size());
        }
    });
    if (!predicted.empty()) {
        std::vector<std::vector<std::uint8_t>> refSample(kPlanes);
        for (const int p : predicted) {
            const int r = coding[std::size_t(p)].reference;
            if (refSample[std::size_t(r)].empty()) refSample[std::size_t(r)] = sampled(final[std::size_t(r)].decoded);
        }
        std::vector<std::vector<Trial>> trials(predicted.size(), std::vector<Trial>(qualities.size()));
        parallelFor(
            std::int64_t(predicted.size() * qualities.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
                for (std::int64_t k = begin; k < end; ++k) {
                    const std::size_t j = std::size_t(k) / qualities.size(), i = std::size_t(k) % qualities.size();
                    const Coding c = coding[std::size_t(predicted[j])];
                    trials[j][i] = trialOf(targets[std::size_t(predicted[j])], &refSample[std::size_t(c.reference)],
                                           c.invert, qualities[i], sample);
                }
            });
        double restLambda = 0;
        const std::vector<std::size_t> restPick = allocate(trials, budget - spent, restLambda);
        for (std::size_t j = 0; j < predicted.size(); ++j) total += trials[j][restPick[j]].error;
        parallelFor(std::int64_t(predicted.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
            for (std::int64_t j = begin; j < end; ++j) {
                const int p = predicted[std::size_t(j)];
                const Coding c = coding[std::size_t(p)];
                final[std::size_t(p)] = codePlane(targets[std::size_t(p)], &final[std::size_t(c.reference)].decoded,
                                                  c.invert, qualities[restPick[std::size_t(j)]]);
            }
        });
    }

    // Never worse than every plane alone at the nominal quality (the allocation is a convex-hull
    // choice and could in principle land above it).
    if (!(total <= uniformError)) {
        parallelFor(kPlanes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
            for (std::int64_t p = begin; p < end; ++p)
                final[std::size_t(p)] = codePlane(targets[std::size_t(p)], nullptr, false, Quantiser{quality, 0});
        });
        for (int p = 0; p < kPlanes; ++p) coding[std::size_t(p)] = {}, set.side[std::size_t(p)].clear();
        predicted.assign(std::size_t(kPlanes), 0);
        std::iota(predicted.begin(), predicted.end(), 0);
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
    parallelFor(std::int64_t(predicted.size()), 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t j = begin; j < end; ++j) {
            const std::size_t p = std::size_t(predicted[std::size_t(j)]);
            set.side[p] = sideInformation(targets[p], final[p].decoded, lambda);
        }
    });
    return set;
}

}  // namespace ptm::detail
