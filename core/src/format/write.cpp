// .ptm writing: scale/bias choice, quantisation, LRGB / RGB / JPEG_LRGB payloads.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>

#include "format/codec.hpp"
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

void planeToBytes(const Ptm& ptm, int p, ScaleBias sb, std::uint8_t* dst, PlaneLayout layout) {
    const int w = ptm.width(), h = ptm.height();
    const bool colour = isColourPlane(ptm.kind(), p);
    const double factor = colour ? 255.0 : 255.0 / double(sb.scale);
    const double offset = colour ? 0.0 : double(sb.bias);
    for (int y = 0; y < h; ++y) {
        const float* src = ptm.plane(p) + std::size_t(y) * w;
        std::uint8_t* row = dst + layout.offset + std::size_t(h - 1 - y) * w * layout.pixelStride;
        for (int x = 0; x < w; ++x) {
            const double q = std::clamp(double(src[x]) * factor + offset, 0.0, 255.0);
            row[std::size_t(x) * layout.pixelStride] = std::uint8_t(q + 0.5);
        }
    }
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

FileFormat resolveFormat(const Ptm& ptm, const WriteOptions& o) {
    const FileFormat f = o.format != FileFormat::Unknown ? o.format
                                                          : (ptm.kind() == Kind::Lrgb ? FileFormat::Lrgb
                                                                                      : FileFormat::Rgb);
    const bool ok = ptm.kind() == Kind::Lrgb ? (f == FileFormat::Lrgb || f == FileFormat::JpegLrgb)
                                             : f == FileFormat::Rgb;
    if (!ok)
        throw Error(std::string("cannot write ") + (ptm.kind() == Kind::Lrgb ? "an LRGB" : "an RGB") +
                        " PTM as " + fileFormatName(f) +
                        " (writable: LRGB PTMs as PTM_FORMAT_LRGB or PTM_FORMAT_JPEG_LRGB, RGB PTMs as "
                        "PTM_FORMAT_RGB)",
                    {}, "format");
    return f;
}

void checkOptions(const Ptm& ptm, FileFormat f, const WriteOptions& o) {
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

// Per-coefficient range over every plane holding that coefficient (RGB: all three channels
// share the 6 scales and biases), in file units.
std::array<ScaleBias, 6> chooseAll(const Ptm& ptm) {
    std::array<double, 6> lo, hi;
    lo.fill(0.0);
    hi.fill(0.0);
    std::array<bool, 6> seen{};
    for (int p = 0; p < ptm.planes(); ++p) {
        if (isColourPlane(ptm.kind(), p)) continue;
        const int i = coefficientOf(ptm.kind(), p);
        const auto [mn, mx] = std::minmax_element(ptm.plane(p), ptm.plane(p) + ptm.pixelCount());
        if (!seen[i]) lo[i] = *mn, hi[i] = *mx, seen[i] = true;
        lo[i] = std::min(lo[i], double(*mn));
        hi[i] = std::max(hi[i], double(*mx));
    }
    std::array<ScaleBias, 6> sb;
    for (int i = 0; i < 6; ++i) sb[i] = chooseScaleBias(lo[i] * 255.0, hi[i] * 255.0);
    return sb;
}

void checkFinite(const Ptm& ptm) {
    for (int p = 0; p < ptm.planes(); ++p) {
        const float* d = ptm.plane(p);
        if (!std::all_of(d, d + ptm.pixelCount(), [](float v) { return std::isfinite(v); }))
            throw Error("plane " + std::to_string(p) + " holds NaN or infinite values", {}, "coefficients");
    }
}

}  // namespace
}  // namespace detail

std::vector<std::uint8_t> encodePtm(const Ptm& ptm, const WriteOptions& options) {
    using namespace detail;
    const FileFormat format = resolveFormat(ptm, options);
    checkOptions(ptm, format, options);
    checkFinite(ptm);

    const std::array<ScaleBias, 6> sb = chooseAll(ptm);
    PtmHeader h;
    h.width = ptm.width();
    h.height = ptm.height();
    h.kind = ptm.kind();
    h.info.version = options.version;
    h.info.format = format;
    for (int i = 0; i < 6; ++i) h.info.scale[i] = sb[i].scale, h.info.bias[i] = sb[i].bias;

    std::vector<std::uint8_t> out;
    appendBaseHeader(h.info, h.width, h.height, out);
    const int planes = ptm.planes();
    const auto scaleBiasOf = [&](int p) {
        return isColourPlane(ptm.kind(), p) ? ScaleBias{} : sb[coefficientOf(ptm.kind(), p)];
    };

    if (format != FileFormat::JpegLrgb) {
        const std::size_t header = out.size();
        out.resize(header + rawPayloadBytes(h));
        const std::vector<PlaneLayout> layout = rawLayout(h);
        parallelFor(planes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
            for (std::int64_t p = begin; p < end; ++p)
                planeToBytes(ptm, int(p), scaleBiasOf(int(p)), out.data() + header, layout[p]);
        });
        return out;
    }

    // JPEG_LRGB: every plane stands alone (order 0..8, no reference, no transform).
    JpegPlaneSet set;
    set.quality = options.jpegQuality;
    set.transform.assign(9, 0);
    set.motionX.assign(9, 0);
    set.motionY.assign(9, 0);
    set.order.resize(9);
    std::iota(set.order.begin(), set.order.end(), 0);
    set.reference.assign(9, -1);
    set.streams.resize(9);
    set.side.resize(9);
    parallelFor(planes, 1, Exec{}, [&](std::int64_t begin, std::int64_t end) {
        std::vector<std::uint8_t> bytes(ptm.pixelCount());
        for (std::int64_t p = begin; p < end; ++p) {
            planeToBytes(ptm, int(p), scaleBiasOf(int(p)), bytes.data(), {0, 1});
            set.streams[p] = encodeGrayJpeg(bytes.data(), ptm.width(), ptm.height(), options.jpegQuality);
        }
    });
    appendJpegPayload(set, out);
    return out;
}

void writePtm(const std::string& path, const Ptm& ptm, const WriteOptions& options) {
    std::vector<std::uint8_t> bytes;
    try {
        bytes = encodePtm(ptm, options);
    } catch (const Error& e) {
        throw Error(e.reason(), path, e.field());
    }
    writeFileAtomically(path, bytes);
}

}  // namespace ptm
