// SPDX-License-Identifier: Apache-2.0
// Light directions from a chrome sphere: circle from a mask, highlight detection, mirror
// reflection (orthographic or perspective), and the diagnostic picture.
#include <algorithm>
#include <cmath>
#include <string>

#include "fit/fit_detail.hpp"
#include "ptm/error.hpp"
#include "ptm/lights.hpp"
#include "lights/sphere_draw.hpp"

namespace ptm {

std::vector<float> detail::regionLuminance(const ImageView& v, const Rect& r) {
    const SampleConverter conv(v.type, false);
    std::vector<float> out(std::size_t(r.width) * r.height), buf(std::size_t(r.width) * 3);
    float* dst[3] = {buf.data(), buf.data() + r.width, buf.data() + 2 * r.width};
    for (int y = 0; y < r.height; ++y) {
        conv.load(v, r.y + y, r.x, r.width, dst, true);
        for (int x = 0; x < r.width; ++x) {
            float s = 0;
            for (int c = 0; c < v.channels; ++c) s += dst[c][x];
            out[std::size_t(y) * r.width + x] = s / float(v.channels);
        }
    }
    return out;
}

namespace {

// Luminance of a whole image.
std::vector<float> luminance(const ImageView& v) { return detail::regionLuminance(v, {0, 0, v.width, v.height}); }

void checkPhoto(const ImageView& v, const std::string& what) {
    if (v.width < 1 || v.height < 1) throw Error(what + ": empty image");
    detail::checkView(v, v.width, v.height, what);
}

}  // namespace

Circle circleFromMask(const ImageView& mask) {
    checkPhoto(mask, "sphere mask");
    const auto lum = luminance(mask);
    const float peak = *std::max_element(lum.begin(), lum.end());
    if (!(peak > 0)) throw Error("the sphere mask is black everywhere", {}, "mask");
    double sx = 0, sy = 0, area = 0;
    for (int y = 0; y < mask.height; ++y)
        for (int x = 0; x < mask.width; ++x)
            if (lum[std::size_t(y) * mask.width + x] >= peak * 0.5f) sx += x + 0.5, sy += y + 0.5, area += 1;
    Circle c{sx / area, sy / area, std::sqrt(area / M_PI)};
    if (c.r < 3) throw Error("the sphere mask is too small (radius " + std::to_string(c.r) + " pixels)", {}, "mask");
    // Round? Count the circle's pixels that are inside the mask.
    double inside = 0, total = 0;
    for (int y = std::max(0, int(c.y - c.r)); y < std::min(mask.height, int(c.y + c.r) + 1); ++y)
        for (int x = std::max(0, int(c.x - c.r)); x < std::min(mask.width, int(c.x + c.r) + 1); ++x)
            if (std::hypot(x + 0.5 - c.x, y + 0.5 - c.y) < c.r) {
                total += 1;
                inside += lum[std::size_t(y) * mask.width + x] >= peak * 0.5f;
            }
    if (inside < 0.9 * total)
        throw Error("the sphere mask is not a disc (only " + std::to_string(int(100 * inside / total)) +
                        "% of its circle is inside it)",
                    {}, "mask");
    return c;
}

Vec3 reflectedLight(const Circle& s, double hx, double hy, const SphereOptions& o, int imageWidth, int imageHeight) {
    if (!(s.r > 0)) throw Error("sphere radius must be positive", {}, "circle");
    if (o.focalLength <= 0) {
        // Orthographic: normal from the position on the disc, viewer V = +z, L = 2(N·V)N − V.
        const double nx = (hx - s.x) / s.r, ny = -(hy - s.y) / s.r;
        const double nz = std::sqrt(std::max(0.0, 1.0 - nx * nx - ny * ny));
        return normalized({float(2 * nz * nx), float(2 * nz * ny), float(2 * nz * nz - 1)});
    }
    // Perspective: camera at the origin looking down −z, principal point at the image centre.
    const double f = o.focalLength, px = imageWidth / 2.0, py = imageHeight / 2.0;
    auto ray = [&](double u, double v) {
        const double x = u - px, y = -(v - py), z = -f, n = std::sqrt(x * x + y * y + z * z);
        return std::array<double, 3>{x / n, y / n, z / n};
    };
    auto dot = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    };
    const auto c = ray(s.x, s.y);
    // Angular radius: mean angle from the centre ray to the rays through the outline.
    double alpha = 0;
    for (auto [dx, dy] : {std::pair{1.0, 0.0}, {-1.0, 0.0}, {0.0, 1.0}, {0.0, -1.0}})
        alpha += std::acos(std::clamp(dot(c, ray(s.x + dx * s.r, s.y + dy * s.r)), -1.0, 1.0)) / 4;
    const double rho = std::sin(alpha);  // sphere of radius sin(α) centred at distance 1 along c
    const auto d = ray(hx, hy);
    const double b = dot(d, c), disc = std::max(0.0, b * b - (1 - rho * rho));
    const double t = b - std::sqrt(disc);
    std::array<double, 3> n;
    for (int k = 0; k < 3; ++k) n[std::size_t(k)] = (t * d[std::size_t(k)] - c[std::size_t(k)]) / rho;
    const double nn = std::sqrt(dot(n, n));
    for (auto& v : n) v /= nn;
    const std::array<double, 3> view{-d[0], -d[1], -d[2]};
    const double nv = dot(n, view);
    return normalized({float(2 * nv * n[0] - view[0]), float(2 * nv * n[1] - view[1]), float(2 * nv * n[2] - view[2])});
}

Highlight findHighlight(const ImageView& photo, const Circle& s, const SphereOptions& o) {
    checkPhoto(photo, "sphere photo");
    Highlight h;
    if (s.x - s.r < -1 || s.y - s.r < -1 || s.x + s.r > photo.width + 1 || s.y + s.r > photo.height + 1 || s.r < 3) {
        h.reason = "the sphere's circle does not fit in the photo";
        return h;
    }
    const auto lum = luminance(photo);
    const double inner = s.r * 0.97;  // the rim reflects grazing light and the background
    const int x0 = std::max(0, int(s.x - inner)), x1 = std::min(photo.width, int(s.x + inner) + 1);
    const int y0 = std::max(0, int(s.y - inner)), y1 = std::min(photo.height, int(s.y + inner) + 1);
    const int bw = x1 - x0, bh = y1 - y0;
    std::vector<std::uint8_t> in(std::size_t(bw) * bh, 0);
    std::vector<float> values;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            if (std::hypot(x + 0.5 - s.x, y + 0.5 - s.y) < inner) {
                in[std::size_t(y - y0) * bw + (x - x0)] = 1;
                values.push_back(lum[std::size_t(y) * photo.width + x]);
            }
    if (values.empty()) {
        h.reason = "the sphere covers no pixels";
        return h;
    }
    const auto mid = values.begin() + std::ptrdiff_t(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    const double median = *mid, peak = *std::max_element(values.begin(), values.end());
    h.peak = peak;
    h.threshold = median + 0.75 * (peak - median);
    if (peak - median < o.minContrast) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "no highlight: the brightest pixel is only %.3f above the sphere's median (< %.3f)",
                      peak - median, o.minContrast);
        h.reason = buf;
        return h;
    }
    // 4-connected blobs above the threshold; keep the one with the largest summed excess.
    std::vector<int> label(std::size_t(bw) * bh, -1), stack;
    double bestScore = -1;
    for (int start = 0; start < bw * bh; ++start) {
        auto above = [&](int q) {
            return in[std::size_t(q)] && lum[std::size_t(y0 + q / bw) * photo.width + x0 + q % bw] >= h.threshold;
        };
        if (label[std::size_t(start)] >= 0 || !above(start)) continue;
        double score = 0, cx = 0, cy = 0;
        int area = 0;
        stack.assign(1, start);
        label[std::size_t(start)] = start;
        while (!stack.empty()) {
            const int q = stack.back();
            stack.pop_back();
            const int qx = q % bw, qy = q / bw;
            const double w = lum[std::size_t(y0 + qy) * photo.width + x0 + qx] - h.threshold + 1e-6;
            score += w, cx += w * (x0 + qx + 0.5), cy += w * (y0 + qy + 0.5), ++area;
            const int nb[4] = {qx > 0 ? q - 1 : -1, qx + 1 < bw ? q + 1 : -1, qy > 0 ? q - bw : -1,
                               qy + 1 < bh ? q + bw : -1};
            for (int m : nb)
                if (m >= 0 && label[std::size_t(m)] < 0 && above(m)) label[std::size_t(m)] = start, stack.push_back(m);
        }
        if (score > bestScore) bestScore = score, h.x = cx / score, h.y = cy / score, h.area = area;
    }
    if (h.area > o.maxBlobFraction * M_PI * s.r * s.r) {
        h.reason = "the brightest blob covers " + std::to_string(h.area) +
                   " pixels, too large for the reflection of a point light";
        return h;
    }
    h.light = reflectedLight(s, h.x, h.y, o, photo.width, photo.height);
    if (!(h.light.z > 0)) {
        h.reason = "the highlight is so close to the rim that the light would be below the horizon";
        return h;
    }
    h.found = true;
    return h;
}

namespace {

// 3×5 digit glyphs, one row per 3-bit group (top row first).
constexpr std::uint16_t kDigits[10] = {075557, 026227, 071747, 071717, 055711, 074717, 074757, 071111, 075757, 075717};

void putPixel(Image8& im, int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
    auto* p = im.pixels.data() + (std::size_t(y) * im.width + x) * 3;
    p[0] = r, p[1] = g, p[2] = b;
}

void drawNumber(Image8& im, int x, int y, int value, int scale) {
    const std::string s = std::to_string(value);
    for (std::size_t d = 0; d < s.size(); ++d) {
        const std::uint16_t glyph = kDigits[s[d] - '0'];
        for (int row = 0; row < 5; ++row)
            for (int col = 0; col < 3; ++col)
                if (glyph >> ((4 - row) * 3 + (2 - col)) & 1)
                    for (int dy = 0; dy < scale; ++dy)
                        for (int dx = 0; dx < scale; ++dx)
                            putPixel(im, x + int(d) * 4 * scale + col * scale + dx, y + row * scale + dy, 255, 230, 0);
    }
}

}  // namespace

Image8 sphereDiagnostic(std::span<const ImageView> photos, const Circle& s, std::span<const Highlight> highlights) {
    if (photos.empty()) throw Error("no photos for the diagnostic picture");
    Image8 im;
    im.width = photos[0].width, im.height = photos[0].height;
    im.pixels.assign(std::size_t(im.width) * im.height * 3, 0);
    std::vector<float> rgb(std::size_t(im.width) * 3);
    for (std::size_t i = 0; i < photos.size(); ++i) {
        checkPhoto(photos[i], "photo " + std::to_string(i));
        detail::checkView(photos[i], im.width, im.height, "photo " + std::to_string(i));
        const detail::SampleConverter conv(photos[i].type, false);
        for (int y = 0; y < im.height; ++y) {
            float* dst[3] = {rgb.data(), rgb.data() + im.width, rgb.data() + 2 * im.width};
            conv.load(photos[i], y, 0, im.width, dst, true);
            for (int x = 0; x < im.width; ++x)
                for (int c = 0; c < 3; ++c) {
                    const float v = dst[photos[i].channels == 1 ? 0 : c][x];
                    auto& o = im.pixels[(std::size_t(y) * im.width + x) * 3 + std::size_t(c)];
                    o = std::max(o, std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 0.6f * 255)));  // dimmed
                }
        }
    }
    detail::drawSphere(im, s, highlights);
    return im;
}

namespace detail {

void drawSphere(Image8& im, const Circle& s, std::span<const Highlight> highlights) {
    const int steps = std::max(64, int(8 * s.r));
    for (int k = 0; k < steps; ++k) {
        const double a = 2 * M_PI * k / steps;
        putPixel(im, int(std::floor(s.x + s.r * std::cos(a))), int(std::floor(s.y + s.r * std::sin(a))), 0, 255, 0);
    }
    const int scale = std::max(1, int(s.r / 60));
    for (std::size_t i = 0; i < highlights.size(); ++i) {
        const auto& h = highlights[i];
        if (!h.found) continue;
        const int cx = int(std::floor(h.x)), cy = int(std::floor(h.y)), arm = 3 + 2 * scale;
        for (int d = -arm; d <= arm; ++d) putPixel(im, cx + d, cy, 255, 0, 0), putPixel(im, cx, cy + d, 255, 0, 0);
        drawNumber(im, cx + arm + 1, cy - arm - 1, int(i), scale);
    }
}

}  // namespace detail

}  // namespace ptm
