// SPDX-License-Identifier: Apache-2.0
// Relighting in the enhancement modes (diffuse gain, specular, normals): per pixel, any view.
// Not dispatched: per-pixel code around lambertianNormal and pow, which the compiler does not
// vectorise at any level.

#include <algorithm>
#include <cmath>

#include "relight/relight_internal.hpp"

namespace ptm::detail {
namespace {

// rgb (in R,G,B order) of one pixel whose coefficients are c.
void shadePixel(const float* c, PtmFormat kind, const Shading& s, float rgb[3]) {
    float a[6];
    normalPolynomial(c, kind, a);
    const Vec3 n = lambertianNormal(a);
    switch (s.params.mode) {
        case RelightMode::Normals:
            rgb[0] = (n.x + 1) * 0.5f;
            rgb[1] = (n.y + 1) * 0.5f;
            rgb[2] = (n.z + 1) * 0.5f;
            return;
        case RelightMode::DiffuseGain: {
            float g[6];
            if (kind == PtmFormat::Lrgb) {
                diffuseGainCoeffs(c, n.x, n.y, s.params.gain, g);
                const float L = evalPolynomial(g, s.lu, s.lv);
                for (int k = 0; k < 3; ++k) rgb[k] = c[6 + k] * L;
            } else {
                for (int k = 0; k < 3; ++k) {
                    diffuseGainCoeffs(c + 6 * k, n.x, n.y, s.params.gain, g);
                    rgb[k] = evalPolynomial(g, s.lu, s.lv);
                }
            }
            return;
        }
        case RelightMode::Specular: {
            const float dot = n.x * s.half.x + n.y * s.half.y + n.z * s.half.z;
            const float spec = s.highlight ? s.params.ks * std::pow(std::max(0.0f, dot), s.params.exponent) : 0.0f;
            if (kind == PtmFormat::Lrgb) {
                const float L = evalPolynomial(c, s.lu, s.lv);
                for (int k = 0; k < 3; ++k) rgb[k] = (s.params.kd * c[6 + k] + spec) * L;
            } else {
                // RGB: the channel's own relit value plays colour * L, the luminance polynomial L.
                const float Y = evalPolynomial(a, s.lu, s.lv);
                for (int k = 0; k < 3; ++k) rgb[k] = s.params.kd * evalPolynomial(c + 6 * k, s.lu, s.lv) + spec * Y;
            }
            return;
        }
        case RelightMode::Default:  // rendered by the row kernels; never dispatched here
            rgb[0] = rgb[1] = rgb[2] = 0;
            return;
    }
}

}  // namespace

template <class T>
void enhancedRows(const CoeffView& v, const Shading& s, const RgbBuffer<T>& out, const int slot[3], int y0, int y1) {
    float c[18], rgb[3];
    for (int y = y0; y < y1; ++y) {
        T* row = out.data + std::ptrdiff_t(y) * out.rowStride;
        for (int x = 0; x < v.width; ++x) {
            loadPixel(v, x, y, c);
            shadePixel(c, v.kind, s, rgb);
            for (int k = 0; k < 3; ++k) store(rgb[slot[k]], row[3 * x + k]);
        }
    }
}

template void enhancedRows(const CoeffView&, const Shading&, const RgbBuffer<float>&, const int[3], int, int);
template void enhancedRows(const CoeffView&, const Shading&, const RgbBuffer<std::uint8_t>&, const int[3], int, int);

}  // namespace ptm::detail
