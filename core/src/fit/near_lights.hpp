// SPDX-License-Identifier: Apache-2.0
#pragma once
// Near lights inside the fitter (fit.hpp, NearLights): each pixel's own light direction and
// intensity correction, and the least-squares weights that follow from them.

#include <array>
#include <span>
#include <vector>

#include "ptm/fit.hpp"

namespace ptm::detail {

/// The geometry of one fit: lamp positions and the mapping from pixels to the object plane.
/// Pixel coordinates are continuous, pixel (col, row)'s centre at (col + 0.5, row + 0.5).
class NearGeometry {
public:
    NearGeometry(const NearLights& lights, int width, int height);

    int lightCount() const noexcept { return int(positions_.size()); }
    /// Photo i's light seen from pixel position (x, y): its unit direction and the factor
    /// (d/d₀)² the sample is multiplied by.
    void light(int i, double x, double y, Vec3& direction, double& correction) const;
    /// The fit's weights at pixel position (x, y): w[6i + k] = pinv(x, y)[k][i] · correction_i ·
    /// gains[i] · scale (photo-major, like the accumulation kernel's), the Gram matrix of the
    /// design rows there (packed upper, 21) and the mean design row.
    void weights(double x, double y, std::span<const float> gains, float scale, float* w, double gram[21],
                 double meanRow[6]) const;
    /// Pixels between the grid points where weights are computed exactly; in between they are
    /// interpolated bilinearly, with a relative error of about (segment / distance)² / 8 for the
    /// nearest lamp's distance: 64, 32 or 16 so that it stays below 3e-4 (16 at least, the
    /// accumulation kernel's step).
    int segment() const noexcept { return segment_; }

private:
    std::vector<std::array<double, 3>> positions_;
    double pixelSize_, planeHeight_, d0Squared_;
    int width_, height_, segment_;
};

}  // namespace ptm::detail
