// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file image.hpp
/// The one 8-bit picture type of the core: what relight8 (PTM and Rti), renderSphere* and
/// sphereDiagnostic return.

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

}  // namespace ptm
