// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file height.hpp
/// Relief from normals: least-squares integration (real or periodic borders, a mask, a robust
/// variant), the seam test for tileable maps, and the relief as a triangle mesh (PLY).
/// Method and outlier handling: docs/materials.md.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ptm/exec.hpp"

namespace ptm {

struct HeightParams {
    /// Wrap the borders (a tileable texture): the relief is periodic too. Otherwise the image's
    /// borders are real borders (no data beyond them: natural, i.e. Neumann, boundary conditions).
    bool periodic = false;
    /// Reweight (IRLS, Cauchy weights) so that pixels whose normals disagree with their
    /// neighbours' relief (shadows, highlights) stop pulling it.
    bool robust = false;
    /// width*height bytes, nonzero = a pixel to use; empty = every pixel. Outside the mask the
    /// height is a smooth fill between the mask's borders.
    std::span<const std::uint8_t> mask;
};

/// Integrates unit normals (x, y, z per pixel; x right, y up, z toward the viewer; rows top
/// first) into heights in pixel units, zero mean over the mask: the z that minimises the squared
/// differences between its steps and the normals' slopes (-nx/nz, -ny/nz) across every pair of
/// neighbouring pixels. Slopes are limited to 10 (normals within 6° of the horizon).
/// Throws ptm::Error for a size < 1, a normals or mask span of the wrong size, or a mask that
/// leaves no pixel; ptm::Cancelled when exec.progress asks to stop.
std::vector<float> integrateNormals(int width, int height, std::span<const float> normals,
                                    const HeightParams& params = {}, const Exec& exec = {});

/// How much the image jumps across its wrap-around seams: the mean absolute step between the
/// last and first column (and row), over the mean step between neighbours inside, taking the
/// larger of the two directions; `channels` interleaved values per pixel. 1 means the seam
/// is like any other step; a tileable map stays within 1.5. Images narrower than 3 give 0.
double seamStepRatio(int width, int height, int channels, std::span<const float> values);

/// A binary little-endian PLY of the relief as a triangle mesh: one vertex per `step` pixels
/// (x right, y up, z the height, all in pixels; the last row and column always included), two
/// triangles per cell, cells with a vertex outside the mask left out. Throws ptm::Error for a
/// step < 1 or spans of the wrong size.
std::vector<std::uint8_t> encodeHeightPly(int width, int height, std::span<const float> heights, int step = 1,
                                          std::span<const std::uint8_t> mask = {});

}  // namespace ptm
