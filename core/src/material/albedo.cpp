// SPDX-License-Identifier: Apache-2.0
// albedoMap: a PTM's colour with the light taken out, from its polynomials alone.
#include <algorithm>

#include "parallel/parallel.hpp"
#include "ptm/material.hpp"
#include "ptm/relight.hpp"
#include "relight/relight_internal.hpp"

namespace ptm {

std::vector<float> albedoMap(const Ptm& ptm, AlbedoMethod method, const Exec& exec) {
    std::vector<float> rgb;
    if (method == AlbedoMethod::Front) {
        rgb = relightFloat(ptm, {0, 0, 1}, {}, exec);
    } else {
        rgb.resize(ptm.pixelCount() * 3);
        const CoeffView view = CoeffView::of(ptm);
        const int width = ptm.width();
        detail::parallelFor(ptm.height(), detail::rowGrain(width), exec, [&](std::int64_t y0, std::int64_t y1) {
            for (int y = int(y0); y < int(y1); ++y)
                for (int x = 0; x < width; ++x) {
                    float c[18], lum[6];
                    detail::loadPixel(view, x, y, c);
                    detail::normalPolynomial(c, ptm.kind(), lum);
                    // Peak: where polynomialNormal puts the luminance's maximum (the Lambertian
                    // normal lies beyond it on tilted facets, so it would not give the maximum).
                    float u = 0, v = 0;
                    if (method == AlbedoMethod::Peak) {
                        const Vec3 n = polynomialNormal(lum);
                        u = n.x, v = n.y;
                    }
                    // Mean of a0·u² + a1·v² + a2·uv + a3·u + a4·v + a5 over the unit disk.
                    auto value = [&](const float* a) {
                        return method == AlbedoMethod::Peak ? evalPolynomial(a, u, v) : 0.25f * (a[0] + a[1]) + a[5];
                    };
                    float* out = &rgb[3 * (std::size_t(y) * width + x)];
                    if (ptm.kind() == Kind::Lrgb) {
                        const float l = value(c);
                        for (int k = 0; k < 3; ++k) out[k] = c[lrgbColourPlane(k)] * l;
                    } else {
                        for (int k = 0; k < 3; ++k) out[k] = value(&c[rgbCoeffPlane(k, 0)]);
                    }
                }
        });
    }
    for (float& value : rgb) value = std::clamp(value, 0.0f, 1.0f);
    return rgb;
}

}  // namespace ptm
