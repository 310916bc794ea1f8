// SPDX-License-Identifier: Apache-2.0
// Parsing and validation of the .ptm text header (docs/format.md, "Reading .ptm").
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "format/codec.hpp"
#include "format/text.hpp"

namespace ptm {
namespace detail {

bool isJpegFormat(FileFormat f) { return f == FileFormat::JpegLrgb || f == FileFormat::JpegRgb; }
int jpegStreamCount(FileFormat f) { return f == FileFormat::JpegRgb ? 18 : 9; }

std::uint64_t rawPayloadBytes(const PtmHeader& h) {
    return std::uint64_t(h.width) * std::uint64_t(h.height) * std::uint64_t(planeCount(h.kind));
}

namespace {

FileFormat parseFormat(std::string_view token, const HeaderLines& in) {
    struct Entry {
        const char* name;
        FileFormat format;
        const char* unsupported;  // why we refuse it, or nullptr
    };
    static constexpr Entry table[] = {
        {"PTM_FORMAT_LRGB", FileFormat::Lrgb, nullptr},
        {"PTM_FORMAT_RGB", FileFormat::Rgb, nullptr},
        {"PTM_FORMAT_JPEG_LRGB", FileFormat::JpegLrgb, nullptr},
        {"PTM_FORMAT_JPEG_RGB", FileFormat::JpegRgb, nullptr},
        {"PTM_FORMAT_LUM", FileFormat::Lum,
         "luminance-only PTMs (PTM_FORMAT_LUM) are not supported: no sample file or reader in use fixes the "
         "layout of their chroma bytes"},
        {"PTM_FORMAT_PTM_LUT", FileFormat::PtmLut, "lookup-table PTMs (PTM_FORMAT_PTM_LUT) are not supported"},
        {"PTM_FORMAT_PTM_C_LUT", FileFormat::PtmCLut,
         "compressed lookup-table PTMs (PTM_FORMAT_PTM_C_LUT) are not supported"},
        {"PTM_FORMAT_JPEGLS_RGB", FileFormat::JpegLsRgb, "JPEG-LS PTMs (PTM_FORMAT_JPEGLS_RGB) are not supported"},
        {"PTM_FORMAT_JPEGLS_LRGB", FileFormat::JpegLsLrgb, "JPEG-LS PTMs (PTM_FORMAT_JPEGLS_LRGB) are not supported"},
    };
    for (const Entry& e : table)
        if (token == e.name) {
            if (e.unsupported) in.fail("format", e.unsupported);
            return e.format;
        }
    in.fail("format", "unknown format " + quoted(token));
}

int parseDimension(std::string_view token, const char* field, const HeaderLines& in) {
    return int(in.integer(token, field, 1, Ptm::kMaxDimension));
}

std::vector<int> intLine(HeaderLines& in, const char* field, std::size_t count, std::int64_t lo, std::int64_t hi) {
    const auto tokens = in.next(field);
    in.expectCount(tokens, count, field, "numbers");
    std::vector<int> values(count);
    for (std::size_t i = 0; i < count; ++i) values[i] = int(in.integer(tokens[i], field, lo, hi));
    return values;
}

// The 8 lines after the bias line of a JPEG .ptm, and the checks that need all of them.
void parseJpegLines(HeaderLines& in, PtmHeader& h) {
    const int n = jpegStreamCount(h.info.format);
    const std::size_t un = std::size_t(n);
    const auto quality = in.next("JPEG quality");
    in.expectCount(quality, 1, "JPEG quality", "number");
    // Informational only (decoding does not need it), so any integer is accepted.
    h.info.jpegQuality =
        int(in.integer(quality[0], "JPEG quality", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));

    h.transform = intLine(in, "transform", un, -1000000, 1000000);
    for (int i = 0; i < n; ++i) {
        if (h.transform[i] == 2)
            in.fail("transform",
                    "plane " + std::to_string(i) + " uses motion compensation (transform 2), which is not supported");
        if (h.transform[i] != 0 && h.transform[i] != 1)
            in.fail("transform", "plane " + std::to_string(i) + " has transform " + std::to_string(h.transform[i]) +
                                     " (expected 0 = none or 1 = inversion)");
    }
    h.motionX = intLine(in, "motion vector x", un, -1000000, 1000000);
    h.motionY = intLine(in, "motion vector y", un, -1000000, 1000000);

    h.order = intLine(in, "order", un, 0, n - 1);
    std::vector<int> sorted = h.order;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < n; ++i)
        if (sorted[i] != i) in.fail("order", "not a permutation of 0.." + std::to_string(n - 1));

    h.reference = intLine(in, "reference", un, -1, n - 1);
    for (int i = 0; i < n; ++i) {
        const int r = h.reference[i];
        if (r >= 0 && h.order[r] >= h.order[i])
            in.fail("reference", "plane " + std::to_string(i) + " (rank " + std::to_string(h.order[i]) +
                                     ") refers to plane " + std::to_string(r) + " of rank " +
                                     std::to_string(h.order[r]) + ", which is not decoded before it");
    }

    h.compressedSize =
        intLine(in, "compressed size", un, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    h.sideSize =
        intLine(in, "side information size", un, std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    std::int64_t total = 0;
    for (int i = 0; i < n; ++i) {
        if (h.compressedSize[i] <= 0)
            in.fail("compressed size", "plane " + std::to_string(i) + " has size " +
                                           std::to_string(h.compressedSize[i]) + " (must be positive)");
        if (h.sideSize[i] < 0 || h.sideSize[i] % 5 != 0)
            in.fail("side information size", "plane " + std::to_string(i) + " has " + std::to_string(h.sideSize[i]) +
                                                 " bytes (must be a non-negative multiple of 5)");
        total += std::int64_t(h.compressedSize[i]) + h.sideSize[i];
    }
    const std::int64_t available = std::int64_t(in.remaining());
    if (total > available)
        in.fail("compressed size", "the planes need " + std::to_string(total) +
                                       " bytes after the header but the "
                                       "file has " +
                                       std::to_string(available) + " (truncated payload)");
    // A baseline Huffman JPEG spends at least 2 bits on each 8x8 block (1-bit DC and EOB codes),
    // so a stream of S bytes holds at most 256*S pixels: refuse sizes the streams cannot hold
    // before allocating width x height planes.
    const std::uint64_t pixels = std::uint64_t(h.width) * std::uint64_t(h.height);
    for (int i = 0; i < n; ++i)
        if (pixels > 256u * std::uint64_t(h.compressedSize[i]))
            in.fail("compressed size", "plane " + std::to_string(i) + ": " + std::to_string(h.compressedSize[i]) +
                                           " bytes cannot hold a " + std::to_string(h.width) + "x" +
                                           std::to_string(h.height) + " JPEG plane");
}

}  // namespace
}  // namespace detail

PtmHeader parsePtmHeader(std::span<const std::uint8_t> bytes, const std::string& name) {
    return detail::parsePtmHeaderPrefix(bytes, bytes.size(), name);
}

PtmHeader detail::parsePtmHeaderPrefix(std::span<const std::uint8_t> bytes, std::uint64_t fileSize,
                                       const std::string& name) {
    using namespace detail;
    if (fileSize == 0) throw Error("empty file", name);
    HeaderLines in(bytes, fileSize, name);
    in.skipBom();
    // Check the magic before looking for a newline, so binary files fail with a clear message.
    static constexpr char magic[] = "PTM_";
    const std::size_t start = in.position();
    if (bytes.size() - start < 4 || std::memcmp(bytes.data() + start, magic, 4) != 0)
        throw Error("not a PTM file (it does not start with a PTM_1.x version line)", name);

    PtmHeader h;
    h.info.fileBytes = std::size_t(fileSize);
    const auto version = in.next("version");
    if (version.size() != 1 || (version[0] != "PTM_1.0" && version[0] != "PTM_1.1" && version[0] != "PTM_1.2"))
        in.fail("version", "unsupported version line " + quoted(version[0]) +
                               (version.size() > 1 ? " followed by other text" : "") +
                               " (expected exactly PTM_1.0, PTM_1.1 or PTM_1.2)");
    h.info.version = std::string(version[0]);

    const auto format = in.next("format");
    in.expectCount(format, 1, "format", "word");
    h.info.format = parseFormat(format[0], in);
    h.kind =
        (h.info.format == FileFormat::Rgb || h.info.format == FileFormat::JpegRgb) ? PtmFormat::Rgb : PtmFormat::Lrgb;

    // Width and height: on two lines, or both on one (the format note allows it).
    const auto dims = in.next("width");
    if (dims.size() == 2) {
        h.width = parseDimension(dims[0], "width", in);
        h.height = parseDimension(dims[1], "height", in);
    } else {
        in.expectCount(dims, 1, "width", "number (or width and height)");
        h.width = parseDimension(dims[0], "width", in);
        const auto height = in.next("height");
        in.expectCount(height, 1, "height", "number");
        h.height = parseDimension(height[0], "height", in);
    }

    const auto scales = in.next("scale");
    in.expectCount(scales, 6, "scale", "scales");
    const auto biases = in.next("bias");
    in.expectCount(biases, 6, "bias", "biases");
    for (int i = 0; i < 6; ++i) {
        h.info.scale[i] = in.finiteFloat(scales[i], "scale");
        // Biases outside 0..255 are tolerated; the cap keeps (byte - bias) * scale exact in float.
        h.info.bias[i] = int(in.integer(biases[i], "bias", -(1 << 24), 1 << 24));
        const double largest =
            double(std::abs(h.info.scale[i])) * std::max(std::abs(h.info.bias[i]), std::abs(255 - h.info.bias[i]));
        if (largest > kMaxFileCoefficient)
            in.fail("scale", "scale " + quoted(scales[i]) + " gives coefficients too large for a float");
    }

    if (isJpegFormat(h.info.format)) {
        parseJpegLines(in, h);
    } else if (rawPayloadBytes(h) > in.remaining()) {
        in.fail("payload", "truncated: " + std::to_string(h.width) + "x" + std::to_string(h.height) + " " +
                               fileFormatName(h.info.format) + " needs " + std::to_string(rawPayloadBytes(h)) +
                               " bytes after the header, the file has " + std::to_string(in.remaining()));
    }
    h.info.headerBytes = in.position();
    return h;
}

PtmHeader readPtmHeader(const std::string& path) {
    // Only the header is read (headers are a few hundred bytes; blank lines between header
    // lines can make them longer, so the prefix grows until it holds the header); the payload's
    // size is checked against the file's size.
    for (std::size_t prefix = std::size_t(64) << 10;; prefix *= 4) {
        std::uint64_t fileSize = 0;
        const std::vector<std::uint8_t> bytes = detail::readFilePrefix(path, prefix, fileSize);
        try {
            return detail::parsePtmHeaderPrefix(bytes, fileSize, path);
        } catch (const detail::HeaderPrefixTooShort&) {
            // the file changed size between reads, or the header is longer: read more
        }
    }
}

}  // namespace ptm
