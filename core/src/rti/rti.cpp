// SPDX-License-Identifier: Apache-2.0
// HSH .rti (Universal RTI) reading and relighting.
#include "ptm/rti.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "format/codec.hpp"
#include "format/text.hpp"
#include "parallel/parallel.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "rti/rti_internal.hpp"

namespace ptm {
namespace {

float littleEndianFloat(const std::uint8_t* p) {
    const std::uint32_t bits =
        std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

// Rows of at least ~64K coefficients per chunk.
std::int64_t rowGrain(int width) { return std::max<std::int64_t>(1, (1 << 16) / std::max(width, 1)); }

}  // namespace

// Here beside the reader: the default-mode relight in this file needs it too.
void detail::checkRelightableRti(const Rti& rti) {
    if ((rti.bands != 1 && rti.bands != 3) || rti.terms < 1 || rti.terms > 9 || rti.pixelCount() == 0 ||
        rti.coeffs.size() != rti.pixelCount() * std::size_t(rti.bands) * std::size_t(rti.terms))
        throw Error("relightRti: not a valid HSH image (1 or 3 bands of 1..9 terms)");
}

Rti decodeRti(std::span<const std::uint8_t> bytes, const std::string& name) {
    if (bytes.empty()) throw Error("empty file", name);
    detail::HeaderLines in(bytes, name);
    in.skipBom();
    while (in.peekStartsWith('#')) in.next("comment");

    const auto type = in.next("type");
    in.expectCount(type, 1, "type", "number");
    if (in.integer(type[0], "type", -1000000, 1000000) != 3)
        in.fail("type", "RTI type " + detail::quoted(type[0]) + " is not supported (only 3, hemispherical harmonics)");

    const auto size = in.next("size");
    in.expectCount(size, 3, "size", "numbers (width height bands)");
    Rti r;
    r.width = int(in.integer(size[0], "width", 1, Ptm::kMaxDimension));
    r.height = int(in.integer(size[1], "height", 1, Ptm::kMaxDimension));
    r.bands = int(in.integer(size[2], "bands", 1, 1000000));
    if (r.bands != 1 && r.bands != 3)
        in.fail("bands", std::to_string(r.bands) + " colour bands are not supported (only 1, gray, or 3, R G B)");

    const auto basis = in.next("basis");
    in.expectCount(basis, 3, "basis", "numbers (terms basis-type element-size)");
    r.terms = int(in.integer(basis[0], "terms", 1, 1000000));
    if (r.terms != 1 && r.terms != 4 && r.terms != 9)
        in.fail("terms", std::to_string(r.terms) + " terms are not supported (HSH of order 1..3: 1, 4 or 9)");
    in.integer(basis[1], "basis type", -1000000, 1000000);
    if (in.integer(basis[2], "element size", -1000000, 1000000) != 1)
        in.fail("element size", "only 1-byte coefficients are supported, the file has " + std::string(basis[2]));

    const std::size_t header = in.position();
    const std::size_t tableBytes = 2 * 4 * std::size_t(r.terms);
    const std::uint64_t payload =
        std::uint64_t(r.width) * std::uint64_t(r.height) * std::uint64_t(r.bands) * std::uint64_t(r.terms);
    if (tableBytes + payload > in.remaining())
        in.fail("payload", "truncated: a " + std::to_string(r.width) + "x" + std::to_string(r.height) + " image of " +
                               std::to_string(r.bands) + " bands x " + std::to_string(r.terms) + " terms needs " +
                               std::to_string(tableBytes + payload) + " bytes after the header, the file has " +
                               std::to_string(in.remaining()));
    std::vector<float> scale(std::size_t(r.terms)), bias(std::size_t(r.terms));
    for (int t = 0; t < r.terms; ++t) {
        scale[t] = littleEndianFloat(bytes.data() + header + 4 * std::size_t(t));
        bias[t] = littleEndianFloat(bytes.data() + header + 4 * std::size_t(r.terms + t));
        if (!std::isfinite(scale[t]) || !std::isfinite(bias[t]))
            in.fail("scale", "term " + std::to_string(t) + " has a non-finite scale or bias");
        // Decoded values span bias .. bias + scale: refuse a grid whose values a float cannot hold
        // (or that our writer would never produce) rather than hand out infinities.
        const double largest = std::max(std::abs(double(bias[t])), std::abs(double(bias[t]) + double(scale[t])));
        if (largest > detail::kMaxFileCoefficient)
            in.fail("scale", "term " + std::to_string(t) + ": scale " + detail::shortNumber(scale[t]) + " and bias " +
                                 detail::shortNumber(bias[t]) + " give coefficients too large for a float (beyond " +
                                 detail::shortNumber(detail::kMaxFileCoefficient) + ")");
    }

    r.scale = scale;
    r.bias = bias;
    const std::uint8_t* src = bytes.data() + header + tableBytes;
    const std::size_t pixels = r.pixelCount(), perPixel = std::size_t(r.bands) * std::size_t(r.terms);
    detail::allocateOrRefuse([&] { r.coeffs.resize(pixels * perPixel); }, 4 * std::uint64_t(pixels * perPixel),
                             "a " + std::to_string(r.width) + "x" + std::to_string(r.height) + " HSH image", name);
    detail::parallelFor(r.height, rowGrain(r.width * int(perPixel)), Exec{}, [&](std::int64_t y0, std::int64_t y1) {
        for (std::size_t k = std::size_t(y0) * r.width; k < std::size_t(y1) * r.width; ++k)
            for (std::size_t j = 0; j < perPixel; ++j) {
                const std::size_t t = j % std::size_t(r.terms);
                r.coeffs[j * pixels + k] = float(src[k * perPixel + j]) / 255.0f * scale[t] + bias[t];
            }
    });
    return r;
}

Rti readRti(const std::string& path) { return decodeRti(readFileBytes(path), path); }

std::array<float, 9> hshBasis(Vec3 light) {
    const Vec3 l = normalized(light);
    constexpr double pi = std::numbers::pi;
    double phi = std::atan2(double(l.y), double(l.x));
    if (phi < 0) phi += 2 * pi;
    const double c = std::clamp(double(l.z), 0.0, 1.0);
    const double s = std::sqrt(std::max(0.0, c - c * c));  // as Universal RTI viewers evaluate it
    const double cp = std::cos(phi), sp = std::sin(phi), c2p = std::cos(2 * phi), s2p = std::sin(2 * phi);
    return {float(1 / std::sqrt(2 * pi)),
            float(std::sqrt(6 / pi) * cp * s),
            float(std::sqrt(3 / (2 * pi)) * (2 * c - 1)),
            float(std::sqrt(6 / pi) * sp * s),
            float(std::sqrt(30 / pi) * c2p * (c * c - c)),
            float(std::sqrt(30 / pi) * cp * (2 * c - 1) * s),
            float(std::sqrt(5 / (2 * pi)) * (1 - 6 * c + 6 * c * c)),
            float(std::sqrt(30 / pi) * sp * (2 * c - 1) * s),
            float(std::sqrt(30 / pi) * s2p * (c * c - c))};
}

std::vector<float> detail::relightRtiDefault(const Rti& rti, Vec3 light, const Exec& exec) {
    detail::checkRelightableRti(rti);
    const std::array<float, 9> h = hshBasis(light);
    const std::size_t pixels = rti.pixelCount();
    std::vector<float> out(pixels * 3);
    detail::parallelFor(rti.height, rowGrain(rti.width), exec, [&](std::int64_t y0, std::int64_t y1) {
        const std::size_t k0 = std::size_t(y0) * rti.width, k1 = std::size_t(y1) * rti.width;
        for (int b = 0; b < rti.bands; ++b) {
            // Term by term over a row range: contiguous planes, vectorisable.
            for (std::size_t k = k0; k < k1; ++k) out[k * 3 + b] = 0;
            for (int t = 0; t < rti.terms; ++t) {
                const float* p = rti.plane(b, t);
                for (std::size_t k = k0; k < k1; ++k) out[k * 3 + b] += p[k] * h[t];
            }
            for (std::size_t k = k0; k < k1; ++k) out[k * 3 + b] = std::clamp(out[k * 3 + b], 0.0f, 1.0f);
        }
        // A gray (1-band) image repeats its band in G and B, as in the enhancement modes.
        for (int b = rti.bands; b < 3; ++b)
            for (std::size_t k = k0; k < k1; ++k) out[k * 3 + b] = out[k * 3];
    });
    return out;
}

}  // namespace ptm
