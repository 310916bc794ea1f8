// SPDX-License-Identifier: Apache-2.0
#include "ptm_test/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

namespace ptm::test {

using ptm::Ptm;
using ptm::PtmFormat;

Ptm smoothPtm(int w, int h, PtmFormat kind, unsigned seed) {
    Ptm p(w, h, kind);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> phase(0.0f, 6.28f);
    for (int q = 0; q < p.planes(); ++q) {
        const float ph = phase(rng), fx = 2.0f + float(q % 3), fy = 1.0f + float(q % 4);
        const bool colour = kind == PtmFormat::Lrgb && q >= 6;
        const int i = kind == PtmFormat::Lrgb ? q : q % 6;
        const float centre = colour ? 0.5f : (i < 3 ? -0.3f : (i == 5 ? 0.5f : 0.0f));
        const float amp = colour ? 0.45f : 0.25f;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                p.at(q, x, y) = centre + amp * std::sin(ph + fx * float(x) / float(w) * 3.0f) *
                                             std::cos(fy * float(y) / float(h) * 3.0f);
    }
    return p;
}

Ptm randomPtm(int w, int h, PtmFormat kind, unsigned seed) {
    Ptm p(w, h, kind);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> quad(-1.2f, 0.3f), lin(-0.6f, 0.6f), cst(0.2f, 1.4f), col(0.0f, 1.0f);
    const int polys = kind == PtmFormat::Lrgb ? 1 : 3;
    for (std::size_t i = 0; i < p.pixelCount(); ++i) {
        for (int k = 0; k < polys; ++k) {
            float* a[6];
            for (int j = 0; j < 6; ++j) a[j] = p.plane(6 * k + j) + i;
            *a[0] = quad(rng), *a[1] = quad(rng), *a[2] = lin(rng) * 0.5f;
            *a[3] = lin(rng), *a[4] = lin(rng), *a[5] = cst(rng);
        }
        if (kind == PtmFormat::Lrgb)
            for (int c = 0; c < 3; ++c) p.plane(ptm::lrgbColourPlane(c))[i] = col(rng);
    }
    return p;
}

Ptm cheapRandomPtm(int w, int h, PtmFormat kind) {
    Ptm p(w, h, kind);
    std::uint64_t s = 0x9E3779B97F4A7C15ull;  // a linear congruential generator
    auto next = [&](float lo, float hi) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return lo + (hi - lo) * float(s >> 40) * (1.0f / 16777216.0f);
    };
    for (int q = 0; q < p.planes(); ++q) {
        const int i = kind == PtmFormat::Lrgb && q >= 6 ? -1 : q % 6;
        float* d = p.plane(q);
        for (std::size_t k = 0; k < p.pixelCount(); ++k) switch (i) {
                case 0:
                case 1:
                    d[k] = next(-1.2f, 0.3f);
                    break;
                case 2:
                    d[k] = next(-0.3f, 0.3f);
                    break;
                case 3:
                case 4:
                    d[k] = next(-0.6f, 0.6f);
                    break;
                case 5:
                    d[k] = next(0.2f, 1.4f);
                    break;
                default:
                    d[k] = next(0.0f, 1.0f);
            }
    }
    return p;
}

Ptm bumpyPtm(int width, int height, std::uint32_t seed, int bumps, float radius) {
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
    Ptm p(width, height, PtmFormat::Lrgb);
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

Ptm domeLrgb(int w, int h) {
    Ptm p(w, h, PtmFormat::Lrgb);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float u = (float(x) + 0.5f) / float(w), v = (float(y) + 0.5f) / float(h);
            const float a[9] = {-0.35f + 0.1f * u,
                                -0.3f - 0.1f * v,
                                0.15f * (u - v),
                                0.5f * (u - 0.5f),
                                0.5f * (0.5f - v),
                                0.75f + 0.2f * u * v,
                                u,
                                v,
                                0.3f + 0.4f * u * v};
            for (int k = 0; k < 9; ++k) p.at(k, x, y) = a[k];
        }
    return p;
}

Ptm domeRgb(int w, int h) {
    const Ptm l = domeLrgb(w, h);
    Ptm p(w, h, PtmFormat::Rgb);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                for (int i = 0; i < 6; ++i)
                    p.at(ptm::rgbCoeffPlane(c, i), x, y) = l.at(i, x, y) * l.at(ptm::lrgbColourPlane(c), x, y) * 1.2f;
    return p;
}

Interleaved interleaveBgr(const Ptm& p, int extra, int padding) {
    Interleaved r;
    r.channels = p.planes() + extra;
    r.rowStride = std::ptrdiff_t(p.width()) * r.channels + padding;
    for (int q = 0; q < p.planes(); ++q)
        r.order[q] = p.kind() == PtmFormat::Lrgb ? (q < 6 ? q : 6 + (8 - q)) : 6 * (2 - q / 6) + q % 6;
    r.data.assign(std::size_t(r.rowStride) * std::size_t(p.height()), -99.0f);  // padding is poison
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x)
            for (int q = 0; q < p.planes(); ++q)
                r.data[std::size_t(y * r.rowStride + x * r.channels + r.order[q])] = p.at(q, x, y);
    return r;
}

void appendFloatLE(std::vector<std::uint8_t>& out, float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    for (int i = 0; i < 4; ++i) out.push_back(std::uint8_t(bits >> (8 * i)));
}

std::string rtiHeader(const RtiLayout& l) {
    return "#HSH1.2\r\n3\r\n" + std::to_string(l.width) + " " + std::to_string(l.height) + " " +
           std::to_string(l.bands) + "\r\n" + std::to_string(l.terms) + " 2 1\r\n";
}

}  // namespace ptm::test
