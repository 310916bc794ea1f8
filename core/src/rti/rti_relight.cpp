// SPDX-License-Identifier: Apache-2.0
// HSH .rti relighting in every mode: the enhancement modes defined as for PTMs (docs/relighting.md),
// with the pixel's normal from computeNormals and the tangent plane taken of the HSH function itself.

#include <algorithm>
#include <cmath>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/rti.hpp"
#include "relight/relight_internal.hpp"
#include "rti/rti_internal.hpp"

namespace ptm {
namespace {

constexpr float kLuma[3] = {0.299f, 0.587f, 0.114f};  // the PTM modes' luminance weights

// The light on the hemisphere above (lu, lv), kept a little inside the unit disc so that the
// finite differences around a rim normal stay on the hemisphere.
Vec3 lightAbove(double lu, double lv) {
    const double r = std::sqrt(lu * lu + lv * lv), rMax = 1.0 - 2e-3;
    if (r > rMax) lu *= rMax / r, lv *= rMax / r;
    return {float(lu), float(lv), float(std::sqrt(std::max(0.0, 1.0 - lu * lu - lv * lv)))};
}

// Per pixel: band value at the normal, and its derivatives along lu and lv there.
struct Tangent {
    float value, du, dv;
};

// The diffuse-gain tangent plane of band b at (nu, nv): T(lu, lv) = f(n) + grad f(n) . (l - n),
// the gradient by central differences of the basis (f is linear in the coefficients).
Tangent tangentAt(const Rti& rti, int band, std::size_t p, double nu, double nv) {
    constexpr double h = 1e-3;
    const Vec3 n = lightAbove(nu, nv);
    const auto b0 = hshBasis(n), bu1 = hshBasis(lightAbove(n.x + h, n.y)), bu0 = hshBasis(lightAbove(n.x - h, n.y)),
               bv1 = hshBasis(lightAbove(n.x, n.y + h)), bv0 = hshBasis(lightAbove(n.x, n.y - h));
    double v = 0, du = 0, dv = 0;
    for (int t = 0; t < rti.terms; ++t) {
        const double c = rti.plane(band, t)[p];
        v += c * b0[t];
        du += c * (bu1[t] - bu0[t]);
        dv += c * (bv1[t] - bv0[t]);
    }
    return {float(v), float(du / (2 * h)), float(dv / (2 * h))};
}

}  // namespace

std::vector<float> relightFloat(const Rti& rti, Vec3 light, const RelightParams& params, const Exec& exec) {
    const detail::Shading sh = detail::makeShading(light, params);  // validates params and light
    if (params.mode == RelightMode::Default) return detail::relightRtiDefault(rti, light, exec);
    detail::checkRelightableRti(rti);
    const Vec3 l = normalized(light);
    const std::vector<float> normals = computeNormals(rti, exec);
    const std::size_t pixels = rti.pixelCount();
    std::vector<float> out(pixels * 3);
    const std::array<float, 9> h = hshBasis(l);
    detail::parallelFor(std::int64_t(pixels), 1 << 14, exec, [&](std::int64_t p0, std::int64_t p1) {
        for (std::size_t p = std::size_t(p0); p < std::size_t(p1); ++p) {
            const float* n = &normals[p * 3];
            float rgb[3];
            if (params.mode == RelightMode::Normals) {
                for (int k = 0; k < 3; ++k) rgb[k] = (n[k] + 1) * 0.5f;
            } else {
                float band[3] = {0, 0, 0};  // unclamped f_b(l), a gray file's band repeated
                for (int b = 0; b < rti.bands; ++b) {
                    float s = 0;
                    for (int t = 0; t < rti.terms; ++t) s += rti.plane(b, t)[p] * h[std::size_t(t)];
                    band[b] = s;
                }
                for (int k = rti.bands; k < 3; ++k) band[k] = band[0];
                if (params.mode == RelightMode::DiffuseGain) {
                    // L' = g*L + (1-g)*T, T the tangent plane of L at the normal (as for PTMs).
                    for (int k = 0; k < 3; ++k) {
                        const Tangent tg = tangentAt(rti, std::min(k, rti.bands - 1), p, n[0], n[1]);
                        const float plane = tg.value + tg.du * (l.x - n[0]) + tg.dv * (l.y - n[1]);
                        rgb[k] = params.gain * band[k] + (1 - params.gain) * plane;
                    }
                } else {  // Specular: as for RGB PTMs, kd*L_c + ks*max(0, n.H)^e * Y
                    const float dot = n[0] * sh.half.x + n[1] * sh.half.y + n[2] * sh.half.z;
                    const float spec = sh.highlight ? params.ks * std::pow(std::max(0.0f, dot), params.exponent) : 0.0f;
                    const float Y = kLuma[0] * band[0] + kLuma[1] * band[1] + kLuma[2] * band[2];
                    for (int k = 0; k < 3; ++k) rgb[k] = params.kd * band[k] + spec * Y;
                }
            }
            for (int k = 0; k < 3; ++k) out[p * 3 + k] = std::isnan(rgb[k]) ? 0.0f : std::clamp(rgb[k], 0.0f, 1.0f);
        }
    });
    return out;
}

Image8 relight8(const Rti& rti, Vec3 light, const RelightParams& params, const Exec& exec) {
    const std::vector<float> f = relightFloat(rti, light, params, exec);
    Image8 out(rti.width, rti.height);
    detail::parallelFor(std::int64_t(f.size()), 1 << 16, exec, [&](std::int64_t begin, std::int64_t end) {
        for (std::int64_t k = begin; k < end; ++k) out.pixels[k] = std::uint8_t(f[k] * 255.0f + 0.5f);
    });
    return out;
}

}  // namespace ptm
