// SPDX-License-Identifier: Apache-2.0
#pragma once
// Synthetic captures for the fitting tests: lights, images rendered from known PTMs.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "ptm/fit.hpp"

namespace ptm::test {

/// n lights spread over the upper hemisphere (golden-angle spiral, elevations 25°..85°).
inline std::vector<ptm::Vec3> spreadLights(int n) {
    std::vector<ptm::Vec3> out;
    for (int i = 0; i < n; ++i) {
        const double elev = (25.0 + 60.0 * (i + 0.5) / n) * M_PI / 180.0;
        const double az = i * 2.399963229728653;
        out.push_back(
            {float(std::cos(elev) * std::cos(az)), float(std::cos(elev) * std::sin(az)), float(std::sin(elev))});
    }
    return out;
}

inline double biquad(const float* a, const ptm::Vec3& l) {
    return a[0] * l.x * l.x + a[1] * l.y * l.y + a[2] * l.x * l.y + a[3] * l.x + a[4] * l.y + a[5];
}

/// Float RGB photos (interleaved) of pixels whose channel c follows coefficient set coeff[p][c].
struct Capture {
    int width = 0, height = 0;
    std::vector<ptm::Vec3> lights;
    std::vector<std::vector<float>> images;  // per light, w*h*3
    std::vector<ptm::ImageView> views() const {
        std::vector<ptm::ImageView> v;
        for (const auto& im : images)
            v.push_back(ptm::ImageView::packed(im.data(), width, height, 3, ptm::SampleType::F32));
        return v;
    }
};

/// Lambertian-ish relief with colour, plus optional Gaussian noise: a realistic but non-PTM signal.
inline Capture lambertCapture(int w, int h, int n, double noise, unsigned seed) {
    Capture c;
    c.width = w, c.height = h;
    c.lights = spreadLights(n);
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise);
    for (const auto& l : c.lights) {
        std::vector<float> im(std::size_t(w) * h * 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double nx = 0.5 * std::sin(x * 0.3), ny = 0.4 * std::cos(y * 0.23 + x * 0.05);
                const double len = std::sqrt(nx * nx + ny * ny + 1);
                const double shade = std::max(0.0, (nx * l.x + ny * l.y + l.z) / len);
                const double col[3] = {0.8, 0.55 + 0.3 * std::sin(x * 0.1), 0.3 + 0.2 * std::cos(y * 0.07)};
                for (int ch = 0; ch < 3; ++ch)
                    im[(std::size_t(y) * w + x) * 3 + ch] = float(col[ch] * shade + (noise > 0 ? gauss(rng) : 0.0));
            }
        c.images.push_back(std::move(im));
    }
    return c;
}

/// Quantises float images to 8 bits.
inline std::vector<std::uint8_t> toU8(const std::vector<float>& f) {
    std::vector<std::uint8_t> out(f.size());
    for (std::size_t i = 0; i < f.size(); ++i)
        out[i] = std::uint8_t(std::lround(std::clamp(f[i], 0.0f, 1.0f) * 255.0f));
    return out;
}

}  // namespace ptm::test
