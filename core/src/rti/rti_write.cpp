// SPDX-License-Identifier: Apache-2.0
// HSH .rti writing: the byte layout decodeRti (rti.cpp) and RTIViewer read.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <span>
#include <string>

#include "format/codec.hpp"
#include "rti/rti_internal.hpp"
#include "format/quantise_kernels.hpp"
#include "format/text.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/rti.hpp"

namespace ptm {
namespace {

void checkGrid(int terms, std::span<const float> scale, std::span<const float> bias) {
    if (scale.size() != std::size_t(terms) || bias.size() != std::size_t(terms))
        throw Error("HSH scale/bias: expected " + std::to_string(terms) + " of each");
    for (int t = 0; t < terms; ++t)
        if (!std::isfinite(scale[t]) || !std::isfinite(bias[t]) || scale[t] < 0)
            throw Error("HSH term " + std::to_string(t) + ": scale must be finite and >= 0, bias finite");
        else if (std::max(std::abs(double(bias[t])), std::abs(double(bias[t]) + scale[t])) >
                 detail::kMaxFileCoefficient)
            throw Error("HSH term " + std::to_string(t) + ": scale " + detail::shortNumber(scale[t]) + " and bias " +
                        detail::shortNumber(bias[t]) + " give coefficients too large for a float");
}

void checkRti(const Rti& rti) {
    if (rti.width < 1 || rti.height < 1 || rti.width > Ptm::kMaxDimension || rti.height > Ptm::kMaxDimension)
        throw Error("HSH image size " + std::to_string(rti.width) + "x" + std::to_string(rti.height) +
                    " is not in 1.." + std::to_string(Ptm::kMaxDimension));
    if (rti.bands != 1 && rti.bands != 3)
        throw Error("an HSH .rti has 1 (gray) or 3 (R, G, B) colour bands, this one " + std::to_string(rti.bands));
    if (rti.terms != 1 && rti.terms != 4 && rti.terms != 9)
        throw Error(std::to_string(rti.terms) + " HSH terms: expected 1, 4 or 9 (order 1..3)");
    const std::size_t expected = rti.pixelCount() * std::size_t(rti.bands) * std::size_t(rti.terms);
    if (rti.coeffs.size() != expected)
        throw Error("HSH coefficients: " + std::to_string(rti.coeffs.size()) + " values for " +
                    std::to_string(expected));
    if (!rti.scale.empty() || !rti.bias.empty()) checkGrid(rti.terms, rti.scale, rti.bias);
    // The same bound decodeRti enforces on a file's grid: what we write must read back.
    static const char* bandNames[] = {"R", "G", "B"};
    for (int b = 0; b < rti.bands; ++b)
        for (int t = 0; t < rti.terms; ++t) {
            const float* p = rti.plane(b, t);
            for (std::size_t k = 0; k < rti.pixelCount(); ++k)
                if (!(std::abs(double(p[k])) <= detail::kMaxFileCoefficient))
                    throw Error("HSH plane " + std::string(bandNames[b]) + ".h" + std::to_string(t) + " at pixel (" +
                                std::to_string(k % std::size_t(rti.width)) + ", " +
                                std::to_string(k / std::size_t(rti.width)) + ") holds " +
                                (std::isfinite(p[k])
                                     ? "a coefficient too large for the file (" + detail::shortNumber(p[k]) +
                                           ", beyond " + detail::shortNumber(detail::kMaxFileCoefficient) + ")"
                                     : std::string("a non-finite value")));
        }
}

void putFloat(std::vector<std::uint8_t>& out, float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(bits >> (8 * k)));
}

}  // namespace

std::vector<std::uint8_t> detail::rtiPrefix(int width, int height, int bands, int terms, std::span<const float> scale,
                                            std::span<const float> bias) {
    checkGrid(terms, scale, bias);
    const std::string header = "#HSH1.2\n3\n" + std::to_string(width) + " " + std::to_string(height) + " " +
                               std::to_string(bands) + "\n" + std::to_string(terms) + " 2 1\n";
    std::vector<std::uint8_t> out(header.begin(), header.end());
    for (float s : scale) putFloat(out, s);
    for (float b : bias) putFloat(out, b);
    return out;
}

std::vector<std::uint8_t> encodeRti(const Rti& rti) {
    checkRti(rti);
    const int terms = rti.terms;
    const std::size_t pixels = rti.pixelCount();
    std::vector<float> scale = rti.scale, bias = rti.bias;
    if (scale.empty()) {
        // No grid given: each term's range over all bands and pixels.
        scale.assign(std::size_t(terms), 0.0f), bias.assign(std::size_t(terms), 0.0f);
        for (int t = 0; t < terms; ++t) {
            float lo = INFINITY, hi = -INFINITY;
            for (int b = 0; b < rti.bands; ++b) {
                const float* p = rti.plane(b, t);
                const detail::PlaneRange r = detail::quantiseKernels().range(p, pixels);
                // A zero extreme keeps the sign std::minmax_element gives it (the first smallest,
                // the last largest value): the bias goes to the file as a float.
                const float mn = r.lo == 0 ? *std::find(p, p + pixels, 0.0f) : r.lo;
                const float mx =
                    r.hi == 0 ? *std::find(std::make_reverse_iterator(p + pixels), std::make_reverse_iterator(p), 0.0f)
                              : r.hi;
                lo = std::min(lo, mn), hi = std::max(hi, mx);
            }
            bias[t] = lo, scale[t] = hi - lo;
        }
    }
    std::vector<std::uint8_t> out = detail::rtiPrefix(rti.width, rti.height, rti.bands, terms, scale, bias);
    const std::size_t perPixel = std::size_t(rti.bands) * std::size_t(terms);
    const std::size_t start = out.size();
    out.resize(start + pixels * perPixel);
    std::uint8_t* dst = out.data() + start;
    for (int b = 0; b < rti.bands; ++b)
        for (int t = 0; t < terms; ++t) {
            const float* p = rti.plane(b, t);
            const float inv = scale[t] > 0 ? 255.0f / scale[t] : 0.0f;
            detail::quantiseKernels().rtiToBytes(p, pixels, bias[t], inv, dst + std::size_t(b * terms + t), perPixel);
        }
    // What we hand out must read back as the image it claims to be.
    const Rti back = decodeRti(out, "<encoded .rti>");
    if (back.width != rti.width || back.height != rti.height || back.terms != terms || back.bands != rti.bands)
        throw Error("internal: the encoded .rti does not decode to its own size");
    return out;
}

void writeRti(const std::string& path, const Rti& rti) {
    const std::vector<std::uint8_t> bytes = [&] {
        try {
            return encodeRti(rti);
        } catch (const Error& e) {
            throw Error(e.reason(), path);
        }
    }();
    writeFileAtomically(path, bytes);
}

}  // namespace ptm
