// SPDX-License-Identifier: Apache-2.0
#pragma once
// Synthetic fixtures shared by the plugin's tests (ptm_oiio_testtool for the tool runs, and
// test_oiio_plugin in-process): small PTMs from the test-support library written by the core's
// writer, a hand-made HSH .rti and damaged variants of them.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/model.hpp"
#include "ptm_test/synthetic.hpp"

namespace ptmkit::oiio_ptm::test {

namespace fs = std::filesystem;

/// A smooth LRGB PTM whose relit images change visibly with the light (::ptm::test::domeLrgb).
inline ptm::Ptm syntheticLrgb(int w, int h) { return ::ptm::test::domeLrgb(w, h); }
/// An RGB PTM: the LRGB polynomial scaled per channel by the colour ramp (::ptm::test::domeRgb).
inline ptm::Ptm syntheticRgb(int w, int h) { return ::ptm::test::domeRgb(w, h); }

/// A small HSH .rti written by hand (independent of the core's writer, which the plugin's own
/// writing tests check against it): comment, type 3, "w h 3", "9 2 1", 9 scales, 9 biases, then
/// per pixel, per band, per term one byte.
inline std::vector<std::uint8_t> syntheticRti(int w, int h) {
    ::ptm::test::RtiLayout l;
    l.width = w, l.height = h;
    for (int t = 0; t < 9; ++t) l.scale.push_back(t == 0 ? 3.0f : 1.0f), l.bias.push_back(t == 0 ? 0.0f : -0.5f);
    return ::ptm::test::rtiBytes(l, [&](int x, int y, int b, int t) {
        return std::clamp(t == 0 ? 60 + 40 * b : 128 + (t % 2 ? 1 : -1) * (x * 90 / w - y * 50 / h), 0, 255);
    });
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
    ptm::WriteParams jpeg;
    jpeg.format = ptm::FileFormat::JpegLrgb;
    jpeg.jpegQuality = 90;
    const std::vector<std::uint8_t> jpegBytes = ptm::encodePtm(syntheticLrgb(32, 16), jpeg);
    writeBytes(dir / "jpeg.ptm", jpegBytes);
    ptm::WriteParams v11;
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
