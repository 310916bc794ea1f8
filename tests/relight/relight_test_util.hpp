#pragma once
// Small fixtures for the relight suites: PTMs built from explicit or seeded random coefficients.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "ptm/model.hpp"
#include "ptm/relight.hpp"

namespace ptm::test {

/// A 1x1 PTM holding the given coefficients (9 for LRGB, 18 for RGB).
template <std::size_t N>
Ptm onePixel(const std::array<float, N>& c) {
    static_assert(N == 9 || N == 18);
    Ptm p(1, 1, N == 9 ? Kind::Lrgb : Kind::Rgb);
    for (std::size_t i = 0; i < N; ++i) p.plane(int(i))[0] = c[i];
    return p;
}

/// Random coefficients shaped like real ones (a peaked L around 1, colours in [0,1]) but wide
/// enough that some pixels clamp at 0 and at 1.
inline Ptm randomPtm(int w, int h, Kind kind, unsigned seed) {
    Ptm p(w, h, kind);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> quad(-1.2f, 0.3f), lin(-0.6f, 0.6f), cst(0.2f, 1.4f), col(0.0f, 1.0f);
    const int polys = kind == Kind::Lrgb ? 1 : 3;
    for (std::size_t i = 0; i < p.pixelCount(); ++i) {
        for (int k = 0; k < polys; ++k) {
            float* a[6];
            for (int j = 0; j < 6; ++j) a[j] = p.plane(6 * k + j) + i;
            *a[0] = quad(rng), *a[1] = quad(rng), *a[2] = lin(rng) * 0.5f;
            *a[3] = lin(rng), *a[4] = lin(rng), *a[5] = cst(rng);
        }
        if (kind == Kind::Lrgb)
            for (int c = 0; c < 3; ++c) p.plane(lrgbColourPlane(c))[i] = col(rng);
    }
    return p;
}

/// The PTM interleaved like an OpenCV CV_32FC(n) Mat: coefficients a0..a5 in order, colour
/// channels in B,G,R order (LRGB: channels 6,7,8 = B,G,R; RGB: blocks B, G, R), `extra` unused
/// channels after them (e.g. alpha), rows padded by `padding` floats.
struct Interleaved {
    std::vector<float> data;
    int channels = 0;
    std::ptrdiff_t rowStride = 0;
    std::array<int, 18> order{};  // order[plane] = channel
    CoeffView view(const Ptm& p) const {
        return CoeffView::interleaved(data.data(), p.width(), p.height(), p.kind(), channels, rowStride, order.data());
    }
};

inline Interleaved interleaveBgr(const Ptm& p, int extra = 0, int padding = 7) {
    Interleaved r;
    r.channels = p.planes() + extra;
    r.rowStride = std::ptrdiff_t(p.width()) * r.channels + padding;
    for (int q = 0; q < p.planes(); ++q)
        r.order[q] = p.kind() == Kind::Lrgb ? (q < 6 ? q : 6 + (8 - q)) : 6 * (2 - q / 6) + q % 6;
    r.data.assign(std::size_t(r.rowStride) * std::size_t(p.height()), -99.0f);  // padding is poison
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x)
            for (int q = 0; q < p.planes(); ++q)
                r.data[std::size_t(y * r.rowStride + x * r.channels + r.order[q])] = p.at(q, x, y);
    return r;
}

}  // namespace ptm::test
