// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file image.hpp
/// The core's two picture types, one per role: Image8, the 8-bit RGB picture every rendering
/// returns (relight8 of a PTM or an Rti, relightWeb8, renderSphere*, sphereDiagnostic), and ImageView, a view of any
/// photo's pixels that fitting and light calibration read. Decoding and encoding image files is
/// ptmkit::photo_io's (ptm/photo_io.hpp); the core reads no image file.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ptm {

/// An 8-bit RGB image: width x height pixels, R, G, B interleaved, top row first, rows packed
/// (width * 3 bytes apart).
struct Image8 {
    int width = 0, height = 0;
    std::vector<std::uint8_t> pixels;  ///< width * height * 3 bytes

    Image8() = default;
    /// A black image of width x height.
    Image8(int w, int h) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h) * 3, 0) {}

    static constexpr int channels = 3;
    std::ptrdiff_t rowStride() const noexcept { return std::ptrdiff_t(width) * channels; }
    bool operator==(const Image8&) const = default;
};

/// Sample type of an image view.
enum class SampleType { U8, U16, F32 };
/// Channel order of 3-channel views (the OpenCV module passes BGR).
enum class ChannelOrder { Rgb, Bgr };

/// A read-only view of photo pixels. 8-bit samples map to [0,1] by /255, 16-bit by /65535,
/// floats are taken as they are. Rows are top first, `rowStride` bytes apart.
struct ImageView {
    const void* data = nullptr;
    int width = 0, height = 0;
    int channels = 3;  ///< 1 (gray) or 3
    SampleType type = SampleType::U8;
    std::ptrdiff_t rowStride = 0;  ///< bytes between rows; 0 = packed
    ChannelOrder order = ChannelOrder::Rgb;

    /// Packed view helper.
    static ImageView packed(const void* data, int width, int height, int channels, SampleType type,
                            ChannelOrder order = ChannelOrder::Rgb);
    /// Bytes per sample / per packed row.
    std::size_t sampleBytes() const noexcept { return type == SampleType::U8 ? 1 : type == SampleType::U16 ? 2 : 4; }
    std::ptrdiff_t stride() const noexcept {
        return rowStride ? rowStride : std::ptrdiff_t(width) * channels * std::ptrdiff_t(sampleBytes());
    }
    /// Rows [y0, y0+rows) as a view.
    ImageView rows(int y0, int rows) const;
};

}  // namespace ptm
