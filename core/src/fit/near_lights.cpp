// SPDX-License-Identifier: Apache-2.0
// Near lights: checks, per-pixel light directions and the per-point least-squares weights.
#include "fit/near_lights.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fit/fit_detail.hpp"
#include "ptm/error.hpp"

namespace ptm {
namespace {

std::string lampName(std::size_t i, const Vec3& p) {
    char buf[112];
    std::snprintf(buf, sizeof buf, "light %zu at (%.6g, %.6g, %.6g)", i, double(p.x), double(p.y), double(p.z));
    return buf;
}

}  // namespace

void checkNearLights(const NearLights& lights, std::size_t count, int width, int height) {
    if (lights.positions.size() != count)
        throw Error(
            std::to_string(lights.positions.size()) + " lamp positions for " + std::to_string(count) + " photos", {},
            "positions");
    if (!(lights.imageWidth > 0) || !std::isfinite(lights.imageWidth))
        throw Error("the image width must be positive and finite with lamp positions (got " +
                        std::to_string(lights.imageWidth) + ")",
                    {}, "imageWidth");
    if (!std::isfinite(lights.planeHeight)) throw Error("the object plane's height is not finite", {}, "planeHeight");
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3& p = lights.positions[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error(lampName(i, p) + " is not finite", {}, "positions");
        if (!(double(p.z) > lights.planeHeight))
            throw Error(
                lampName(i, p) + " is at or below the object plane (z = " + std::to_string(lights.planeHeight) + ")",
                {}, "positions");
    }
    if (width < 1 || height < 1) return;
    // The design must be usable everywhere; the directions change smoothly, so checking the
    // centre and the four corners catches a set that degenerates somewhere in the image.
    const detail::NearGeometry g(lights, width, height);
    const double xs[3] = {width / 2.0, 0.5, width - 0.5}, ys[3] = {height / 2.0, 0.5, height - 0.5};
    for (int k = 0; k < 5; ++k) {
        const double x = k == 0 ? xs[0] : xs[1 + (k - 1) % 2], y = k == 0 ? ys[0] : ys[1 + (k - 1) / 2];
        std::vector<Vec3> dirs(count);
        double c;
        for (std::size_t i = 0; i < count; ++i) g.light(int(i), x, y, dirs[i], c);
        try {
            checkLights(dirs);
        } catch (const Error& e) {
            char where[64];
            std::snprintf(where, sizeof where, "seen from pixel (%.0f, %.0f): ", x, y);
            throw Error(where + e.reason(), {}, "positions");
        }
    }
}

std::vector<Vec3> nearLightDirections(const NearLights& lights) {
    std::vector<Vec3> out;
    for (const Vec3& p : lights.positions)
        out.push_back(normalized(Vec3{p.x, p.y, float(double(p.z) - lights.planeHeight)}));
    return out;
}

namespace detail {

NearGeometry::NearGeometry(const NearLights& lights, int width, int height)
    : pixelSize_(lights.imageWidth / width), planeHeight_(lights.planeHeight), width_(width), height_(height) {
    double sum = 0, nearest = INFINITY;
    for (const Vec3& p : lights.positions) {
        positions_.push_back({double(p.x), double(p.y), double(p.z)});
        const double dz = double(p.z) - planeHeight_;
        sum += double(p.x) * p.x + double(p.y) * p.y + dz * dz;
        // The nearest pixel: the lamp's foot clamped to the image.
        const double hx = 0.5 * lights.imageWidth, hy = hx * height / width;
        const double ex = std::max(0.0, std::abs(double(p.x)) - hx), ey = std::max(0.0, std::abs(double(p.y)) - hy);
        nearest = std::min(nearest, std::sqrt(ex * ex + ey * ey + dz * dz) / pixelSize_);
    }
    d0Squared_ = positions_.empty() ? 1 : sum / double(positions_.size());
    segment_ = 16;
    for (int s : {64, 32})
        if (s <= 0.049 * nearest) {
            segment_ = s;
            break;
        }
}

void NearGeometry::light(int i, double x, double y, Vec3& direction, double& correction) const {
    const auto& p = positions_[std::size_t(i)];
    const double dx = p[0] - (x - 0.5 * width_) * pixelSize_, dy = p[1] - (0.5 * height_ - y) * pixelSize_,
                 dz = p[2] - planeHeight_;
    const double d2 = dx * dx + dy * dy + dz * dz, inv = 1 / std::sqrt(d2);
    direction = {float(dx * inv), float(dy * inv), float(dz * inv)};
    correction = d2 / d0Squared_;
}

void NearGeometry::weights(double x, double y, std::span<const float> gains, float scale, float* w, double gram[21],
                           double meanRow[6]) const {
    const int n = lightCount();
    Eigen::Matrix<double, Eigen::Dynamic, 6> a(n, 6);
    Eigen::VectorXd c(n);
    for (int i = 0; i < n; ++i) {
        const auto& p = positions_[std::size_t(i)];
        const double dx = p[0] - (x - 0.5 * width_) * pixelSize_, dy = p[1] - (0.5 * height_ - y) * pixelSize_,
                     dz = p[2] - planeHeight_;
        const double d2 = dx * dx + dy * dy + dz * dz, inv = 1 / std::sqrt(d2);
        const double lu = dx * inv, lv = dy * inv;
        a.row(i) << lu * lu, lv * lv, lu * lv, lu, lv, 1.0;
        c[i] = d2 / d0Squared_ * double(gains[std::size_t(i)]) * double(scale);
    }
    const Eigen::Matrix<double, 6, 6> g = a.transpose() * a;
    // pinv = G⁻¹Aᵀ; checkNearLights made sure G is well conditioned everywhere.
    const Eigen::Matrix<double, 6, Eigen::Dynamic> pinv = g.llt().solve(a.transpose());
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 6; ++k) w[6 * i + k] = float(pinv(k, i) * c[i]);
    for (int r = 0, q = 0; r < 6; ++r)
        for (int s = r; s < 6; ++s, ++q) gram[q] = g(r, s);
    for (int k = 0; k < 6; ++k) meanRow[k] = a.col(k).mean();
}

}  // namespace detail
}  // namespace ptm
