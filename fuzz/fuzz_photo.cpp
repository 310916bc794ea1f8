// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for one photo codec of photo_io (PTMKIT_FUZZ_PHOTO_EXT: ".png", ".jpg", ".tif",
// ".ppm", ".pfm"), decoded from memory as `fit` decodes a file: opened, then every row streamed
// (up to 64 MB of samples). Must decode or throw ptm::Error; LeakSanitizer checks that a refused
// photo frees its codec's state. For PNG every chunk's CRC is recomputed first, so mutations reach
// the decoder instead of stopping at libpng's CRC check.
#include <zlib.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/photo_io/reader.hpp"

namespace {

std::uint32_t bigEndian32(const std::uint8_t* p) {
    return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}

// Each complete chunk after the signature gets the CRC of its type and data.
void fixPngCrcs(std::vector<std::uint8_t>& b) {
    for (std::size_t at = 8; at + 12 <= b.size();) {
        const std::uint64_t length = bigEndian32(&b[at]);
        if (at + 12 + length > b.size()) break;
        const std::uint32_t crc = std::uint32_t(crc32(0, &b[at + 4], uInt(4 + length)));
        std::uint8_t* c = &b[at + 8 + length];
        c[0] = std::uint8_t(crc >> 24), c[1] = std::uint8_t(crc >> 16), c[2] = std::uint8_t(crc >> 8),
        c[3] = std::uint8_t(crc);
        at += 12 + length;
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string ext = PTMKIT_FUZZ_PHOTO_EXT;
    std::vector<std::uint8_t> bytes(data, data + size);
    if (ext == ".png") fixPngCrcs(bytes);
    try {
        auto r = ptm::photo_io::openImageBytes(std::move(bytes), "fuzz" + ext);
        const std::size_t rowBytes = r->rowBytes();
        const int band =
            int(std::clamp<std::size_t>((std::size_t(1) << 20) / std::max<std::size_t>(rowBytes, 1), 1, 64));
        std::vector<std::uint8_t> rows(rowBytes * std::size_t(band));
        std::size_t decoded = 0;
        for (int y = 0; y < r->height() && decoded < (std::size_t(64) << 20); y += band) {
            const int n = std::min(band, r->height() - y);
            r->readRows(rows.data(), n);
            decoded += rowBytes * std::size_t(n);
        }
    } catch (const ptm::Error&) {
    }
    return 0;
}
