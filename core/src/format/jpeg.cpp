// SPDX-License-Identifier: Apache-2.0
// JPEG_LRGB / JPEG_RGB payloads: planes decoded independently (in parallel), then
// prediction from reference planes in rank order, then side information.
#include <memory>

#include "format/codec.hpp"
#include "parallel/parallel.hpp"

namespace ptm::detail {
namespace {

std::string planeName(int i) { return "JPEG plane " + std::to_string(i); }

// plane = stored + ref - 128 (8-bit wrap); with inversion ref is 255 - ref.
void predict(std::uint8_t* plane, const std::uint8_t* ref, bool invert, std::size_t n) {
    if (invert)
        for (std::size_t k = 0; k < n; ++k) plane[k] = std::uint8_t(plane[k] - ref[k] + 127);
    else
        for (std::size_t k = 0; k < n; ++k) plane[k] = std::uint8_t(plane[k] + ref[k] - 128);
}

void appendLine(std::vector<std::uint8_t>& out, const std::vector<int>& values) {
    std::string line;
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (i) line += ' ';
        line += std::to_string(values[i]);
    }
    line += '\n';
    out.insert(out.end(), line.begin(), line.end());
}

}  // namespace

void applySideInformation(std::uint8_t* plane, std::size_t n, const std::uint8_t* side, std::size_t bytes) {
    for (std::size_t r = 0; r + 5 <= bytes; r += 5) {
        const std::uint32_t index = (std::uint32_t(side[r]) << 24) | (std::uint32_t(side[r + 1]) << 16) |
                                    (std::uint32_t(side[r + 2]) << 8) | std::uint32_t(side[r + 3]);
        if (index < n) plane[index] = side[r + 4];  // an index beyond the plane is ignored
    }
}

void decodeJpegPayload(const PtmHeader& h, std::span<const std::uint8_t> payload, const std::string& name, Ptm& out,
                       const Exec& exec) {
    const int n = jpegStreamCount(h.info.format);
    const std::size_t pixels = std::size_t(h.width) * std::size_t(h.height);
    // parsePtmHeader checked that every stream and its side information lie inside the payload.
    std::vector<std::size_t> offset(std::size_t(n) + 1, 0);
    for (int i = 0; i < n; ++i) offset[i + 1] = offset[i] + std::size_t(h.compressedSize[i]) + h.sideSize[i];

    // Not zero-initialised: the decoder writes every byte (or throws).
    const std::unique_ptr<std::uint8_t[]> storage(new std::uint8_t[pixels * std::size_t(n)]);
    std::uint8_t* const planes = storage.get();
    parallelFor(n, 1, exec, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t i = begin; i < end; ++i)
            decodeGrayJpeg(payload.subspan(offset[i], std::size_t(h.compressedSize[i])), h.width, h.height,
                           planes + std::size_t(i) * pixels, name, planeName(int(i)));
    });

    std::vector<int> byRank(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) byRank[h.order[i]] = i;
    for (int i : byRank) {
        std::uint8_t* plane = planes + std::size_t(i) * pixels;
        if (const int r = h.reference[i]; r >= 0)
            predict(plane, planes + std::size_t(r) * pixels, h.transform[i] == 1, pixels);
        applySideInformation(plane, pixels, payload.data() + offset[i] + h.compressedSize[i],
                             std::size_t(h.sideSize[i]));
    }

    // JPEG_LRGB streams are a0..a5 R G B; JPEG_RGB streams R a0..a5, G a0..a5, B a0..a5:
    // both are the Ptm's plane order.
    std::vector<PlaneLayout> layout(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) layout[i] = {std::size_t(i) * pixels, 1};
    bytesToPlanes(h.info, planes, layout, out, exec);
}

void appendJpegPayload(const JpegPlaneSet& set, std::vector<std::uint8_t>& out) {
    const std::string quality = std::to_string(set.quality) + "\n";
    out.insert(out.end(), quality.begin(), quality.end());
    const auto sizesOf = [](const std::vector<std::vector<std::uint8_t>>& blobs) {
        std::vector<int> sizes;
        for (const auto& b : blobs) sizes.push_back(int(b.size()));
        return sizes;
    };
    for (const std::vector<int>& line :
         {set.transform, set.motionX, set.motionY, set.order, set.reference, sizesOf(set.streams), sizesOf(set.side)})
        appendLine(out, line);
    for (std::size_t i = 0; i < set.streams.size(); ++i) {
        out.insert(out.end(), set.streams[i].begin(), set.streams[i].end());
        out.insert(out.end(), set.side[i].begin(), set.side[i].end());
    }
}

}  // namespace ptm::detail
