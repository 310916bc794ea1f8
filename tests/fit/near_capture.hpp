// SPDX-License-Identifier: Apache-2.0
#pragma once
// A rendered near-light capture: a gently bumpy Lambertian plane under point lamps on a dome,
// photographed from straight above (orthographic), with the 1/d² falloff of each lamp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "fit_helpers.hpp"
#include "ptm/fit.hpp"

namespace ptm::test {

struct NearCapture {
    int width = 0, height = 0;
    ptm::NearLights lamps;                          // positions in image widths (imageWidth = 1)
    std::vector<ptm::Vec3> centreDirections;        // the lamps seen from the image centre
    std::vector<std::vector<std::uint8_t>> photos;  // 8-bit RGB
    std::vector<ptm::Vec3> normals;                 // true normal per pixel
    std::vector<float> albedo;                      // per pixel RGB
    std::vector<ptm::ImageView> views() const {
        std::vector<ptm::ImageView> v;
        for (const auto& p : photos)
            v.push_back(ptm::ImageView::packed(p.data(), width, height, 3, ptm::SampleType::U8));
        return v;
    }
};

/// The surface: height z(x, y) = a sum of broad bumps (slopes up to ~15°), coloured albedo.
inline ptm::Vec3 bumpNormal(double u, double v) {
    // u, v in image widths from the centre.
    const double k1 = 2 * M_PI * 3.1, k2 = 2 * M_PI * 2.3, a1 = 0.012, a2 = 0.010;
    const double zx = a1 * k1 * std::cos(k1 * u + 0.4) + a2 * k2 * 0.6 * std::cos(k2 * (0.6 * u + 0.8 * v));
    const double zy = a1 * k1 * 0.0 + a2 * k2 * 0.8 * std::cos(k2 * (0.6 * u + 0.8 * v)) -
                      0.008 * 2 * M_PI * 2.7 * std::sin(2 * M_PI * 2.7 * v);
    const double len = std::sqrt(zx * zx + zy * zy + 1);
    return {float(-zx / len), float(-zy / len), float(1 / len)};
}

/// Lamps at `directions`·radius (image widths, from the image centre) or, with radius = 0, at
/// infinity (distant lights of unit irradiance). `exposure` scales the photos.
inline NearCapture renderNearCapture(int w, int h, const std::vector<ptm::Vec3>& directions, double radius,
                                     double exposure = 0.62) {
    NearCapture c;
    c.width = w, c.height = h;
    c.lamps.imageWidth = 1;
    for (const auto& d : directions) {
        const ptm::Vec3 n = ptm::normalized(d);
        c.lamps.positions.push_back({float(n.x * radius), float(n.y * radius), float(n.z * radius)});
        c.centreDirections.push_back(n);
    }
    double d0sq = 0;
    for (const auto& p : c.lamps.positions) d0sq += double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z;
    d0sq /= double(directions.size());
    c.normals.resize(std::size_t(w) * h);
    c.albedo.resize(std::size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double u = (x + 0.5 - 0.5 * w) / w, v = (0.5 * h - y - 0.5) / w;
            const std::size_t q = std::size_t(y) * w + x;
            c.normals[q] = bumpNormal(u, v);
            c.albedo[q * 3 + 0] = float(0.85);
            c.albedo[q * 3 + 1] = float(0.6 + 0.2 * std::sin(5 * u));
            c.albedo[q * 3 + 2] = float(0.4 + 0.15 * std::cos(4 * v));
        }
    for (std::size_t i = 0; i < directions.size(); ++i) {
        std::vector<std::uint8_t> im(std::size_t(w) * h * 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double u = (x + 0.5 - 0.5 * w) / w, v = (0.5 * h - y - 0.5) / w;
                double lx, ly, lz, irradiance = 1;
                if (radius > 0) {
                    const auto& p = c.lamps.positions[i];
                    lx = p.x - u, ly = p.y - v, lz = p.z;
                    const double d2 = lx * lx + ly * ly + lz * lz, inv = 1 / std::sqrt(d2);
                    lx *= inv, ly *= inv, lz *= inv;
                    irradiance = d0sq / d2;
                } else {
                    lx = c.centreDirections[i].x, ly = c.centreDirections[i].y, lz = c.centreDirections[i].z;
                }
                const std::size_t q = std::size_t(y) * w + x;
                const auto& n = c.normals[q];
                const double shade = std::max(0.0, n.x * lx + n.y * ly + n.z * lz) * irradiance * exposure;
                for (int ch = 0; ch < 3; ++ch)
                    im[q * 3 + ch] =
                        std::uint8_t(std::lround(std::clamp(shade * c.albedo[q * 3 + ch], 0.0, 1.0) * 255));
            }
        c.photos.push_back(std::move(im));
    }
    return c;
}

}  // namespace ptm::test
