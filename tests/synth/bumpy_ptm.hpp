#pragma once
// A synthetic bumpy LRGB PTM made in code, so synthesis tests and benchmarks run without the
// shared data: a dense random field of round bumps plus fine grain (a periodic height map), lit as a Lambertian
// surface, L(l) ≈ n·l with sqrt(1 - lu² - lv²) ≈ 1 - (lu² + lv²)/2; bumps are reddish stone,
// the ground between them greyish, so colour and shape both carry the texture.
// Also used by bench/synth*.cpp (included by relative path).

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "ptm/model.hpp"

namespace ptm::test {

inline Ptm bumpyPtm(int width, int height, std::uint32_t seed = 1, int bumps = 0, float radius = 10.0f) {
    if (bumps <= 0) bumps = std::max(1, int(float(width) * float(height) / (radius * radius * 1.5f)));
    std::mt19937 rng(seed);
    auto uniform = [&](float lo, float hi) { return lo + (hi - lo) * float(rng() >> 8) * (1.0f / 16777216.0f); };
    std::vector<float> h(std::size_t(width) * height, 0.0f);
    for (int k = 0; k < bumps; ++k) {
        const float cx = uniform(0, float(width)), cy = uniform(0, float(height));
        const float r = radius * uniform(0.5f, 1.5f), amp = uniform(0.3f, 0.8f) * r;
        const int ir = int(std::ceil(r));
        for (int dy = -ir; dy <= ir; ++dy)
            for (int dx = -ir; dx <= ir; ++dx) {
                const float fx = float(int(cx) + dx) - cx, fy = float(int(cy) + dy) - cy;
                const float d2 = (fx * fx + fy * fy) / (r * r);
                if (d2 >= 1.0f) continue;
                const int x = ((int(cx) + dx) % width + width) % width, y = ((int(cy) + dy) % height + height) % height;
                h[std::size_t(y) * width + x] = std::max(h[std::size_t(y) * width + x], amp * std::sqrt(1.0f - d2));
            }
    }
    // Fine grain, so no two regions are exactly alike (as in real captures).
    for (float& v : h) v += uniform(0.0f, 0.05f);
    Ptm p(width, height, Kind::Lrgb);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            auto at = [&](int xx, int yy) {
                return h[std::size_t((yy + height) % height) * width + std::size_t((xx + width) % width)];
            };
            // Image y grows downward, light v upward: the v slope is the negative of the row gradient.
            const float gx = 0.5f * (at(x + 1, y) - at(x - 1, y)), gy = -0.5f * (at(x, y + 1) - at(x, y - 1));
            const float norm = std::sqrt(gx * gx + gy * gy + 1.0f);
            const float nx = -gx / norm, ny = -gy / norm, nz = 1.0f / norm;
            const float k = 0.9f;
            p.at(0, x, y) = -0.5f * k * nz;  // lu²
            p.at(1, x, y) = -0.5f * k * nz;  // lv²
            p.at(2, x, y) = 0.0f;
            p.at(3, x, y) = k * nx;
            p.at(4, x, y) = k * ny;
            p.at(5, x, y) = k * nz;
            const float t = std::min(1.0f, at(x, y) / (radius * 0.8f));
            p.at(6, x, y) = 0.45f + 0.35f * t;
            p.at(7, x, y) = 0.45f + 0.05f * t;
            p.at(8, x, y) = 0.45f - 0.15f * t;
        }
    return p;
}

}  // namespace ptm::test
