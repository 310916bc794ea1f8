// Relighting: the default mode's row kernels (the speed-critical part) and the enhancement modes.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "relight/deinterleave.hpp"
#include "relight/relight_internal.hpp"

namespace ptm {

void lightToUV(Vec3 light, float& lu, float& lv) {
    if (!std::isfinite(light.x) || !std::isfinite(light.y) || !std::isfinite(light.z) ||
        (light.x == 0 && light.y == 0 && light.z == 0))
        throw Error("light direction must be finite and non-zero", {}, "light");
    const Vec3 l = normalized(light);
    if (l.z >= 0) {
        lu = l.x;
        lv = l.y;
        return;
    }
    const double r = std::hypot(double(l.x), double(l.y));
    const double s = 1.0 - double(l.z);
    if (r == 0) {  // straight down: no azimuth, take the limit along +x
        lu = float(s);
        lv = 0;
        return;
    }
    lu = float(l.x / r * s);
    lv = float(l.y / r * s);
}

float evalPolynomial(const float a[6], float lu, float lv) {
    return detail::polyValue(detail::Monomials::of(lu, lv), a[0], a[1], a[2], a[3], a[4], a[5]);
}

namespace detail {

void checkView(const CoeffView& v) {
    if (v.width < 1 || v.height < 1 || v.width > Ptm::kMaxDimension || v.height > Ptm::kMaxDimension)
        throw Error("coefficient view size " + std::to_string(v.width) + "x" + std::to_string(v.height) +
                        " is outside 1.." + std::to_string(Ptm::kMaxDimension),
                    {}, "coeffs");
    for (int p = 0; p < planeCount(v.kind); ++p)
        if (!v.base[p]) throw Error("coefficient plane " + std::to_string(p) + " is missing (null)", {}, "coeffs");
}

template <class T>
void checkOutput(const RgbBuffer<T>& out, int width) {
    if (!out.data) throw Error("output buffer is null", {}, "out");
    if (out.rowStride < 3 * std::ptrdiff_t(width))
        throw Error("output row stride " + std::to_string(out.rowStride) + " is less than 3 x width (" +
                        std::to_string(3 * std::ptrdiff_t(width)) + ")",
                    {}, "out");
}
template void checkOutput(const RgbBuffer<float>&, int);
template void checkOutput(const RgbBuffer<std::uint8_t>&, int);

void diffuseGainCoeffs(const float a[6], float nu, float nv, float g, float out[6]) {
    const float k = 1.0f - g;
    out[0] = g * a[0];
    out[1] = g * a[1];
    out[2] = g * a[2];
    out[3] = k * (2 * a[0] * nu + a[2] * nv) + a[3];
    out[4] = k * (2 * a[1] * nv + a[2] * nu) + a[4];
    out[5] = k * (a[0] * nu * nu + a[1] * nv * nv + a[2] * nu * nv) + (a[3] - out[3]) * nu + (a[4] - out[4]) * nv +
             a[5];
}

namespace {

// ---- Default mode: contiguous row kernels -------------------------------------------------
// Every pointer is a __restrict parameter so GCC vectorises without runtime alias checks.
// The strided path gathers rows into contiguous scratch and calls the same kernels, so both
// paths run the same instructions on the same values: identical output by construction.

template <class T>
void lrgbRow(int n, const Monomials m, const float* __restrict a0, const float* __restrict a1,
             const float* __restrict a2, const float* __restrict a3, const float* __restrict a4,
             const float* __restrict a5, const float* __restrict c0, const float* __restrict c1,
             const float* __restrict c2, T* __restrict out) {
    for (int i = 0; i < n; ++i) {
        const float L = polyValue(m, a0[i], a1[i], a2[i], a3[i], a4[i], a5[i]);
        store(c0[i] * L, out[3 * i + 0]);
        store(c1[i] * L, out[3 * i + 1]);
        store(c2[i] * L, out[3 * i + 2]);
    }
}

// RGB kind, one output channel (every third element of out) at a time: 7 streams per pass.
template <class T>
void rgbChannelRow(int n, const Monomials m, const float* __restrict a0, const float* __restrict a1,
                   const float* __restrict a2, const float* __restrict a3, const float* __restrict a4,
                   const float* __restrict a5, T* __restrict out) {
    for (int i = 0; i < n; ++i)
        store(polyValue(m, a0[i], a1[i], a2[i], a3[i], a4[i], a5[i]), out[3 * i]);
}

// p[0..planes) = the row's planes; `slot[k]` = which colour (0=R) goes to output channel k.
template <class T>
void defaultRow(Kind kind, int n, const Monomials& m, const float* const* p, const int slot[3], T* out) {
    if (kind == Kind::Lrgb) {
        lrgbRow(n, m, p[0], p[1], p[2], p[3], p[4], p[5], p[6 + slot[0]], p[6 + slot[1]], p[6 + slot[2]], out);
        return;
    }
    for (int k = 0; k < 3; ++k) {
        const float* const* q = p + 6 * slot[k];
        rgbChannelRow(n, m, q[0], q[1], q[2], q[3], q[4], q[5], out + k);
    }
}

// Strided views are gathered in tiles of kTile pixels, so the scratch planes stay in L1.
constexpr int kTile = 512;

// Any other strided view: pixel after pixel, P planes of each into planar scratch.
template <int P>
void gatherTile(const float* const* rows, std::ptrdiff_t pixelStride, int n, float* __restrict dst) {
    for (int i = 0; i < n; ++i)
        for (int q = 0; q < P; ++q) dst[q * kTile + i] = rows[q][std::ptrdiff_t(i) * pixelStride];
}

template <class T>
void defaultRows(const CoeffView& v, const Monomials& m, const RgbBuffer<T>& out, const int slot[3], int y0,
                 int y1) {
    const int planes = planeCount(v.kind);
    const float* p[18];
    if (v.pixelStride == 1) {  // planar or contiguous: the kernels read the view directly
        for (int y = y0; y < y1; ++y) {
            const std::ptrdiff_t row = std::ptrdiff_t(y) * v.rowStride;
            for (int q = 0; q < planes; ++q) p[q] = v.base[q] + row;
            defaultRow(v.kind, v.width, m, p, slot, out.data + std::ptrdiff_t(y) * out.rowStride);
        }
        return;
    }
    std::vector<float> scratch(std::size_t(planes) * kTile);
    for (int q = 0; q < planes; ++q) p[q] = scratch.data() + std::size_t(q) * kTile;
    // Packed pixels (the OpenCV layout) are split whole with vector transposes; anything else
    // (extra channels, planes from several arrays) is gathered plane by plane.
    PackedPixels packed;
    const bool isPacked = packedPixels(v, packed);
    float* channelDst[18];
    if (isPacked)
        for (int q = 0; q < planes; ++q) channelDst[packed.channel[q]] = scratch.data() + std::size_t(q) * kTile;
    const float* rows[18];
    for (int y = y0; y < y1; ++y)
        for (int x0 = 0; x0 < v.width; x0 += kTile) {
            const int n = std::min(kTile, v.width - x0);
            const std::ptrdiff_t off = std::ptrdiff_t(y) * v.rowStride + std::ptrdiff_t(x0) * v.pixelStride;
            if (isPacked && v.kind == Kind::Lrgb) {
                splitPixels<9>(packed.data + off, n, channelDst);
            } else if (isPacked) {
                splitPixels<18>(packed.data + off, n, channelDst);
            } else {
                for (int q = 0; q < planes; ++q) rows[q] = v.base[q] + off;
                if (v.kind == Kind::Lrgb)
                    gatherTile<9>(rows, v.pixelStride, n, scratch.data());
                else
                    gatherTile<18>(rows, v.pixelStride, n, scratch.data());
            }
            defaultRow(v.kind, n, m, p, slot, out.data + std::ptrdiff_t(y) * out.rowStride + 3 * std::ptrdiff_t(x0));
        }
}

// ---- Enhancement modes: per pixel, any view -------------------------------------------------

struct Shading {
    float lu, lv;
    Vec3 half;           // Blinn-Phong half vector (specular mode)
    bool highlight;      // false when the light is straight down (no half vector)
    RelightParams params;
};

// rgb (in R,G,B order) of one pixel whose coefficients are c.
void shadePixel(const float* c, Kind kind, const Shading& s, float rgb[3]) {
    float a[6];
    normalPolynomial(c, kind, a);
    const Vec3 n = polynomialNormal(a);
    switch (s.params.mode) {
        case RelightMode::Normals:
            rgb[0] = (n.x + 1) * 0.5f;
            rgb[1] = (n.y + 1) * 0.5f;
            rgb[2] = (n.z + 1) * 0.5f;
            return;
        case RelightMode::DiffuseGain: {
            float g[6];
            if (kind == Kind::Lrgb) {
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
            if (kind == Kind::Lrgb) {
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

template <class T>
void enhancedRows(const CoeffView& v, const Shading& s, const RgbBuffer<T>& out, const int slot[3], int y0,
                  int y1) {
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

void checkParams(const RelightParams& p) {
    auto finite = [](float v, const char* field) {
        if (!std::isfinite(v)) throw Error(std::string(field) + " must be finite", {}, field);
    };
    finite(p.gain, "gain");
    finite(p.kd, "kd");
    finite(p.ks, "ks");
    finite(p.exponent, "exponent");
    if (p.exponent < 0) throw Error("exponent must be >= 0", {}, "exponent");
    switch (p.mode) {
        case RelightMode::Default:
        case RelightMode::DiffuseGain:
        case RelightMode::Specular:
        case RelightMode::Normals: return;
    }
    throw Error("unknown relight mode " + std::to_string(int(p.mode)), {}, "mode");
}

template <class T>
void relightAny(const CoeffView& v, Vec3 light, const RelightParams& params, const RgbBuffer<T>& out,
                const Exec& exec) {
    checkView(v);
    checkOutput(out, v.width);
    checkParams(params);
    Shading s{};
    lightToUV(light, s.lu, s.lv);
    s.params = params;
    const Vec3 l = normalized(light);
    const double hx = l.x, hy = l.y, hz = double(l.z) + 1.0, hn = std::sqrt(hx * hx + hy * hy + hz * hz);
    s.highlight = hn > 0;
    if (s.highlight) s.half = {float(hx / hn), float(hy / hn), float(hz / hn)};

    const int rgbSlots[3] = {0, 1, 2}, bgrSlots[3] = {2, 1, 0};
    const int* slot = out.bgr ? bgrSlots : rgbSlots;
    const Monomials m = Monomials::of(s.lu, s.lv);
    parallelFor(v.height, rowGrain(v.width), exec, [&](std::int64_t y0, std::int64_t y1) {
        if (params.mode == RelightMode::Default)
            defaultRows(v, m, out, slot, int(y0), int(y1));
        else
            enhancedRows(v, s, out, slot, int(y0), int(y1));
    });
}

}  // namespace
}  // namespace detail

void relight(const CoeffView& coeffs, Vec3 light, const RelightParams& params, RgbBuffer<float> out,
             const Exec& exec) {
    detail::relightAny(coeffs, light, params, out, exec);
}

void relight(const CoeffView& coeffs, Vec3 light, const RelightParams& params, RgbBuffer<std::uint8_t> out,
             const Exec& exec) {
    detail::relightAny(coeffs, light, params, out, exec);
}

std::vector<std::uint8_t> relight8(const Ptm& ptm, Vec3 light, const RelightParams& params, const Exec& exec) {
    std::vector<std::uint8_t> out(ptm.pixelCount() * 3);
    relight(CoeffView::of(ptm), light, params, RgbBuffer<std::uint8_t>{out.data(), std::ptrdiff_t(ptm.width()) * 3},
            exec);
    return out;
}

std::vector<float> relightFloat(const Ptm& ptm, Vec3 light, const RelightParams& params, const Exec& exec) {
    std::vector<float> out(ptm.pixelCount() * 3);
    relight(CoeffView::of(ptm), light, params, RgbBuffer<float>{out.data(), std::ptrdiff_t(ptm.width()) * 3}, exec);
    return out;
}

}  // namespace ptm
