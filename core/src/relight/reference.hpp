// SPDX-License-Identifier: Apache-2.0
#pragma once
// The plain reference of default relighting: per pixel, through CoeffView::at, one thread, no
// tricks. Tests check the fast kernels against it; bench_relight times both in one run.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "ptm/relight.hpp"

namespace ptm::detail {

inline void referenceStore(float v, float& out) { out = std::min(std::max(v, 0.0f), 1.0f); }
inline void referenceStore(float v, std::uint8_t& out) {
    out = std::uint8_t(std::floor(std::min(std::max(v, 0.0f), 1.0f) * 255.0f + 0.5f));
}

template <class T>
void relightReference(const CoeffView& v, Vec3 light, RgbBuffer<T> out) {
    const LightUV lulv = lightToUV(light);
    const float lu = lulv.lu, lv = lulv.lv;
    auto poly = [&](int first, int x, int y) {
        return v.at(first + 0, x, y) * (lu * lu) + v.at(first + 1, x, y) * (lv * lv) +
               v.at(first + 2, x, y) * (lu * lv) + v.at(first + 3, x, y) * lu + v.at(first + 4, x, y) * lv +
               v.at(first + 5, x, y);
    };
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x) {
            float rgb[3];
            if (v.kind == PtmFormat::Lrgb) {
                const float L = poly(0, x, y);
                for (int c = 0; c < 3; ++c) rgb[c] = v.at(lrgbColourPlane(c), x, y) * L;
            } else {
                for (int c = 0; c < 3; ++c) rgb[c] = poly(rgbCoeffPlane(c, 0), x, y);
            }
            T* px = out.data + std::ptrdiff_t(y) * out.rowStride + 3 * std::ptrdiff_t(x);
            for (int c = 0; c < 3; ++c) referenceStore(rgb[out.bgr ? 2 - c : c], px[c]);
        }
}

}  // namespace ptm::detail
