// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file format.hpp
/// Reading and writing HP .ptm files: reads PTM_1.0/1.1/1.2 RGB, LRGB, JPEG_LRGB, JPEG_RGB;
/// writes RGB, LRGB, JPEG_LRGB. LUM, LUT, JPEG-LS and motion compensation are rejected as
/// unsupported. See docs/format.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/model.hpp"

namespace ptm {

/// The text header of a .ptm file, as parsed (no payload decoded).
struct PtmHeader {
    FileInfo info;  ///< version, format, scale, bias, JPEG quality, header length
    int width = 0, height = 0;
    PtmFormat kind = PtmFormat::Lrgb;
    /// JPEG variants: per-plane transform, motion vectors, rank, reference, sizes.
    std::vector<int> transform, motionX, motionY, order, reference, compressedSize, sideSize;
};

/// Parses and validates the header; checks that the payload the header declares fits the
/// file. Throws ptm::Error naming `name` and the problem. Accepts PTM_1.0/1.1/1.2, CRLF,
/// width and height on one line, trailing blanks, tabs, blank lines, a UTF-8 BOM.
PtmHeader parsePtmHeader(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>");
PtmHeader readPtmHeader(const std::string& path);

/// Decodes a whole .ptm held in memory. Never allocates more than the file can justify.
/// Rows come out top-first; `Ptm::file` records what the header said. JPEG planes are
/// decoded in parallel on `exec.threads` threads (the result does not depend on it).
/// Throws ptm::Error naming `name` and the problem.
Ptm decodePtm(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>", const Exec& exec = {});
/// Reads and decodes a .ptm file.
Ptm readPtm(const std::string& path, const Exec& exec = {});

/// How to write a PTM.
struct WriteParams {
    /// Rgb, Lrgb or JpegLrgb (LRGB PTMs: Lrgb or JpegLrgb; RGB PTMs: Rgb).
    /// Unknown = Lrgb for LRGB PTMs, Rgb for RGB PTMs. JpegLrgb requires a width that is a
    /// multiple of 4 (what JPEG PTM viewers accept); other widths are rejected.
    FileFormat format = FileFormat::Unknown;
    int jpegQuality = 95;             ///< JPEG variants, 1..100
    std::string version = "PTM_1.2";  ///< PTM_1.1 writes LRGB interleaved
};

/// Encodes to the bytes of a .ptm file. Scale and bias are chosen per coefficient from the
/// data so that the 8-bit quantisation error is smallest (range widened to include 0 so the
/// bias stays in 0..255); colours are clamped to [0, 1]. Throws ptm::Error for non-finite
/// coefficients, an unsupported format/kind combination or bad options.
std::vector<std::uint8_t> encodePtm(const Ptm& ptm, const WriteParams& options = {});
/// Writes atomically: to a temporary file in the same folder, then rename. On failure
/// nothing is left behind and ptm::Error is thrown.
void writePtm(const std::string& path, const Ptm& ptm, const WriteParams& options = {});
}  // namespace ptm
