// SPDX-License-Identifier: Apache-2.0
#pragma once
// Small hand-made .ptm and .rti files for the format tests (no binary fixtures in the repo); the
// synthetic PTMs themselves come from the test-support library (ptm_test/synthetic.hpp).

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "format/codec.hpp"
#include "ptm/format.hpp"
#include "ptm/model.hpp"
#include "ptm_test/synthetic.hpp"

namespace ptm::test {

using Bytes = std::vector<std::uint8_t>;

inline Bytes bytesOf(const std::string& s) { return Bytes(s.begin(), s.end()); }
inline Bytes concat(Bytes a, const Bytes& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

using ::ptm::test::smoothPtm;

/// The six header lines of a .ptm with scale 1 and bias 0 (byte b -> coefficient b/255).
inline std::string baseHeader(const std::string& format, int w, int h, const std::string& version = "PTM_1.2") {
    return version + "\n" + format + "\n" + std::to_string(w) + "\n" + std::to_string(h) +
           "\n1 1 1 1 1 1\n0 0 0 0 0 0\n";
}

/// A raw LRGB / RGB file whose payload byte k is (k * 7 + 3) mod 256 (every byte distinct per position).
inline Bytes rawFile(const std::string& format, int w, int h, int bytesPerPixel,
                     const std::string& version = "PTM_1.2") {
    Bytes payload(std::size_t(w) * h * bytesPerPixel);
    for (std::size_t k = 0; k < payload.size(); ++k) payload[k] = std::uint8_t(k * 7 + 3);
    return concat(bytesOf(baseHeader(format, w, h, version)), payload);
}

/// A plane made of constant 8x8 blocks: lossless through JPEG at quality 100, so prediction
/// and side information can be checked exactly. `salt` varies the pattern between planes.
inline Bytes blockPlane(int w, int h, int salt) {
    Bytes plane(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            plane[std::size_t(y) * w + x] = std::uint8_t((x / 8) * 37 + (y / 8) * 91 + salt * 53);
    return plane;
}

/// A JPEG .ptm built from given *stored* rasters (file row order) and prediction settings.
struct JpegSpec {
    std::string format = "PTM_FORMAT_JPEG_LRGB";
    int w = 16, h = 16, quality = 100;
    std::vector<Bytes> stored;  ///< per plane, the raster to JPEG-encode
    std::vector<int> transform, order, reference;
    std::vector<Bytes> side;
    std::vector<Bytes> streams;  ///< when set, used as the compressed planes instead of encoding `stored`
};

inline Bytes jpegFile(const JpegSpec& s) {
    const int n = int(s.stored.size());
    detail::JpegPlaneSet set;
    set.quality = s.quality;
    set.transform = s.transform.empty() ? std::vector<int>(n, 0) : s.transform;
    set.motionX.assign(n, 0);
    set.motionY.assign(n, 0);
    set.order = s.order;
    if (set.order.empty())
        for (int i = 0; i < n; ++i) set.order.push_back(i);
    set.reference = s.reference.empty() ? std::vector<int>(n, -1) : s.reference;
    set.streams = s.streams;
    if (set.streams.empty())
        for (const Bytes& plane : s.stored)
            set.streams.push_back(detail::encodeGrayJpeg(plane.data(), s.w, s.h, s.quality));
    set.side = s.side.empty() ? std::vector<Bytes>(n) : s.side;
    Bytes out = bytesOf(baseHeader(s.format, s.w, s.h));
    detail::appendJpegPayload(set, out);
    return out;
}

/// Float value a byte stands for in files made by baseHeader (scale 1, bias 0).
inline float unit(int byte) { return units::coeffFromByte(byte, 1.0f, 0); }

inline void appendFloat(Bytes& b, float f) { ::ptm::test::appendFloatLE(b, f); }

/// A w x h HSH .rti with 3 bands and `terms` terms (default header: #HSH1.2 comment, CRLF);
/// scale of term t = 1 + t, bias = -t/2; byte of (pixel k, band b, term t) = (k*31 + b*7 + t*3) mod 256.
inline Bytes rtiFile(int w, int h, int terms, const std::string& header = {}) {
    ::ptm::test::RtiLayout l;
    l.width = w, l.height = h, l.terms = terms, l.header = header;
    for (int t = 0; t < terms; ++t) l.scale.push_back(1.0f + float(t)), l.bias.push_back(-0.5f * float(t));
    return ::ptm::test::rtiBytes(l, [&](int x, int y, int band, int t) { return (y * w + x) * 31 + band * 7 + t * 3; });
}

/// A small valid file of every variant the reader decodes (also the fuzzer's seed corpus).
struct NamedFile {
    std::string name;
    Bytes bytes;
};
inline std::vector<NamedFile> sampleFiles() {
    std::vector<NamedFile> files;
    const Ptm lrgb = smoothPtm(8, 6, PtmFormat::Lrgb), rgb = smoothPtm(8, 6, PtmFormat::Rgb);
    WriteParams o;
    files.push_back({"lrgb12.ptm", encodePtm(lrgb, o)});
    o.version = "PTM_1.1";
    files.push_back({"lrgb11.ptm", encodePtm(lrgb, o)});
    files.push_back({"rgb.ptm", encodePtm(rgb)});
    o = {};
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = 75;
    files.push_back({"jpeg_lrgb.ptm", encodePtm(lrgb, o)});
    JpegSpec predicted;  // ranks, prediction, inversion and side information
    for (int i = 0; i < 9; ++i) predicted.stored.push_back(blockPlane(16, 16, i));
    predicted.order = {1, 0, 2, 3, 4, 5, 6, 7, 8};
    predicted.reference = {-1, -1, 0, 1, -1, -1, -1, -1, -1};
    predicted.transform = {0, 0, 1, 0, 0, 0, 0, 0, 0};
    predicted.side.assign(9, {});
    predicted.side[3] = {0, 0, 0, 4, 99, 0, 0, 9, 9, 1};
    files.push_back({"jpeg_lrgb_predicted.ptm", jpegFile(predicted)});
    JpegSpec rgbSpec;
    rgbSpec.format = "PTM_FORMAT_JPEG_RGB";
    rgbSpec.w = rgbSpec.h = 8;
    for (int i = 0; i < 18; ++i) rgbSpec.stored.push_back(blockPlane(8, 8, i));
    files.push_back({"jpeg_rgb.ptm", jpegFile(rgbSpec)});
    return files;
}

}  // namespace ptm::test
