// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <cmath>
#include <numbers>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/relight.hpp"
#include "ptm/render.hpp"

namespace ptm {
namespace {

constexpr float kTerminatorFade = 0.2f;  // N.L below which PTM shading fades to black

float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

std::uint8_t toByte(float v) { return std::uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

/// Bilinear, wrapping sample of all planes of `t` at texture position (u, v) in pixels (v down).
void sampleWrapped(const Ptm& t, float u, float v, float* out) {
    const int w = t.width(), h = t.height();
    u -= 0.5f;
    v -= 0.5f;
    const float fu = std::floor(u), fv = std::floor(v);
    const float du = u - fu, dv = v - fv;
    auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
    const int x0 = wrap(int(fu), w), x1 = wrap(int(fu) + 1, w);
    const int y0 = wrap(int(fv), h), y1 = wrap(int(fv) + 1, h);
    for (int p = 0; p < t.planes(); ++p) {
        const float a = t.at(p, x0, y0), b = t.at(p, x1, y0), c = t.at(p, x0, y1), d = t.at(p, x1, y1);
        out[p] = (a * (1 - du) + b * du) * (1 - dv) + (c * (1 - du) + d * du) * dv;
    }
}

/// Relights one texel's coefficients with a light given in its tangent frame.
void shadeTexel(const float* c, PtmFormat kind, Vec3 local, float rgb[3]) {
    const LightUV lulv = lightToUV(local);
    const float lu = lulv.lu, lv = lulv.lv;
    if (kind == PtmFormat::Lrgb) {
        const float L = evalPolynomial(c, lu, lv);
        for (int ch = 0; ch < 3; ++ch) rgb[ch] = c[6 + ch] * L;
    } else {
        for (int ch = 0; ch < 3; ++ch) rgb[ch] = evalPolynomial(c + 6 * ch, lu, lv);
    }
}

struct SphereFragment {
    Vec3 n, tangent, bitangent;
    float u, v;  // texture position in pixels
};

/// Geometry of the sphere at output pixel (px, py); false outside the disc.
bool fragmentAt(int px, int py, const Ptm& t, const SphereRender& o, SphereFragment& f) {
    const float x = (2.0f * (px + 0.5f) / o.size) - 1.0f;
    const float y = 1.0f - (2.0f * (py + 0.5f) / o.size);
    const float r2 = x * x + y * y;
    if (r2 >= 1.0f) return false;
    const float z = std::sqrt(1.0f - r2);
    const float phi = std::atan2(x, z), theta = std::asin(std::clamp(y, -1.0f, 1.0f));
    f.n = {x, y, z};
    f.tangent = {std::cos(phi), 0.0f, -std::sin(phi)};
    f.bitangent = {-std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
    const float pi = std::numbers::pi_v<float>;
    f.u = (phi / (2 * pi) + 0.5f) * o.repeatU * float(t.width());
    f.v = (0.5f - theta / pi) * o.repeatV * float(t.height());
    return true;
}

template <class Shade>
Image8 renderSphere(const Ptm& t, const SphereRender& o, const Exec& exec, Shade shade) {
    if (t.empty()) throw Error("cannot render an empty PTM", {}, "texture");
    if (o.size < 1 || o.size > 16384) throw Error("sphere size must be 1..16384", {}, "size");
    Image8 img(o.size, o.size);
    detail::parallelFor(o.size, 16, exec, [&](std::int64_t y0, std::int64_t y1) {
        std::vector<float> coeffs(std::size_t(t.planes()));
        for (int py = int(y0); py < int(y1); ++py)
            for (int px = 0; px < o.size; ++px) {
                std::uint8_t* out = &img.pixels[(std::size_t(py) * o.size + px) * 3];
                SphereFragment f;
                float rgb[3] = {o.background.x, o.background.y, o.background.z};
                if (fragmentAt(px, py, t, o, f)) {
                    sampleWrapped(t, f.u, f.v, coeffs.data());
                    shade(f, coeffs.data(), rgb);
                }
                for (int c = 0; c < 3; ++c) out[c] = toByte(rgb[c]);
            }
    });
    return img;
}

}  // namespace

Image8 renderSpherePtm(const Ptm& texture, Vec3 worldLight, const SphereRender& opts, const Exec& exec) {
    const Vec3 l = normalized(worldLight);
    return renderSphere(texture, opts, exec, [&](const SphereFragment& f, const float* c, float rgb[3]) {
        const float facing = dot(l, f.n);
        if (facing <= 0.0f) {
            rgb[0] = rgb[1] = rgb[2] = 0.0f;
            return;
        }
        shadeTexel(c, texture.kind(), Vec3{dot(l, f.tangent), dot(l, f.bitangent), facing}, rgb);
        // The biquadratic is not zero at grazing light, so without a fade the terminator would be a
        // hard edge; the geometry fades it out over the last ~11 degrees before the horizon.
        const float t = std::min(facing / kTerminatorFade, 1.0f), fade = t * t * (3.0f - 2.0f * t);
        for (int ch = 0; ch < 3; ++ch) rgb[ch] *= fade;
    });
}

Image8 renderSphereConventional(const Ptm& texture, Vec3 bakedLight, Vec3 worldLight, const SphereRender& opts,
                                const Exec& exec) {
    const Vec3 l = normalized(worldLight), baked = normalized(bakedLight);
    if (baked.z <= 0.05f) throw Error("the baked light must be above the surface (z > 0.05)", {}, "bakedLight");
    return renderSphere(texture, opts, exec, [&](const SphereFragment& f, const float* c, float rgb[3]) {
        shadeTexel(c, texture.kind(), baked, rgb);  // the same lighting everywhere: baked in
        const float shading = std::max(0.0f, dot(l, f.n)) / baked.z;
        for (int ch = 0; ch < 3; ++ch) rgb[ch] *= shading;
    });
}

}  // namespace ptm
