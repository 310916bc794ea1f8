// Surface normals from the maximum of the luminance polynomial.

#include <algorithm>
#include <cmath>
#include <numbers>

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
                const Vec3 n = polynomialNormal(a);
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
