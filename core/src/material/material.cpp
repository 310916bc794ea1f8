// SPDX-License-Identifier: Apache-2.0
// The maps of a PTM as a PBR material (docs/materials.md).

#include "ptm/material.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/height.hpp"
#include "ptm/relight.hpp"
#include "relight/relight_internal.hpp"

namespace ptm {
namespace {

// Sharpness of a reflectance lobe: the curvature of L at the normal over its value there,
// -(a0 + a1) / L(n). A Lambertian pixel facing up, fitted over a dome of lights at 20°..80°,
// has the reference value below (the biquadratic fitted to lz); sharper lobes (gloss) exceed it.
double lobeSharpness(const float a[6], float u, float v) {
    const double value = evalPolynomial(a, u, v);
    return value > 1e-4 ? -(double(a[0]) + a[1]) / value : 0.0;
}

// The reference: least squares of the six monomials to lz over the dome lambertianNormal uses.
double lambertianSharpness() {
    double ata[6][6] = {}, atb[6] = {};
    for (int k = 0; k < 400; ++k) {
        const double e = (20.0 + 60.0 * (k + 0.5) / 400) * std::numbers::pi / 180, az = k * 2.399963229728653;
        const double x = std::cos(e) * std::cos(az), y = std::cos(e) * std::sin(az), z = std::sin(e);
        const double m[6] = {x * x, y * y, x * y, x, y, 1};
        for (int i = 0; i < 6; ++i) {
            atb[i] += m[i] * z;
            for (int j = 0; j < 6; ++j) ata[i][j] += m[i] * m[j];
        }
    }
    for (int i = 0; i < 6; ++i)  // Gauss-Jordan: the design is well conditioned
        for (int r = 0; r < 6; ++r) {
            if (r == i) continue;
            const double f = ata[r][i] / ata[i][i];
            for (int j = 0; j < 6; ++j) ata[r][j] -= f * ata[i][j];
            atb[r] -= f * atb[i];
        }
    double a[6];
    for (int i = 0; i < 6; ++i) a[i] = atb[i] / ata[i][i];
    return -(a[0] + a[1]) / a[5];
}

}  // namespace

std::vector<float> reliefOcclusion(int width, int height, std::span<const float> heights, bool periodic, int radius) {
    if (width < 1 || height < 1 || heights.size() != std::size_t(width) * height)
        throw Error("occlusion: heights must hold width*height floats", {}, "heights");
    constexpr int kDirections = 16;
    std::vector<float> out(heights.size());
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double h0 = heights[std::size_t(y) * width + x];
            double visible = 0;
            for (int d = 0; d < kDirections; ++d) {
                const double angle = 2 * std::numbers::pi * (d + 0.5) / kDirections;
                const double dx = std::cos(angle), dy = std::sin(angle);
                double tangent = 0;  // of the horizon's elevation
                for (int t = 1; t <= radius; ++t) {
                    int sx = int(std::lround(x + t * dx)), sy = int(std::lround(y + t * dy));
                    if (periodic)
                        sx = (sx % width + width) % width, sy = (sy % height + height) % height;
                    else if (sx < 0 || sy < 0 || sx >= width || sy >= height)
                        break;
                    tangent = std::max(tangent, (heights[std::size_t(sy) * width + sx] - h0) / t);
                }
                visible += 1 / (1 + tangent * tangent);  // cos² of the horizon's elevation
            }
            out[std::size_t(y) * width + x] = float(visible / kDirections);
        }
    return out;
}

MaterialMaps computeSurfaceMaps(const Ptm& ptm, const Exec& exec) {
    const int w = ptm.width(), h = ptm.height();
    const std::size_t n = ptm.pixelCount();
    MaterialMaps maps;
    maps.width = w, maps.height = h;
    maps.normals = computeNormals(ptm, exec);
    maps.baseColour.resize(3 * n);
    maps.roughness.resize(n);
    static const double reference = lambertianSharpness();
    const CoeffView view = CoeffView::of(ptm);
    bool anyLight = false;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            float c[18], a[6];
            detail::loadPixel(view, x, y, c);
            detail::normalPolynomial(c, ptm.kind(), a);
            const Vec3 nrm{maps.normals[3 * i], maps.normals[3 * i + 1], maps.normals[3 * i + 2]};
            // Albedo: the Lambertian fit's length along the normal, the shading divided out.
            auto albedo = [&](const float* poly) {
                double g[3];
                detail::lambertianVector(poly, nrm, g);
                return std::clamp(g[0] * nrm.x + g[1] * nrm.y + g[2] * nrm.z, 0.0, 1.0);
            };
            if (ptm.kind() == PtmFormat::Lrgb) {
                const double lum = albedo(a);
                for (int k = 0; k < 3; ++k) maps.baseColour[3 * i + k] = float(std::clamp(c[6 + k] * lum, 0.0, 1.0));
            } else {
                for (int k = 0; k < 3; ++k) maps.baseColour[3 * i + k] = float(albedo(&c[6 * k]));
            }
            const bool coloured = ptm.kind() == PtmFormat::Rgb || c[6] + c[7] + c[8] > 0;
            anyLight = anyLight || (coloured && evalPolynomial(a, nrm.x, nrm.y) > 1e-3f);
            // Roughness: a lobe e times as sharp as a Lambertian one gives 1/sqrt(e).
            const double e = lobeSharpness(a, nrm.x, nrm.y) / reference;
            maps.roughness[i] = float(std::clamp(1 / std::sqrt(std::max(e, 1.0)), 0.05, 1.0));
        }
    if (!anyLight)
        throw Error("material: no pixel reflects light (an all-black PTM has no usable normals)", {}, "coefficients");
    return maps;
}

MaterialMaps computeMaterial(const Ptm& ptm, const MaterialParams& params, const Exec& exec) {
    const int w = ptm.width(), h = ptm.height();
    MaterialMaps maps = computeSurfaceMaps(ptm, exec);
    HeightParams hp;
    hp.periodic = params.periodic;
    hp.robust = params.robust;
    hp.mask = params.mask;
    maps.heights = integrateNormals(w, h, maps.normals, hp, exec);
    maps.occlusion = reliefOcclusion(w, h, maps.heights, params.periodic);
    return maps;
}

}  // namespace ptm
