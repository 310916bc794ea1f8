// SPDX-License-Identifier: Apache-2.0
// The EXIF orientation tag (0x0112) in IFD0 of an APP1 payload, and the transform it names.
#include "ptm/photo_io/exif.hpp"

#include <cstring>

namespace ptm::photo_io {
namespace {

std::uint32_t readU(const std::uint8_t* p, int n, bool le) {
    std::uint32_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint32_t(p[le ? i : n - 1 - i]) << (8 * i);
    return v;
}

}  // namespace

int exifOrientation(const std::uint8_t* d, std::size_t n) {
    if (n < 14 || std::memcmp(d, "Exif\0\0", 6) != 0) return 1;
    const std::uint8_t* t = d + 6;
    const std::size_t tn = n - 6;
    const bool le = t[0] == 'I' && t[1] == 'I';
    if (!le && !(t[0] == 'M' && t[1] == 'M')) return 1;
    const std::uint32_t ifd = readU(t + 4, 4, le);
    if (std::size_t(ifd) + 2 > tn) return 1;  // in size_t: an offset near 2^32 must not wrap
    const std::uint32_t count = readU(t + ifd, 2, le);
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::size_t e = ifd + 2 + std::size_t(i) * 12;
        if (e + 12 > tn) break;
        if (readU(t + e, 2, le) == 0x0112) {
            const std::uint32_t v = readU(t + e + 8, 2, le);
            return v >= 1 && v <= 8 ? int(v) : 1;
        }
    }
    return 1;
}

std::vector<std::uint8_t> applyOrientation(const std::vector<std::uint8_t>& src, int& width, int& height,
                                           std::size_t pb, int o) {
    const int w = width, h = height;
    const bool swap = o >= 5;
    const int ow = swap ? h : w, oh = swap ? w : h;
    std::vector<std::uint8_t> out(src.size());
    // For each output pixel (x, y), the stored pixel it shows (EXIF 0x0112 semantics).
    for (int y = 0; y < oh; ++y)
        for (int x = 0; x < ow; ++x) {
            int sx = x, sy = y;
            switch (o) {
                case 2:
                    sx = w - 1 - x;
                    break;
                case 3:
                    sx = w - 1 - x, sy = h - 1 - y;
                    break;
                case 4:
                    sy = h - 1 - y;
                    break;
                case 5:
                    sx = y, sy = x;
                    break;
                case 6:
                    sx = y, sy = h - 1 - x;
                    break;
                case 7:
                    sx = w - 1 - y, sy = h - 1 - x;
                    break;
                case 8:
                    sx = w - 1 - y, sy = x;
                    break;
                default:
                    break;
            }
            std::memcpy(out.data() + (std::size_t(y) * ow + x) * pb, src.data() + (std::size_t(sy) * w + sx) * pb, pb);
        }
    width = ow, height = oh;
    return out;
}

}  // namespace ptm::photo_io
