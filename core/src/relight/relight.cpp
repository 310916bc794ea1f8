// SPDX-License-Identifier: Apache-2.0
// Relighting: the API, its checks and the choice of path (the default mode's row kernels are in
// rows_kernels.cpp, compiled per SIMD level; the enhancement modes in enhance.cpp).

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "relight/deinterleave.hpp"
#include "relight/relight_internal.hpp"

namespace ptm {

LightUV lightToUV(Vec3 light) {
    if (!std::isfinite(light.x) || !std::isfinite(light.y) || !std::isfinite(light.z) ||
        (light.x == 0 && light.y == 0 && light.z == 0))
        throw Error("light direction must be finite and non-zero", {}, "light");
    const Vec3 l = normalized(light);
    if (l.z >= 0) return {l.x, l.y};
    const double r = std::hypot(double(l.x), double(l.y));
    const double s = 1.0 - double(l.z);
    if (r == 0) return {float(s), 0.0f};  // straight down: no azimuth, take the limit along +x
    return {float(l.x / r * s), float(l.y / r * s)};
}

float evalPolynomial(const float a[6], float lu, float lv) {
    return detail::polyValue(detail::Monomials::of(lu, lv), a[0], a[1], a[2], a[3], a[4], a[5]);
}

namespace detail {

bool packedPixels(const CoeffView& v, PackedPixels& out) {
    const int planes = planeCount(v.kind);
    if (v.pixelStride != planes) return false;
    int origin = 0;
    for (int q = 1; q < planes; ++q)
        if (reinterpret_cast<std::uintptr_t>(v.base[q]) < reinterpret_cast<std::uintptr_t>(v.base[origin])) origin = q;
    const std::uintptr_t lo = reinterpret_cast<std::uintptr_t>(v.base[origin]);
    std::uint32_t seen = 0;
    for (int q = 0; q < planes; ++q) {
        const std::uintptr_t bytes = reinterpret_cast<std::uintptr_t>(v.base[q]) - lo;
        if (bytes % sizeof(float) != 0 || bytes / sizeof(float) >= std::uintptr_t(planes)) return false;
        out.channel[q] = int(bytes / sizeof(float));
        seen |= 1u << out.channel[q];
    }
    if (seen != (1u << planes) - 1) return false;  // a channel twice means another one is not a plane
    out.data = v.base[origin];
    return true;
}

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
    out[5] =
        k * (a[0] * nu * nu + a[1] * nv * nv + a[2] * nu * nv) + (a[3] - out[3]) * nu + (a[4] - out[4]) * nv + a[5];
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
        case RelightMode::Normals:
            return;
    }
    throw Error("unknown relight mode " + std::to_string(int(p.mode)), {}, "mode");
}

Shading makeShading(Vec3 light, const RelightParams& params) {
    checkParams(params);
    Shading s{};
    const LightUV uv = lightToUV(light);
    s.lu = uv.lu;
    s.lv = uv.lv;
    s.params = params;
    const Vec3 l = normalized(light);
    const double hx = l.x, hy = l.y, hz = double(l.z) + 1.0, hn = std::sqrt(hx * hx + hy * hy + hz * hz);
    s.highlight = hn > 0;
    if (s.highlight) s.half = {float(hx / hn), float(hy / hn), float(hz / hn)};
    return s;
}

namespace {

template <class T>
void relightAny(const CoeffView& v, Vec3 light, const RelightParams& params, const RgbBuffer<T>& out,
                const Exec& exec) {
    checkView(v);
    checkOutput(out, v.width);
    const Shading s = makeShading(light, params);

    const int rgbSlots[3] = {0, 1, 2}, bgrSlots[3] = {2, 1, 0};
    const int* slot = out.bgr ? bgrSlots : rgbSlots;
    const Monomials m = Monomials::of(s.lu, s.lv);
    if (params.mode != RelightMode::Default) {
        parallelFor(v.height, rowGrain(v.width), exec,
                    [&](std::int64_t y0, std::int64_t y1) { enhancedRows(v, s, out, slot, int(y0), int(y1)); });
        return;
    }
    const RelightKernels& kernels = relightKernels();
    auto rows = [&] {
        if constexpr (std::is_same_v<T, std::uint8_t>)
            return kernels.rows8;
        else
            return kernels.rowsFloat;
    }();
    const RowSchedule schedule = kernels.schedule(v);
    const int workRows = schedule.bands == 1 ? v.height : schedule.groups + v.height - schedule.bands * schedule.groups;
    parallelFor(workRows, std::max<std::int64_t>(1, rowGrain(v.width) / schedule.bands), exec,
                [&](std::int64_t w0, std::int64_t w1) { rows(v, m, out, slot, schedule, int(w0), int(w1)); });
}

}  // namespace
}  // namespace detail

void relight(const CoeffView& coeffs, Vec3 light, const RelightParams& params, RgbBuffer<float> out, const Exec& exec) {
    detail::relightAny(coeffs, light, params, out, exec);
}

void relight(const CoeffView& coeffs, Vec3 light, const RelightParams& params, RgbBuffer<std::uint8_t> out,
             const Exec& exec) {
    detail::relightAny(coeffs, light, params, out, exec);
}

Image8 relight8(const Ptm& ptm, Vec3 light, const RelightParams& params, const Exec& exec) {
    Image8 out(ptm.width(), ptm.height());
    relight(CoeffView::of(ptm), light, params, RgbBuffer<std::uint8_t>{out.pixels.data(), out.rowStride()}, exec);
    return out;
}

std::vector<float> relightFloat(const Ptm& ptm, Vec3 light, const RelightParams& params, const Exec& exec) {
    std::vector<float> out(ptm.pixelCount() * 3);
    relight(CoeffView::of(ptm), light, params, RgbBuffer<float>{out.data(), std::ptrdiff_t(ptm.width()) * 3}, exec);
    return out;
}

}  // namespace ptm