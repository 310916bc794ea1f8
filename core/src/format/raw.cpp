// SPDX-License-Identifier: Apache-2.0
// Uncompressed payloads: plane layouts and the byte -> float conversion shared with the JPEG reader.
#include <algorithm>

#include "format/codec.hpp"
#include "parallel/parallel.hpp"

namespace ptm::detail {

std::vector<PlaneLayout> rawLayout(const PtmHeader& h) {
    const std::size_t pixels = std::size_t(h.width) * std::size_t(h.height);
    std::vector<PlaneLayout> layout(std::size_t(planeCount(h.kind)));
    if (h.kind == PtmFormat::Rgb) {
        for (int p = 0; p < 18; ++p) layout[p] = {std::size_t(p / 6) * 6 * pixels + std::size_t(p % 6), 6};
    } else if (h.info.version == "PTM_1.2") {
        for (int p = 0; p < 6; ++p) layout[p] = {std::size_t(p), 6};
        for (int c = 0; c < 3; ++c) layout[6 + c] = {6 * pixels + std::size_t(c), 3};
    } else {
        // PTM_1.1 interleaves a0..a5 R G B per pixel; PTM_1.0 is taken to do the same (its
        // successor 1.2 introduced the separate colour block).
        for (int p = 0; p < 9; ++p) layout[p] = {std::size_t(p), 9};
    }
    return layout;
}

namespace {
// Stride 1 (JPEG planes) gets its own loop so the compiler vectorises it.
template <class Convert>
void convertRow(const std::uint8_t* src, std::size_t stride, float* dst, int w, Convert convert) {
    if (stride == 1)
        for (int x = 0; x < w; ++x) dst[x] = convert(src[x]);
    else
        for (int x = 0; x < w; ++x) dst[x] = convert(src[std::size_t(x) * stride]);
}
}  // namespace

void bytesToPlanes(const FileInfo& info, const std::uint8_t* payload, const std::vector<PlaneLayout>& layout, Ptm& out,
                   const Exec& exec) {
    const int w = out.width(), h = out.height(), planes = out.planes();
    const std::int64_t rows = std::int64_t(planes) * h;
    const std::int64_t grain = std::max<std::int64_t>(1, (1 << 16) / w);
    parallelFor(rows, grain, exec, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t k = begin; k < end; ++k) {
            const int p = int(k / h), y = int(k % h);
            const std::size_t stride = layout[p].pixelStride;
            const std::uint8_t* src = payload + layout[p].offset + std::size_t(h - 1 - y) * w * stride;
            float* dst = out.plane(p) + std::size_t(y) * w;
            if (isColourPlane(out.kind(), p)) {
                convertRow(src, stride, dst, w, [](std::uint8_t b) { return units::colourFromByte(b); });
            } else {
                const int i = coefficientOf(out.kind(), p);
                const float scale = info.scale[i];
                const int bias = info.bias[i];
                convertRow(src, stride, dst, w, [=](std::uint8_t b) { return units::coeffFromByte(b, scale, bias); });
            }
        }
    });
}

}  // namespace ptm::detail
