// SPDX-License-Identifier: Apache-2.0
// Relighting a web RTI as OpenLIME's RTI shader does (its light weights, colour conversions),
// and the exact maps between web RTIs and our Ptm / Rti.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/web_rti.hpp"

namespace ptm {
namespace {

// OpenLIME's constants, kept as it writes them (its pi is 3.1415).
constexpr double kViewerPi = 3.1415;
constexpr double kHshMinElevation = 0.15;

// Weights shared by the three channels: entry 3 * i + c = b[i].
std::vector<float> repeated(const double* b, int count, int nplanes) {
    std::vector<float> w(std::size_t(nplanes + 1) * 3, 0.0f);
    for (int i = 0; i < count && i <= nplanes; ++i)
        for (int c = 0; c < 3; ++c) w[std::size_t(3 * i + c)] = float(b[i]);
    return w;
}

std::vector<float> rbfWeights(const WebRti& web, const double l[3]) {
    const int dims = web.dimensions();
    std::vector<double> dist(static_cast<std::size_t>(dims));
    for (int i = 0; i < dims; ++i) {
        const double dx = web.lights[std::size_t(3 * i)] - l[0], dy = web.lights[std::size_t(3 * i + 1)] - l[1],
                     dz = web.lights[std::size_t(3 * i + 2)] - l[2];
        dist[std::size_t(i)] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    // The adaptive radius: a softly weighted mean of the distances (beta 2), epsilon = alpha / mean, alpha 8.
    double num = 0, den = 0;
    for (double d : dist) {
        const double e = std::exp(-2.0 * d);
        num += d * e;
        den += e;
    }
    const double eps = 8.0 / (num / den);
    std::vector<double> w(static_cast<std::size_t>(dims));
    double sum = 0;
    for (int i = 0; i < dims; ++i)
        sum += w[std::size_t(i)] = std::exp(-eps * dist[std::size_t(i)] * dist[std::size_t(i)]);
    std::vector<float> out(std::size_t(web.nplanes + 1) * 3, 0.0f);
    for (int p = 0; p <= web.nplanes; ++p)
        for (int k = 0; k < 3; ++k) {
            double acc = 0;
            for (int i = 0; i < dims; ++i)
                acc +=
                    w[std::size_t(i)] / sum * web.basis[(std::size_t(p) * dims + std::size_t(i)) * 3 + std::size_t(k)];
            out[std::size_t(3 * p + k)] = float(acc);
        }
    return out;
}

std::vector<float> bilinearWeights(const WebRti& web, const double l[3]) {
    const int res = web.resolution;
    const double s = std::abs(l[0]) + std::abs(l[1]) + std::abs(l[2]);
    // The octahedral map, turned by 45 degrees, onto a res x res grid.
    double x = ((l[0] + l[1]) / s + 1.0) / 2.0 * (res - 1.0);
    double y = ((l[1] - l[0]) / s + 1.0) / 2.0 * (res - 1.0);
    const int sx = std::min(res - 2, std::max(0, int(std::floor(x))));
    const int sy = std::min(res - 2, std::max(0, int(std::floor(y))));
    const double dx = x - sx, dy = y - sy;
    const double s00 = (1 - dx) * (1 - dy), s10 = dx * (1 - dy), s01 = (1 - dx) * dy, s11 = dx * dy;
    const std::size_t dims = std::size_t(res) * res;
    auto at = [&](int p, int gx, int gy, int k) {
        return double(web.basis[(std::size_t(p) * dims + std::size_t(gx + gy * res)) * 3 + std::size_t(k)]);
    };
    std::vector<float> out(std::size_t(web.nplanes + 1) * 3, 0.0f);
    for (int p = 0; p <= web.nplanes; ++p)
        for (int k = 0; k < 3; ++k)
            out[std::size_t(3 * p + k)] = float(s00 * at(p, sx, sy, k) + s10 * at(p, sx + 1, sy, k) +
                                                s01 * at(p, sx, sy + 1, k) + s11 * at(p, sx + 1, sy + 1, k));
    return out;
}

// Weights for a light as OpenLIME's lightWeights receives it (x, y, z, no disc clamp).
std::vector<float> weightsFor(const WebRti& web, const double l[3]) {
    switch (web.type) {
        case WebType::Ptm: {
            const double b[6] = {1.0, l[0], l[1], l[0] * l[0], l[0] * l[1], l[1] * l[1]};
            return repeated(b, 6, web.nplanes);
        }
        case WebType::Hsh: {
            const double pi = kViewerPi;
            double phi = std::atan2(l[1], l[0]);
            if (phi < 0) phi = 2 * pi + phi;
            const double theta = std::min(std::acos(std::clamp(l[2], -1.0, 1.0)), pi / 2 - kHshMinElevation);
            const double cp = std::cos(phi), ct = std::cos(theta), ct2 = ct * ct, st = std::sqrt(ct - ct2);
            const double b[9] = {1.0 / std::sqrt(2 * pi),
                                 std::sqrt(6 / pi) * (cp * st),
                                 std::sqrt(3 / (2 * pi)) * (-1 + 2 * ct),
                                 std::sqrt(6 / pi) * (st * std::sin(phi)),
                                 std::sqrt(30 / pi) * (std::cos(2 * phi) * (-ct + ct2)),
                                 std::sqrt(30 / pi) * (cp * (-1 + 2 * ct) * st),
                                 std::sqrt(5 / (2 * pi)) * (1 - 6 * ct + 6 * ct2),
                                 std::sqrt(30 / pi) * ((-1 + 2 * ct) * st * std::sin(phi)),
                                 std::sqrt(30 / pi) * ((-ct + ct2) * std::sin(2 * phi))};
            return repeated(b, 9, web.nplanes);
        }
        case WebType::Sh: {
            const double pi = kViewerPi, A = 0.5 * std::sqrt(3.0 / pi), B = 0.5 * std::sqrt(15 / pi);
            const double b[9] = {0.5 / std::sqrt(pi),
                                 A * l[0],
                                 A * l[2],
                                 A * l[1],
                                 B * l[0] * l[1],
                                 B * l[0] * l[2],
                                 0.5 * std::sqrt(5 / pi) * (3 * l[2] * l[2] - 1),
                                 B * l[1] * l[2],
                                 0.5 * B * (l[1] * l[1] - l[0] * l[0])};
            return repeated(b, 9, web.nplanes);
        }
        case WebType::Rbf:
            return rbfWeights(web, l);
        case WebType::Bilinear:
            return bilinearWeights(web, l);
    }
    return {};
}

// One pixel under weights W, as the colourspace's render() of OpenLIME's shader.
inline void renderPixel(const WebRti& web, const float* W, std::size_t k, std::size_t n, float rgb[3]) {
    const float* v = web.planes.data() + k;  // plane p at v[p * n]
    const int np = web.nplanes;
    switch (web.colourspace) {
        case WebColourspace::Rgb: {
            float acc[3] = {0, 0, 0};
            // The rgb shader weights plane p = 3j + c by channel c of base[j], which is W[p].
            for (int p = 0; p < np; ++p) acc[p % 3] += W[p] * v[std::size_t(p) * n];
            std::copy_n(acc, 3, rgb);
            return;
        }
        case WebColourspace::Lrgb: {
            float l = 0;
            for (int i = 0; i + 3 < np; ++i) l += W[3 * i] * v[std::size_t(3 + i) * n];
            for (int c = 0; c < 3; ++c) rgb[c] = l * v[std::size_t(c) * n];
            return;
        }
        case WebColourspace::Mrgb: {
            float acc[3] = {W[0], W[1], W[2]};
            for (int p = 0; p < np; ++p) {
                const float x = v[std::size_t(p) * n];
                for (int c = 0; c < 3; ++c) acc[c] += W[3 * (p + 1) + c] * x;
            }
            std::copy_n(acc, 3, rgb);
            return;
        }
        case WebColourspace::Mycc: {
            float ycc[3] = {W[0], W[1], W[2]};
            for (int p = 0; p < np; ++p) {
                const float x = v[std::size_t(p) * n];
                const int j = p / 3, c = p % 3;
                // The first yccplanes[0] JPEGs carry the three channels, the rest luminance only.
                if (j < web.yccPlanes[0])
                    ycc[c] += W[3 * (p + 1) + c] * x;
                else
                    ycc[0] += W[3 * (p + 1)] * x;
            }
            rgb[1] = ycc[0] + ycc[2] / 2;
            rgb[2] = ycc[0] - ycc[2] / 2 - ycc[1] / 2;
            rgb[0] = rgb[2] + ycc[1];
            return;
        }
    }
}

void checkLight(Vec3 light) {
    if (!std::isfinite(light.x) || !std::isfinite(light.y) || !std::isfinite(light.z) ||
        light.x * light.x + light.y * light.y + light.z * light.z == 0)
        throw Error("light must be a finite non-zero direction", {}, "light");
}

// OpenLIME's setLight: the (x, y) of the direction, clamped to the unit disc, z from them.
void viewerLight(Vec3 light, double l[3]) {
    checkLight(light);
    const Vec3 u = normalized(light);
    double x = u.x, y = u.y;
    const double r = std::sqrt(x * x + y * y);
    if (r > 1) x /= r, y /= r;
    l[0] = x;
    l[1] = y;
    l[2] = std::sqrt(std::max(0.0, 1 - x * x - y * y));
}

constexpr std::int64_t kRowGrain = 16;

}  // namespace

std::vector<float> webLightWeights(const WebRti& web, Vec3 light) {
    double l[3];
    viewerLight(light, l);
    return weightsFor(web, l);
}

void relightWebRows(const WebRti& web, Vec3 light, int y0, int y1, float* out) {
    if (y0 < 0 || y1 > web.height || y0 > y1) throw Error("rows outside the image", {}, "rows");
    double l[3];
    viewerLight(light, l);
    const std::vector<float> W = weightsFor(web, l);
    const std::size_t n = web.pixelCount();
    for (std::size_t k = std::size_t(y0) * web.width, e = std::size_t(y1) * web.width; k < e; ++k, out += 3)
        renderPixel(web, W.data(), k, n, out);
}

Image8 relightWeb8(const WebRti& web, Vec3 light, const Exec& exec) {
    double l[3];
    viewerLight(light, l);
    const std::vector<float> W = weightsFor(web, l);
    Image8 img(web.width, web.height);
    const std::size_t n = web.pixelCount();
    detail::parallelFor(web.height, kRowGrain, exec, [&](std::int64_t y0, std::int64_t y1) {
        for (std::size_t k = std::size_t(y0) * web.width, e = std::size_t(y1) * web.width; k < e; ++k) {
            float rgb[3] = {0, 0, 0};
            renderPixel(web, W.data(), k, n, rgb);
            for (int c = 0; c < 3; ++c)
                img.pixels[k * 3 + std::size_t(c)] = std::uint8_t(std::clamp(rgb[c], 0.0f, 1.0f) * 255.0f + 0.5f);
        }
    });
    return img;
}

std::vector<float> computeNormals(const WebRti& web, const Exec& exec) {
    // OpenLIME's three lights and its matrix from their intensities to a normal.
    const double L[3][3] = {{0.612, 0.354, 0.707}, {-0.612, 0.354, 0.707}, {0, -0.707, 0.707}};
    std::vector<float> W[3];
    for (int i = 0; i < 3; ++i) W[i] = weightsFor(web, L[i]);
    std::vector<float> out(web.pixelCount() * 3);
    const std::size_t n = web.pixelCount();
    detail::parallelFor(web.height, kRowGrain, exec, [&](std::int64_t y0, std::int64_t y1) {
        for (std::size_t k = std::size_t(y0) * web.width, e = std::size_t(y1) * web.width; k < e; ++k) {
            double m[3];
            for (int i = 0; i < 3; ++i) {
                float rgb[3] = {0, 0, 0};
                renderPixel(web, W[i].data(), k, n, rgb);
                m[i] = double(rgb[0]) + rgb[1] + rgb[2];
            }
            double v[3] = {0.8165 * m[0] - 0.8165 * m[1] - 1.6222e-08 * m[2],
                           0.4714 * m[0] + 0.4714 * m[1] - 0.94281 * m[2], 0.4714 * (m[0] + m[1] + m[2])};
            const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            if (!(len > 0) || !std::isfinite(len))
                v[0] = v[1] = 0, v[2] = 1;
            else
                for (double& x : v) x /= len;
            for (int c = 0; c < 3; ++c) out[k * 3 + std::size_t(c)] = float(v[c]);
        }
    });
    return out;
}

namespace {
// Web PTM coefficient i (weights 1, x, y, x², xy, y²) is our a[kOurTerm[i]]
// (a0 lu² + a1 lv² + a2 lu lv + a3 lu + a4 lv + a5).
constexpr int kOurTerm[6] = {5, 3, 4, 0, 2, 1};
}  // namespace

bool webIsPtm(const WebRti& w) {
    return w.type == WebType::Ptm && ((w.colourspace == WebColourspace::Lrgb && w.nplanes == 9) ||
                                      (w.colourspace == WebColourspace::Rgb && w.nplanes == 18));
}

Ptm webToPtm(const WebRti& w) {
    if (!webIsPtm(w)) throw Error("this web RTI is not a PTM (type ptm, rgb or lrgb)", {}, "type");
    const bool lrgb = w.colourspace == WebColourspace::Lrgb;
    Ptm ptm(w.width, w.height, lrgb ? PtmFormat::Lrgb : PtmFormat::Rgb);
    const std::size_t n = w.pixelCount();
    for (int i = 0; i < 6; ++i) {
        if (lrgb)
            std::copy_n(w.plane(3 + i), n, ptm.plane(kOurTerm[i]));
        else
            for (int c = 0; c < 3; ++c) std::copy_n(w.plane(3 * i + c), n, ptm.plane(c * 6 + kOurTerm[i]));
    }
    if (lrgb)
        for (int c = 0; c < 3; ++c) std::copy_n(w.plane(c), n, ptm.plane(6 + c));
    return ptm;
}

bool webIsRti(const WebRti& w) {
    return w.type == WebType::Hsh && w.colourspace == WebColourspace::Rgb &&
           (w.nplanes == 3 || w.nplanes == 12 || w.nplanes == 27);
}

Rti webToRti(const WebRti& w) {
    if (!webIsRti(w)) throw Error("this web RTI is not an HSH RTI (type hsh, rgb, 1/4/9 terms)", {}, "type");
    Rti rti;
    rti.width = w.width;
    rti.height = w.height;
    rti.bands = 3;
    rti.terms = w.nplanes / 3;
    const std::size_t n = w.pixelCount();
    rti.coeffs.resize(n * std::size_t(w.nplanes));
    for (int b = 0; b < 3; ++b)
        for (int t = 0; t < rti.terms; ++t)
            std::copy_n(w.plane(3 * t + b), n, rti.coeffs.data() + std::size_t(b * rti.terms + t) * n);
    return rti;
}

namespace {
WebRti emptyWeb(int width, int height, WebType type, WebColourspace cs, int nplanes) {
    WebRti w;
    w.width = width;
    w.height = height;
    w.type = type;
    w.colourspace = cs;
    w.nplanes = nplanes;
    w.scale.assign(std::size_t(nplanes), 1.0f);
    w.bias.assign(std::size_t(nplanes), 0.0f);
    w.planes.resize(std::size_t(nplanes) * w.pixelCount());
    return w;
}
}  // namespace

int webPlaneSource(PtmFormat kind, int p) {
    if (kind == PtmFormat::Lrgb) return p < 3 ? 6 + p : kOurTerm[p - 3];
    return (p % 3) * 6 + kOurTerm[p / 3];
}

WebRti webFromPtm(const Ptm& ptm) {
    const bool lrgb = ptm.kind() == PtmFormat::Lrgb;
    WebRti w = emptyWeb(ptm.width(), ptm.height(), WebType::Ptm, lrgb ? WebColourspace::Lrgb : WebColourspace::Rgb,
                        lrgb ? 9 : 18);
    for (int p = 0; p < w.nplanes; ++p)
        std::copy_n(ptm.plane(webPlaneSource(ptm.kind(), p)), w.pixelCount(), w.plane(p));
    return w;
}

WebRti webFromRti(const Rti& rti) {
    if ((rti.bands != 1 && rti.bands != 3) || (rti.terms != 1 && rti.terms != 4 && rti.terms != 9))
        throw Error("only 1- or 3-band RTIs of 1, 4 or 9 terms publish", {}, "bands");
    WebRti w = emptyWeb(rti.width, rti.height, WebType::Hsh, WebColourspace::Rgb, 3 * rti.terms);
    const std::size_t n = w.pixelCount();
    for (int c = 0; c < 3; ++c)
        for (int t = 0; t < rti.terms; ++t) std::copy_n(rti.plane(rti.bands == 3 ? c : 0, t), n, w.plane(3 * t + c));
    return w;
}

}  // namespace ptm
