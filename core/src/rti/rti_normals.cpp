// SPDX-License-Identifier: Apache-2.0
// Surface normals of an HSH image: the least-squares Lambertian normal of each pixel's function.
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/rti.hpp"

namespace ptm {
namespace {

constexpr int kNormalLights = 64;

// M (3 x terms, row-major) with n = M·c: the photometric-stereo solve n = (LᵀL)⁻¹Lᵀ·I(L) over
// kNormalLights directions spread evenly over the hemisphere above 10° elevation, where I(L) = H(L)·c
// is linear in the coefficients, so the whole solve folds into one small matrix.
std::vector<double> normalProjection(int terms) {
    std::vector<Vec3> lights;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0)), zMin = std::sin(10.0 * std::numbers::pi / 180);
    for (int k = 0; k < kNormalLights; ++k) {
        const double z = zMin + (1 - zMin) * (k + 0.5) / kNormalLights, r = std::sqrt(1 - z * z), a = golden * k;
        lights.push_back({float(r * std::cos(a)), float(r * std::sin(a)), float(z)});
    }
    double g[3][3] = {}, inv[3][3];
    for (const Vec3& l : lights) {
        const double v[3] = {l.x, l.y, l.z};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) g[i][j] += v[i] * v[j];
    }
    const double det = g[0][0] * (g[1][1] * g[2][2] - g[1][2] * g[2][1]) -
                       g[0][1] * (g[1][0] * g[2][2] - g[1][2] * g[2][0]) +
                       g[0][2] * (g[1][0] * g[2][1] - g[1][1] * g[2][0]);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const int a = (j + 1) % 3, b = (j + 2) % 3, c = (i + 1) % 3, d = (i + 2) % 3;
            inv[i][j] = (g[a][c] * g[b][d] - g[a][d] * g[b][c]) / det;  // cofactor transpose
        }
    std::vector<double> m(3 * std::size_t(terms), 0.0);
    for (const Vec3& l : lights) {
        const auto h = hshBasis(l);
        const double v[3] = {l.x, l.y, l.z};
        for (int i = 0; i < 3; ++i) {
            const double w = inv[i][0] * v[0] + inv[i][1] * v[1] + inv[i][2] * v[2];
            for (int t = 0; t < terms; ++t) m[std::size_t(i * terms + t)] += w * h[std::size_t(t)];
        }
    }
    return m;
}

}  // namespace

std::vector<float> rtiNormals(const Rti& rti, const Exec& exec) {
    if (rti.bands < 1 || rti.terms < 1 || rti.terms > 9 || rti.pixelCount() == 0 ||
        rti.coeffs.size() != rti.pixelCount() * std::size_t(rti.bands) * std::size_t(rti.terms))
        throw Error("rtiNormals: not a valid HSH image");
    const std::vector<double> m = normalProjection(rti.terms);
    const std::size_t pixels = rti.pixelCount();
    std::vector<float> out(pixels * 3);
    detail::parallelFor(std::int64_t(pixels), 1 << 14, exec, [&](std::int64_t p0, std::int64_t p1) {
        for (std::int64_t p = p0; p < p1; ++p) {
            double n[3] = {0, 0, 0};
            for (int b = 0; b < rti.bands; ++b)
                for (int t = 0; t < rti.terms; ++t) {
                    const double c = rti.plane(b, t)[p];
                    for (int i = 0; i < 3; ++i) n[i] += m[std::size_t(i * rti.terms + t)] * c;
                }
            // Surfaces face the camera: a normal below the horizon (noise, shadowed pixels) is
            // brought onto it; a pixel black under every light faces the camera.
            n[2] = std::max(n[2], 0.0);
            const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int i = 0; i < 3; ++i)
                out[std::size_t(p) * 3 + i] = len > 1e-12 ? float(n[i] / len) : (i == 2 ? 1.0f : 0.0f);
        }
    });
    return out;
}

}  // namespace ptm
