#pragma once
// Synthetic fixtures shared by the plugin's tests (ptm_oiio_testtool for the tool runs, and
// test_oiio_plugin in-process): small PTMs written by the core's writer, a hand-made HSH .rti
// (core reads RTIs but does not write them) and damaged variants of them.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/model.hpp"

namespace ptmkit::oiio_ptm::test {

namespace fs = std::filesystem;

/// A smooth LRGB PTM whose relit images change visibly with the light: a dome-shaped L with a
/// tilt that varies across the image, and a colour ramp.
inline ptm::Ptm syntheticLrgb(int w, int h) {
    ptm::Ptm p(w, h, ptm::Kind::Lrgb);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float u = (float(x) + 0.5f) / float(w), v = (float(y) + 0.5f) / float(h);
            const float a[9] = {-0.35f + 0.1f * u, -0.3f - 0.1f * v, 0.15f * (u - v), 0.5f * (u - 0.5f),
                                0.5f * (0.5f - v), 0.75f + 0.2f * u * v, u, v, 0.3f + 0.4f * u * v};
            for (int k = 0; k < 9; ++k) p.at(k, x, y) = a[k];
        }
    return p;
}

/// An RGB PTM: the LRGB polynomial scaled per channel by the colour ramp.
inline ptm::Ptm syntheticRgb(int w, int h) {
    const ptm::Ptm l = syntheticLrgb(w, h);
    ptm::Ptm p(w, h, ptm::Kind::Rgb);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                for (int i = 0; i < 6; ++i)
                    p.at(ptm::rgbCoeffPlane(c, i), x, y) =
                        l.at(i, x, y) * l.at(ptm::lrgbColourPlane(c), x, y) * 1.2f;
    return p;
}

inline void appendFloatLE(std::vector<std::uint8_t>& out, float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(bits >> (8 * i)));
}

/// A small HSH .rti (there is no RTI writer in core; the layout is in docs/format.md):
/// comment, type 3, "w h 3", "9 2 1", 9 scales, 9 biases, then per pixel, per band, per term one byte.
inline std::vector<std::uint8_t> syntheticRti(int w, int h) {
    const std::string header = "#HSH1.2\r\n3\r\n" + std::to_string(w) + " " + std::to_string(h) + " 3\r\n9 2 1\r\n";
    std::vector<std::uint8_t> out(header.begin(), header.end());
    for (int t = 0; t < 9; ++t) appendFloatLE(out, t == 0 ? 3.0f : 1.0f);     // scales
    for (int t = 0; t < 9; ++t) appendFloatLE(out, t == 0 ? 0.0f : -0.5f);    // biases
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int b = 0; b < 3; ++b)
                for (int t = 0; t < 9; ++t) {
                    const int base = t == 0 ? 60 + 40 * b : 128 + (t % 2 ? 1 : -1) * (x * 90 / w - y * 50 / h);
                    out.push_back(std::uint8_t(std::clamp(base, 0, 255)));
                }
    return out;
}

inline void writeBytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
    ptm::writeFileAtomically(path.string(), bytes);
}

inline std::vector<std::uint8_t> withReplaced(std::vector<std::uint8_t> bytes, const std::string& from,
                                       const std::string& to) {
    const std::string s(bytes.begin(), bytes.end());
    const std::size_t at = s.find(from);
    if (at == std::string::npos) throw ptm::Error("fixture: '" + from + "' not found in the header");
    bytes.erase(bytes.begin() + std::ptrdiff_t(at), bytes.begin() + std::ptrdiff_t(at + from.size()));
    bytes.insert(bytes.begin() + std::ptrdiff_t(at), to.begin(), to.end());
    return bytes;
}

/// Writes every fixture into `dir`: good ones (lrgb.ptm 24x16, rgb.ptm 20x12, jpeg.ptm 32x16,
/// v11.ptm 12x8, big.ptm 128x96, hsh.rti 16x10) and damaged ones (see the end).
inline void makeFixtures(const fs::path& dir) {
    fs::create_directories(dir);
    const ptm::Ptm lrgb = syntheticLrgb(24, 16);
    const std::vector<std::uint8_t> lrgbBytes = ptm::encodePtm(lrgb);
    writeBytes(dir / "lrgb.ptm", lrgbBytes);
    ptm::writePtm((dir / "rgb.ptm").string(), syntheticRgb(20, 12));
    ptm::WriteOptions jpeg;
    jpeg.format = ptm::FileFormat::JpegLrgb;
    jpeg.jpegQuality = 90;
    const std::vector<std::uint8_t> jpegBytes = ptm::encodePtm(syntheticLrgb(32, 16), jpeg);
    writeBytes(dir / "jpeg.ptm", jpegBytes);
    ptm::WriteOptions v11;
    v11.version = "PTM_1.1";
    ptm::writePtm((dir / "v11.ptm").string(), syntheticLrgb(12, 8), v11);
    ptm::writePtm((dir / "big.ptm").string(), syntheticLrgb(128, 96));  // for the viewer test
    const std::vector<std::uint8_t> rti = syntheticRti(16, 10);
    writeBytes(dir / "hsh.rti", rti);

    // Damaged files: each must give an error message from every tool, never a crash or a hang.
    writeBytes(dir / "empty.ptm", {});
    writeBytes(dir / "truncated.ptm", {lrgbBytes.begin(), lrgbBytes.end() - 100});
    writeBytes(dir / "badversion.ptm", withReplaced(lrgbBytes, "PTM_1.2", "PTM_9.9"));
    writeBytes(dir / "jpegls.ptm", withReplaced(lrgbBytes, "PTM_FORMAT_LRGB", "PTM_FORMAT_JPEGLS_LRGB"));
    writeBytes(dir / "huge.ptm", withReplaced(lrgbBytes, "\n24\n16\n", "\n60000\n60000\n"));
    std::vector<std::uint8_t> smashed = jpegBytes;  // JPEG streams overwritten after the header
    for (std::size_t i = smashed.size() / 3; i < smashed.size(); i += 7) smashed[i] = 0xFF;
    writeBytes(dir / "badjpeg.ptm", smashed);
    writeBytes(dir / "truncated.rti", {rti.begin(), rti.end() - 50});
    const std::string text = "not an image\n";
    writeBytes(dir / "text.ptm", {text.begin(), text.end()});
}

}  // namespace ptmkit::oiio_ptm::test
