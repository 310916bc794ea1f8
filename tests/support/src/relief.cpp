// SPDX-License-Identifier: Apache-2.0
#include "ptm_test/relief.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace ptm::test {

ReliefCapture reliefCapture(int width, int height, int lightCount, unsigned seed, bool periodic, bool castShadows,
                            double minElevation, double maxElevation) {
    ReliefCapture c;
    c.width = width, c.height = height;
    const std::size_t n = std::size_t(width) * height;
    c.heights.assign(n, 0.0f);
    std::vector<double> gx(n, 0.0), gy(n, 0.0);  // dz/dx (x right), dz/dy (y up)
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const int bumps = std::max(4, int(n / 150));
    for (int b = 0; b < bumps; ++b) {
        const double cx = u01(rng) * width, cy = u01(rng) * height, s = 5 + 9 * u01(rng);
        const double amp = (u01(rng) < 0.8 ? 1.0 : -0.6) * s * (0.6 + 0.6 * u01(rng));
        const int reach = int(std::ceil(3 * s));
        for (int dy = -reach; dy <= reach; ++dy)
            for (int dx = -reach; dx <= reach; ++dx) {
                int x = int(std::floor(cx)) + dx, y = int(std::floor(cy)) + dy;
                if (periodic)
                    x = (x % width + width) % width, y = (y % height + height) % height;
                else if (x < 0 || y < 0 || x >= width || y >= height)
                    continue;
                const double ex = std::floor(cx) + dx + 0.5 - cx,
                             ey = std::floor(cy) + dy + 0.5 - cy;  // column/row offsets
                const double g = amp * std::exp(-(ex * ex + ey * ey) / (2 * s * s));
                const std::size_t i = std::size_t(y) * width + x;
                c.heights[i] += float(g);
                gx[i] += -g * ex / (s * s);
                gy[i] += g * ey / (s * s);  // rows go down, y goes up
            }
    }
    c.normals.resize(3 * n);
    c.albedo.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const double len = std::sqrt(gx[i] * gx[i] + gy[i] * gy[i] + 1);
        c.normals[3 * i] = float(-gx[i] / len), c.normals[3 * i + 1] = float(-gy[i] / len),
                      c.normals[3 * i + 2] = float(1 / len);
        const double x = double(i % width) / width, y = double(i / width) / height, pi = std::numbers::pi;
        c.albedo[3 * i] = float(0.75 + 0.15 * std::sin(2 * pi * x));
        c.albedo[3 * i + 1] = float(0.55 + 0.2 * std::cos(2 * pi * y));
        c.albedo[3 * i + 2] = float(0.4 + 0.15 * std::sin(2 * pi * (x + y)));
    }
    for (int k = 0; k < lightCount; ++k) {
        const double elev = (minElevation + (maxElevation - minElevation) * (k + 0.5) / lightCount) * std::numbers::pi /
                            180,
                     az = k * 2.399963229728653;
        c.lights.push_back(
            {float(std::cos(elev) * std::cos(az)), float(std::cos(elev) * std::sin(az)), float(std::sin(elev))});
    }
    for (const ptm::Vec3& l : c.lights) {
        std::vector<std::uint8_t> photo(3 * n);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                const std::size_t i = std::size_t(y) * width + x;
                double shade = std::max(
                    0.0, double(c.normals[3 * i] * l.x + c.normals[3 * i + 1] * l.y + c.normals[3 * i + 2] * l.z));
                if (castShadows && shade > 0) {
                    // March towards the light: any higher point on the way hides it.
                    const double run = std::sqrt(l.x * l.x + l.y * l.y), rise = l.z / std::max(run, 1e-9);
                    for (double t = 1; t < 60 && shade > 0; t += 1) {
                        int sx = int(std::lround(x + t * l.x / run)), sy = int(std::lround(y - t * l.y / run));
                        if (periodic)
                            sx = (sx % width + width) % width, sy = (sy % height + height) % height;
                        else if (sx < 0 || sy < 0 || sx >= width || sy >= height)
                            break;
                        if (c.heights[std::size_t(sy) * width + sx] > c.heights[i] + t * rise) shade = 0;
                    }
                }
                for (int ch = 0; ch < 3; ++ch)
                    photo[3 * i + ch] =
                        std::uint8_t(std::lround(std::clamp(c.albedo[3 * i + ch] * shade, 0.0, 1.0) * 255));
            }
        c.photos.push_back(std::move(photo));
    }
    return c;
}

ReliefError reliefError(int width, int height, std::span<const float> truth, std::span<const float> estimate) {
    const Eigen::Index n = Eigen::Index(width) * height;
    Eigen::MatrixXd design(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) design.row(i) << 1.0, double(i % width), double(i / width);
    auto detrended = [&](std::span<const float> v) {
        Eigen::VectorXd z(n);
        for (Eigen::Index i = 0; i < n; ++i) z[i] = v[std::size_t(i)];
        const Eigen::VectorXd plane = design.colPivHouseholderQr().solve(z);
        return Eigen::VectorXd(z - design * plane);
    };
    const Eigen::VectorXd t = detrended(truth), e = detrended(estimate);
    ReliefError r;
    r.correlation = t.dot(e) / std::max(t.norm() * e.norm(), 1e-300);
    r.rmsFraction = (e - t).norm() / std::max(t.norm(), 1e-300);
    return r;
}

}  // namespace ptm::test
