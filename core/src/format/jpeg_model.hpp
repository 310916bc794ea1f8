// SPDX-License-Identifier: Apache-2.0
#pragma once
// A model of baseline JPEG coding of a grey plane, for choosing how to code it without coding it:
// the 8x8 blocks' DCT (JPEG's, which is orthonormal, so a coefficient's squared error is the
// pixels' squared error), then for a quantisation table the error the quantisation adds and the
// bytes Huffman coding with optimised tables takes (from the symbol counts libjpeg's own
// optimisation pass gathers). The JPEG writer's trials (jpeg_write.cpp) and the range choice under
// JPEG noise (write.cpp) run on it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ptm::detail {

/// A quantisation table in zigzag order (JPEG's coefficient order).
using JpegSteps = std::array<std::uint16_t, 64>;
/// The table libjpeg codes with: the standard luminance table scaled to `quality` (baseline
/// limits), or `flatStep` > 0 for every frequency.
JpegSteps jpegSteps(int quality, int flatStep);

/// The DCT of the 8x8 blocks of a width x rows plane (edges padded by repetition, as libjpeg does),
/// blocks in raster order, each with the mean of its pixels' weights.
struct JpegBlocks {
    int width = 0, rows = 0, blocksX = 0, blocksY = 0;
    std::vector<float> coefficients;  ///< 64 per block, zigzag order, of the pixels less 128
    std::vector<float> weights;       ///< per block; 1 without weights
};
/// weights: width x rows values beside the pixels, or nullptr.
JpegBlocks jpegBlocks(const std::uint8_t* pixels, int width, int rows, const float* weights);

/// What coding the blocks with a table gives: the entropy-coded bytes (with byte stuffing), the
/// bytes of the headers libjpeg writes around them, and Σ block weight · squared error of the
/// quantised coefficients and the decoder's rounding (pixel units).
struct JpegEstimate {
    double entropyBytes = 0, headerBytes = 0, error = 0;
};
JpegEstimate estimateJpeg(const JpegBlocks& blocks, const JpegSteps& steps);

/// The pixels a decoder would give back from the blocks quantised with `steps` (inverse DCT,
/// rounded, clamped), width x rows into `out`: close to libjpeg's integer IDCT, not equal.
void reconstructJpeg(const JpegBlocks& blocks, const JpegSteps& steps, std::uint8_t* out);

}  // namespace ptm::detail
