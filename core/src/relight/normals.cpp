// SPDX-License-Identifier: Apache-2.0
// Surface normals: the maximum of the luminance polynomial, refined by a Lambertian fit over the
// lights facing it (docs/relighting.md, "Normal").

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "parallel/parallel.hpp"
#include "relight/relight_internal.hpp"

namespace ptm {
namespace {

// On the circle (cos t, sin t): L = A + B cos 2t + C sin 2t + a3 cos t + a4 sin t with
// B = (a0 - a1)/2, C = a2/2 (A does not move the maximum).
struct CirclePoly {
    double B, C, a3, a4;
    double f(double c, double s) const { return B * (c * c - s * s) + C * (2 * c * s) + a3 * c + a4 * s; }
    double df(double c, double s) const { return -4 * B * c * s + 2 * C * (c * c - s * s) - a3 * s + a4 * c; }
    double d2f(double c, double s) const { return -4 * B * (c * c - s * s) - 8 * C * c * s - a3 * c - a4 * s; }
};

// A trigonometric polynomial of degree 2 has at most 4 local maxima, so the best of 64 samples
// (5.6 degrees apart) lies next to the global one; Newton refines it within one step of that
// sample, and the result is never worse than the sample (a test checks it against a dense grid).
constexpr int kSamples = 64;
constexpr double kStep = 2 * std::numbers::pi / kSamples;

struct SampleTable {
    double c[kSamples], s[kSamples];
    SampleTable() {
        for (int k = 0; k < kSamples; ++k) c[k] = std::cos(k * kStep), s[k] = std::sin(k * kStep);
    }
};

// The maximum of L over the unit circle, as the point (lu, lv) on it.
void circleMaximum(const double a[6], double& lu, double& lv) {
    static const SampleTable table;
    const CirclePoly p{(a[0] - a[1]) / 2, a[2] / 2, a[3], a[4]};
    int best = 0;
    double bestF = p.f(table.c[0], table.s[0]);
    for (int k = 1; k < kSamples; ++k) {
        const double f = p.f(table.c[k], table.s[k]);
        if (f > bestF) best = k, bestF = f;
    }
    const double t0 = best * kStep;
    double t = t0;
    for (int it = 0; it < 30; ++it) {
        const double c = std::cos(t), s = std::sin(t), d2 = p.d2f(c, s);
        if (!(d2 < 0)) break;  // not locally concave: keep what we have
        const double next = t - p.df(c, s) / d2;
        if (!(std::abs(next - t0) <= kStep)) break;  // left the bracket: keep what we have
        const bool converged = std::abs(next - t) < 1e-13;
        t = next;
        if (converged) break;
    }
    lu = std::cos(t);
    lv = std::sin(t);
    if (!(p.f(lu, lv) >= bestF)) lu = table.c[best], lv = table.s[best];  // never worse than the sample
}

}  // namespace

Vec3 polynomialNormal(const float af[6]) {
    double a[6];
    bool constant = true;
    for (int i = 0; i < 6; ++i) {
        if (!std::isfinite(af[i])) return {0, 0, 1};
        a[i] = af[i];
        if (i < 5 && a[i] != 0) constant = false;
    }
    if (constant) return {0, 0, 1};  // every direction is a maximum: call the surface flat

    // The PTM paper's normal is the maximum of L over the disc. Where L is concave with its peak
    // inside the disc, that is its stationary point. Elsewhere (a saddle, a bowl, or a peak beyond
    // the rim) the disc's maximum lies on the rim and is decided by the quadratic terms, which
    // lights from the upper hemisphere determine poorly (on a matte sphere lit from 47-82 degrees,
    // the rim maximum is a median 38 degrees off the geometry). There the normal is the peak of L's
    // Lambertian part a3·lu + a4·lv + a5·lz over the hemisphere, the direction (a3, a4, a5):
    // the linear terms are well determined by any spread of lights.
    const double det = 4 * a[0] * a[1] - a[2] * a[2];
    if (det > 0 && a[0] < 0) {  // negative-definite Hessian: the stationary point is the maximum
        const double lu = (a[2] * a[4] - 2 * a[1] * a[3]) / det, lv = (a[2] * a[3] - 2 * a[0] * a[4]) / det;
        if (std::isfinite(lu) && std::isfinite(lv) && lu * lu + lv * lv <= 1.0)
            return {float(lu), float(lv), float(std::sqrt(std::max(0.0, 1.0 - lu * lu - lv * lv)))};
    }
    const double z = std::max(0.0, a[5]), norm = std::sqrt(a[3] * a[3] + a[4] * a[4] + z * z);
    if (!(norm > 0) || !std::isfinite(norm)) {
        // No linear part pointing up (L flat but for its quadratic terms): the disc's maximum.
        double lu = 0, lv = 0;
        circleMaximum(a, lu, lv);
        return {float(lu), float(lv), 0.0f};
    }
    return {float(a[3] / norm), float(a[4] / norm), float(z / norm)};
}

namespace {

// The Lambertian fit over the lights facing a normal: g = M(n) a with M(n) = (sum l l^T)^-1 sum l p(l)^T
// over the dome's lights l with n.l >= 0 (p(l) = the six monomials). M depends only on which
// lights face n, so it is tabulated on a grid over the disc of (nx, ny).
// The dome: 100 golden-spiral directions at elevations 20..80 degrees and their mirror images in
// x and y, so a polynomial symmetric about the axes gets a normal on them. An odd grid puts one
// cell's centre on (0, 0) for the same reason.
constexpr int kSpiralLights = 100, kDomeLights = 4 * kSpiralLights;
constexpr int kGrid = 65;  // cells per side over [-1, 1]^2
constexpr int kLambertIterations = 5;

struct FacingTable {
    std::vector<float> m;  // kGrid * kGrid cells of 3 x 6, row-major
    FacingTable() : m(std::size_t(kGrid) * kGrid * 18, 0.0f) {
        double lights[kDomeLights][3];
        for (int k = 0; k < kSpiralLights; ++k) {
            const double elev = (20.0 + 60.0 * (k + 0.5) / kSpiralLights) * std::numbers::pi / 180,
                         az = k * 2.399963229728653;
            for (int mirror = 0; mirror < 4; ++mirror) {
                double* l = lights[4 * k + mirror];
                l[0] = (mirror & 1 ? -1 : 1) * std::cos(elev) * std::cos(az);
                l[1] = (mirror & 2 ? -1 : 1) * std::cos(elev) * std::sin(az);
                l[2] = std::sin(elev);
            }
        }
        for (int cy = 0; cy < kGrid; ++cy)
            for (int cx = 0; cx < kGrid; ++cx) {
                double nx = -1 + (cx + 0.5) * 2.0 / kGrid, ny = -1 + (cy + 0.5) * 2.0 / kGrid;
                const double r2 = nx * nx + ny * ny;
                if (r2 > 1) nx /= std::sqrt(r2), ny /= std::sqrt(r2);
                const double nz = std::sqrt(std::max(0.0, 1 - nx * nx - ny * ny));
                double A[3][3] = {}, B[3][6] = {};
                for (const auto& l : lights) {
                    if (nx * l[0] + ny * l[1] + nz * l[2] < 0) continue;
                    const double p[6] = {l[0] * l[0], l[1] * l[1], l[0] * l[1], l[0], l[1], 1.0};
                    for (int i = 0; i < 3; ++i) {
                        for (int j = 0; j < 3; ++j) A[i][j] += l[i] * l[j];
                        for (int j = 0; j < 6; ++j) B[i][j] += l[i] * p[j];
                    }
                }
                // Invert A (3x3, symmetric positive definite: at least half the dome faces any normal).
                const double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
                                   A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
                                   A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
                if (!(std::abs(det) > 1e-9)) continue;  // leaves M = 0: the caller keeps its normal
                double inv[3][3];
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j) {
                        const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
                        inv[i][j] = (A[i1][j1] * A[i2][j2] - A[i1][j2] * A[i2][j1]) / det;
                    }
                float* cell = &m[(std::size_t(cy) * kGrid + cx) * 18];
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 6; ++j)
                        cell[i * 6 + j] = float(inv[i][0] * B[0][j] + inv[i][1] * B[1][j] + inv[i][2] * B[2][j]);
            }
    }
    const float* cell(float nx, float ny) const {
        const int cx = std::clamp(int((nx + 1) * 0.5f * kGrid), 0, kGrid - 1);
        const int cy = std::clamp(int((ny + 1) * 0.5f * kGrid), 0, kGrid - 1);
        return &m[(std::size_t(cy) * kGrid + cx) * 18];
    }
};

const FacingTable& facingTable() {
    static const FacingTable table;
    return table;
}

void applyCell(const float* m, const float a[6], double g[3]) {
    for (int i = 0; i < 3; ++i) {
        g[i] = 0;
        for (int j = 0; j < 6; ++j) g[i] += double(m[i * 6 + j]) * a[j];
    }
}

}  // namespace

void detail::lambertianVector(const float a[6], Vec3 n, double g[3]) { applyCell(facingTable().cell(n.x, n.y), a, g); }

Vec3 lambertianNormal(const float a[6]) {
    const FacingTable& table = facingTable();
    Vec3 n = polynomialNormal(a);
    const float* previous = nullptr;
    for (int it = 0; it < kLambertIterations; ++it) {
        const float* m = table.cell(n.x, n.y);
        if (m == previous) break;  // the same lights face the new normal: converged
        previous = m;
        double g[3];
        applyCell(m, a, g);
        g[2] = std::max(g[2], 0.0);
        const double norm = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (!(norm > 0) || !std::isfinite(norm)) break;  // no Lambertian part: keep the peak
        n = {float(g[0] / norm), float(g[1] / norm), float(g[2] / norm)};
    }
    return n;
}

void computeNormals(const CoeffView& coeffs, RgbBuffer<float> out, const Exec& exec) {
    detail::checkView(coeffs);
    detail::checkOutput(out, coeffs.width);
    detail::parallelFor(coeffs.height, detail::rowGrain(coeffs.width), exec, [&](std::int64_t y0, std::int64_t y1) {
        float c[18], a[6];
        for (int y = int(y0); y < int(y1); ++y) {
            float* row = out.data + std::ptrdiff_t(y) * out.rowStride;
            for (int x = 0; x < coeffs.width; ++x) {
                detail::loadPixel(coeffs, x, y, c);
                detail::normalPolynomial(c, coeffs.kind, a);
                const Vec3 n = lambertianNormal(a);
                row[3 * x + 0] = out.bgr ? n.z : n.x;
                row[3 * x + 1] = n.y;
                row[3 * x + 2] = out.bgr ? n.x : n.z;
            }
        }
    });
}

std::vector<float> computeNormals(const Ptm& ptm, const Exec& exec) {
    std::vector<float> out(ptm.pixelCount() * 3);
    computeNormals(CoeffView::of(ptm), RgbBuffer<float>{out.data(), std::ptrdiff_t(ptm.width()) * 3, false}, exec);
    return out;
}

}  // namespace ptm
