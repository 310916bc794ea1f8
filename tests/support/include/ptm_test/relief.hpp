// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file relief.hpp
/// A rendered capture of a known relief (tests and benchmarks of normals and height): a
/// Lambertian height field photographed under distant lights, and the relief error measure the
/// normals and height targets use (docs/materials.md).

#include <cstdint>
#include <span>
#include <vector>

#include "ptm/model.hpp"

namespace ptm::test {

struct ReliefCapture {
    int width = 0, height = 0;
    std::vector<float> heights;  ///< w*h, pixel units, rows top first
    std::vector<float> normals;  ///< w*h*3, the true unit normals (x right, y up)
    std::vector<float> albedo;   ///< w*h*3
    std::vector<ptm::Vec3> lights;
    std::vector<std::vector<std::uint8_t>> photos;  ///< per light, w*h*3 bytes: albedo * max(0, n.l)
};

/// Round bumps and ridges of 5..14 pixels (slopes up to about 45°) on a plane, colour varying
/// across it, lit from `lights` golden-spiral directions at elevations `minElevation`..`maxElevation`
/// degrees. `periodic`
/// wraps the relief (a tileable texture). Attached shadows only (no cast shadows) unless
/// `castShadows`. Deterministic for a seed.
ReliefCapture reliefCapture(int width, int height, int lights, unsigned seed, bool periodic = false,
                            bool castShadows = false, double minElevation = 20, double maxElevation = 80);

/// How well `estimate` reproduces `truth` (heights, w*h) once a best-fit plane is removed from
/// each: their correlation and the RMS of the difference as a fraction of the RMS relief.
struct ReliefError {
    double correlation = 0, rmsFraction = 0;
};
ReliefError reliefError(int width, int height, std::span<const float> truth, std::span<const float> estimate);

}  // namespace ptm::test
