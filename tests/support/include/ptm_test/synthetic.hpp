// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file synthetic.hpp
/// Synthetic PTMs and HSH files made in code, shared by every test suite and benchmark (library
/// ptmkit_test_support), so no binary fixture lives in the repository. Each maker is
/// deterministic: the tests' expected values depend on these exact coefficients, so change a
/// maker only together with the tests that use it.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ptm/model.hpp"

namespace ptm::test {

/// A smooth, non-trivial PTM: every plane a different low-frequency pattern within realistic
/// ranges (a0..a2 mostly negative, a5 around 0.5, colour in [0, 1]); mt19937 phases from `seed`.
ptm::Ptm smoothPtm(int w, int h, ptm::PtmFormat kind, unsigned seed = 1);

/// Random coefficients shaped like real ones (a peaked L around 1, colours in [0, 1]) but wide
/// enough that some pixels clamp at 0 and at 1 (mt19937 from `seed`, pixel after pixel).
ptm::Ptm randomPtm(int w, int h, ptm::PtmFormat kind, unsigned seed);

/// The same distributions as randomPtm from a cheap generator, plane after plane: for the
/// benchmarks' gigabyte inputs, where mt19937 would dominate the setup time.
ptm::Ptm cheapRandomPtm(int w, int h, ptm::PtmFormat kind);

/// A 1x1 PTM holding the given coefficients (9 for LRGB, 18 for RGB).
template <std::size_t N>
ptm::Ptm onePixel(const std::array<float, N>& c) {
    static_assert(N == 9 || N == 18);
    ptm::Ptm p(1, 1, N == 9 ? ptm::PtmFormat::Lrgb : ptm::PtmFormat::Rgb);
    for (std::size_t i = 0; i < N; ++i) p.plane(int(i))[0] = c[i];
    return p;
}

/// A bumpy LRGB texture: a dense random field of round bumps plus fine grain (a periodic height
/// map), lit as a Lambertian surface, L(l) ≈ n·l with sqrt(1 - lu² - lv²) ≈ 1 - (lu² + lv²)/2;
/// bumps reddish stone, the ground between them greyish, so colour and shape both carry the
/// texture. `bumps` <= 0 chooses a count that covers the image.
ptm::Ptm bumpyPtm(int width, int height, std::uint32_t seed = 1, int bumps = 0, float radius = 10.0f);

/// A smooth LRGB PTM whose relit images change visibly with the light: a dome-shaped L with a
/// tilt that varies across the image, and a colour ramp (no randomness).
ptm::Ptm domeLrgb(int w, int h);
/// An RGB PTM: domeLrgb's polynomial scaled per channel by its colour ramp (times 1.2).
ptm::Ptm domeRgb(int w, int h);

/// The PTM interleaved like an OpenCV CV_32FC(n) Mat: coefficients a0..a5 in order, colour
/// channels in B,G,R order (LRGB: channels 6,7,8 = B,G,R; RGB: blocks B, G, R), `extra` unused
/// channels after them (e.g. alpha), rows padded by `padding` floats (poisoned with -99).
struct Interleaved {
    std::vector<float> data;
    int channels = 0;
    std::ptrdiff_t rowStride = 0;
    std::array<int, 18> order{};  ///< order[plane] = channel
    ptm::CoeffView view(const ptm::Ptm& p) const {
        return ptm::CoeffView::interleaved(data.data(), p.width(), p.height(), p.kind(), channels, rowStride,
                                           order.data());
    }
};
Interleaved interleaveBgr(const ptm::Ptm& p, int extra = 0, int padding = 7);

/// The bytes of an HSH .rti written by hand (independent of the core's writer, so readers are
/// checked against the layout of docs/format.md, not against our own encoder): `header`, then
/// the `terms` scales and biases (float32 LE), then per pixel (rows top first), per band, per
/// term the byte byteAt(x, y, band, term).
struct RtiLayout {
    int width = 0, height = 0, bands = 3, terms = 9;
    std::vector<float> scale, bias;  ///< `terms` each
    std::string header;              ///< empty: "#HSH1.2", "3", "w h bands", "terms 2 1", CRLF line ends
};
template <typename ByteAt>
std::vector<std::uint8_t> rtiBytes(const RtiLayout& l, ByteAt&& byteAt);

/// Appends f as 4 little-endian bytes.
void appendFloatLE(std::vector<std::uint8_t>& out, float f);
/// The default header line block of rtiBytes.
std::string rtiHeader(const RtiLayout& l);

template <typename ByteAt>
std::vector<std::uint8_t> rtiBytes(const RtiLayout& l, ByteAt&& byteAt) {
    const std::string header = l.header.empty() ? rtiHeader(l) : l.header;
    std::vector<std::uint8_t> out(header.begin(), header.end());
    for (float s : l.scale) appendFloatLE(out, s);
    for (float b : l.bias) appendFloatLE(out, b);
    for (int y = 0; y < l.height; ++y)
        for (int x = 0; x < l.width; ++x)
            for (int band = 0; band < l.bands; ++band)
                for (int t = 0; t < l.terms; ++t) out.push_back(std::uint8_t(byteAt(x, y, band, t)));
    return out;
}

}  // namespace ptm::test
