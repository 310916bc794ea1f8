// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internals shared by the .ptm readers and writers: payload layouts, byte <-> float
// conversion (flipping the file's bottom-up rows to top-first), the JPEG plane codec.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <new>
#include <span>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/exec.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"

namespace ptm::detail {

/// make(), an allocation of `bytes` for `what`, or a ptm::Error naming `source` when memory cannot
/// hold it: an honest file too large for this machine gets a message, not a bare std::bad_alloc.
template <typename Make>
auto allocateOrRefuse(Make make, std::uint64_t bytes, const std::string& what, const std::string& source) {
    try {
        return make();
    } catch (const std::bad_alloc&) {
        throw Error(what + " (" + std::to_string(bytes >> 20) + " MB) does not fit in memory", source);
    }
}

bool isJpegFormat(FileFormat f);
/// Number of JPEG streams of a JPEG format (9 or 18).
int jpegStreamCount(FileFormat f);

/// Where the bytes of one plane sit in a payload: pixel (x, fileRow) is at
/// offset + (fileRow * width + x) * pixelStride; file row 0 is the image's bottom row.
struct PlaneLayout {
    std::size_t offset = 0;
    std::size_t pixelStride = 1;
};

/// The uncompressed layout of every plane of `header`'s format and version (LRGB 1.2:
/// a0..a5 block then RGB block; LRGB 1.0/1.1: 9 bytes interleaved; RGB: R, G, B blocks of a0..a5).
std::vector<PlaneLayout> rawLayout(const PtmHeader& header);
/// Payload bytes of an uncompressed format (9 or 18 bytes per pixel).
std::uint64_t rawPayloadBytes(const PtmHeader& header);

/// True when plane p of a PTM of this kind holds colour (LRGB planes 6..8) rather than a coefficient.
inline bool isColourPlane(PtmFormat kind, int p) { return kind == PtmFormat::Lrgb && p >= 6; }
/// The coefficient index a0..a5 of a coefficient plane p (its scale/bias slot); not for colour planes.
inline int coefficientOf(PtmFormat kind, int p) { return kind == PtmFormat::Lrgb ? p : p % 6; }

/// Converts the bytes of every plane (at payload + layout[p]) to float units in `out`,
/// flipping rows, with the scale/bias of `info` for coefficient planes.
void bytesToPlanes(const FileInfo& info, const std::uint8_t* payload, const std::vector<PlaneLayout>& layout, Ptm& out,
                   const Exec& exec);

/// Decodes the JPEG planes of a JPEG_LRGB / JPEG_RGB payload into `out`.
void decodeJpegPayload(const PtmHeader& header, std::span<const std::uint8_t> payload, const std::string& name,
                       Ptm& out, const Exec& exec);

/// How encodeJpeg quantises and codes: the standard table scaled to `quality`, or one step
/// `flatStep` > 0 for every frequency; optimised Huffman tables (a second pass) or the standard ones.
struct JpegEncoding {
    int quality = 90;
    int flatStep = 0;
    bool optimizeCoding = true;
};
/// The core's one JPEG encoder: width x height pixels of `components` bytes (1: grey; 3: RGB,
/// coded as 4:4:4 YCbCr with the luminance table for every component), rows `rowStride` bytes
/// apart, as a baseline JPEG (libjpeg's accurate integer DCT).
std::vector<std::uint8_t> encodeJpeg(const std::uint8_t* pixels, int width, int height, std::size_t rowStride,
                                     int components, const JpegEncoding& encoding);
/// The core's one JPEG decoder: exactly width x height pixels of `components` bytes into `out`
/// (1: a grayscale, baseline stream only; 3: RGB, a grayscale stream repeated). Throws
/// ptm::Error "<name>: <what>: ..." for a corrupt stream, a libjpeg warning or another size.
void decodeJpeg(std::span<const std::uint8_t> stream, int components, int width, int height, std::uint8_t* out,
                const std::string& name, const std::string& what);
/// The size of a JPEG from its header only (a stream of 1 or 3 components).
void jpegSize(std::span<const std::uint8_t> stream, int& width, int& height, const std::string& name,
              const std::string& what);

/// Decodes one grayscale JPEG stream to exactly width x height bytes in `out` (libjpeg's
/// accurate integer IDCT). Throws ptm::Error "<name>: <what>: ..." for a corrupt stream,
/// a libjpeg warning, more than one component, non-baseline coding or another size.
void decodeGrayJpeg(std::span<const std::uint8_t> stream, int width, int height, std::uint8_t* out,
                    const std::string& name, const std::string& what);
/// Encodes width x height bytes (rows in the order given) as a baseline grayscale JPEG, with the
/// standard table scaled to `quality`, or with one quantisation step `flatStep` > 0 for every frequency.
std::vector<std::uint8_t> encodeGrayJpeg(const std::uint8_t* pixels, int width, int height, int quality,
                                         int flatStep = 0);

/// Everything a JPEG .ptm stores besides the header's first six lines, for building files
/// (the writer, and tests/seeds that need prediction or side information).
struct JpegPlaneSet {
    int quality = 95;
    std::vector<int> transform, motionX, motionY, order, reference;
    std::vector<std::vector<std::uint8_t>> streams;  ///< compressed plane, per plane
    std::vector<std::vector<std::uint8_t>> side;     ///< side information, per plane
};
/// Applies side information (5-byte records: a big-endian pixel index into the plane's raster,
/// then the byte that replaces the value there; indices beyond the plane are ignored).
void applySideInformation(std::uint8_t* plane, std::size_t n, const std::uint8_t* side, std::size_t bytes);
/// The lines of a JPEG header after the bias line, then the planes with their side data.
void appendJpegPayload(const JpegPlaneSet& set, std::vector<std::uint8_t>& out);

/// The first six header lines (version, format, width, height, scale, bias), LF-terminated.
void appendBaseHeader(const FileInfo& info, int width, int height, std::vector<std::uint8_t>& out);

/// Per-coefficient scale and bias for values in [lo, hi] (file units, 0..255 luminance).
/// The range is widened to include 0 so the bias lands in 0..255 without clamping; the
/// integer bias and the float scale are chosen so every value in the range maps to a byte
/// with error <= scale / 2. A zero range gives scale 1, bias 0.
/// The largest coefficient magnitude (file units, scale · |byte - bias|) a .ptm may hold: the
/// reader rejects scales beyond it, so the writer refuses to produce them.
constexpr double kMaxFileCoefficient = 1e30;
struct ScaleBias {
    float scale = 1;
    int bias = 0;
};
ScaleBias chooseScaleBias(double lo, double hi);
/// True when `ptm` carries the scales/biases of a file it was read from (not the defaults).
bool readFromFile(const Ptm& ptm);
/// Squared error (file units²) of writing the values xs (file units) with sb and reading them
/// back, each weighted by weights[i].
double quantisationError(std::span<const float> xs, std::span<const float> weights, ScaleBias sb);
/// How chooseAll searches JPEG_LRGB ranges: from the tails of the judged values' order, with exact
/// sums only where its model of the rounding error cannot decide (what the writer uses), or by a
/// whole sort and exact sums at every candidate (the reference the first must agree with).
enum class RangeSearch { Tails, FullSort };
/// The scale and bias of each coefficient a .ptm of `ptm` is written with: those minimising the
/// written file's error (weighted by colour for LRGB), clipping outliers when that lowers it;
/// jpegQuality > 0: for JPEG_LRGB planes of that quality, confirmed by the JPEG model on a sample.
/// Throws ptm::Error naming the plane and pixel for non-finite or unrepresentably large values.
std::array<ScaleBias, 6> chooseAll(const Ptm& ptm, int jpegQuality = 0, RangeSearch search = RangeSearch::Tails);

/// Quantises plane `p` of `ptm` (float units, top row first) into dst + layout (rows
/// bottom-up). Coefficient planes use `sb`; colour planes store round(clamp(c, 0, 1) * 255).
void planeToBytes(const Ptm& ptm, int p, ScaleBias sb, std::uint8_t* dst, PlaneLayout layout);
/// The scale and bias plane p is quantised with: its coefficient's, or none for colour planes.
inline ScaleBias planeScaleBias(PtmFormat kind, int p, const std::array<ScaleBias, 6>& sb) {
    return isColourPlane(kind, p) ? ScaleBias{} : sb[std::size_t(coefficientOf(kind, p))];
}
/// Rows y0 .. y0+rows-1 of plane p as bytes, bottom-up (file order) from dst, pixelStride apart.
void planeRowsToBytes(const Ptm& ptm, int p, ScaleBias sb, int y0, int rows, std::uint8_t* dst,
                      std::size_t pixelStride);

/// Index in the file's raster (rows bottom-up) of the Ptm's pixel q.
std::size_t fileIndexOf(const Ptm& ptm, std::size_t q);
/// Weighted squared error (file units²) of pixel q of plane p when the reader gets `byte` there.
double byteError(const Ptm& ptm, int p, ScaleBias sb, std::size_t q, std::uint8_t byte, float weight);

/// The pixels of a plane (file raster, rows bottom-up) on which the JPEG writers estimate its cost
/// and error without coding it: patches of 8 rows by (up to) 64 columns, whole 8x8 blocks spread
/// evenly over the plane, about 1/kJpegSampleFraction of its pixels and at least
/// kJpegMinSamplePixels (jpeg_write.cpp). They form one image `width` pixels wide, patch below
/// patch, which a JPEG codes as it codes them inside the plane (a patch's blocks in order); small
/// planes are sampled whole, row by row.
struct JpegSample {
    struct Segment {
        int row = 0, x = 0;  ///< the file row and first column of one row of the sample image
    };
    std::vector<Segment> segments;  ///< the sample image's rows
    int width = 0;                  ///< pixels per segment
    double scale = 1;               ///< the plane's pixels per sampled pixel
    bool whole = true;              ///< every row, in order
};
JpegSample jpegSample(int width, int height);
/// The sample image of a plane in the file's raster (`width` its row length).
std::vector<std::uint8_t> sampleRows(const std::uint8_t* plane, int width, const JpegSample& sample);

/// The planes of a JPEG_LRGB file of `ptm` written with the scales/biases `sb` at nominal quality
/// `quality` (jpeg_write.cpp): per-plane qualities, prediction and side information chosen by
/// modelled error per byte (jpeg_model.hpp) within the bytes of a file of uniform quality `quality`.
JpegPlaneSet encodeJpegPlanes(const Ptm& ptm, const std::array<ScaleBias, 6>& sb, int quality);

/// Receives consecutive pieces of a file's bytes.
using ByteSink = std::function<void(std::span<const std::uint8_t>)>;
/// Writes the bytes `produce` hands to its sink to `path` atomically (temporary file +
/// rename); if `produce` or a write throws, nothing is left behind.
void writeFileAtomically(const std::string& path, const std::function<void(const ByteSink&)>& produce);

/// The first min(file size, maxBytes) bytes of `path`; `fileSize` receives the whole size.
std::vector<std::uint8_t> readFilePrefix(const std::string& path, std::size_t maxBytes, std::uint64_t& fileSize);

/// parsePtmHeader on the first bytes of a file of `fileSize` bytes: the payload sizes are
/// checked against fileSize. Throws HeaderPrefixTooShort when the header runs past the prefix.
PtmHeader parsePtmHeaderPrefix(std::span<const std::uint8_t> prefix, std::uint64_t fileSize, const std::string& name);

/// The raw (uncompressed) payload of `h`'s format, in pieces of about 1 MB, quantised with `sb`.
void streamRawPayload(const Ptm& ptm, const PtmHeader& h, const std::array<ScaleBias, 6>& sb, const ByteSink& sink);

}  // namespace ptm::detail
