// SPDX-License-Identifier: Apache-2.0
// The demo's capture (ptm/render.hpp): a procedural relief and its photographs under distant lights.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/render.hpp"

namespace ptm {
namespace {

float hash01(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return float(x) / 4294967296.0f;
}

/// Smooth value noise with period `period` pixels (tileable), in [0,1].
float valueNoise(float x, float y, int period, std::uint32_t seed) {
    const float gx = x / float(period) * 8.0f, gy = y / float(period) * 8.0f;
    const int ix = int(std::floor(gx)), iy = int(std::floor(gy));
    const float fx = gx - float(ix), fy = gy - float(iy);
    auto corner = [&](int cx, int cy) {
        cx = ((cx % 8) + 8) % 8;
        cy = ((cy % 8) + 8) % 8;
        return hash01(seed * 9781u + std::uint32_t(cx) * 6271u + std::uint32_t(cy) * 7919u);
    };
    const float sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
    const float top = corner(ix, iy) * (1 - sx) + corner(ix + 1, iy) * sx;
    const float bottom = corner(ix, iy + 1) * (1 - sx) + corner(ix + 1, iy + 1) * sx;
    return top * (1 - sy) + bottom * sy;
}

struct Pebble {
    float x, y, rx, ry, angle, height;
    float colour[3];
};

}  // namespace

Relief pebbleRelief(int width, int height, std::uint32_t seed) {
    if (width < 1 || height < 1) throw Error("pebbleRelief: the size must be at least 1 x 1", {}, "size");
    Relief r;
    r.width = width;
    r.height = height;
    r.heights.assign(std::size_t(width) * height, 0.0f);
    r.albedo.assign(std::size_t(width) * height * 3, 0.0f);

    // Pebbles on a jittered grid; wrap-around distances make the material itself periodic.
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    const int cell = 22;
    std::vector<Pebble> pebbles;
    for (int gy = 0; gy * cell < height; ++gy)
        for (int gx = 0; gx * cell < width; ++gx) {
            Pebble p;
            p.x = (float(gx) + 0.2f + 0.6f * uni(rng)) * cell;
            p.y = (float(gy) + 0.2f + 0.6f * uni(rng)) * cell;
            const float size = 0.45f + 0.35f * uni(rng);
            p.rx = cell * size * (0.8f + 0.4f * uni(rng));
            p.ry = cell * size * (0.6f + 0.3f * uni(rng));
            p.angle = uni(rng) * std::numbers::pi_v<float>;
            p.height = 0.55f * std::min(p.rx, p.ry) * (0.7f + 0.5f * uni(rng));
            const float tone = uni(rng);  // greys, ochres and reddish browns
            const float warm = uni(rng);
            p.colour[0] = 0.35f + 0.45f * tone + 0.15f * warm;
            p.colour[1] = 0.32f + 0.38f * tone;
            p.colour[2] = 0.28f + 0.34f * tone - 0.12f * warm;
            pebbles.push_back(p);
        }

    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const std::size_t i = std::size_t(y) * width + x;
            const float grain = valueNoise(float(x) * 4.0f, float(y) * 4.0f, width, seed + 1);
            float h = 0.6f * grain + 0.4f * valueNoise(float(x), float(y), width, seed + 2);
            float col[3] = {0.55f + 0.1f * grain, 0.47f + 0.08f * grain, 0.36f + 0.05f * grain};
            for (const Pebble& p : pebbles) {
                float dx = float(x) - p.x, dy = float(y) - p.y;
                dx -= float(width) * std::round(dx / float(width));
                dy -= float(height) * std::round(dy / float(height));
                const float c = std::cos(p.angle), s = std::sin(p.angle);
                const float u = (c * dx + s * dy) / p.rx, v = (-s * dx + c * dy) / p.ry;
                const float d2 = u * u + v * v;
                if (d2 >= 1.0f) continue;
                const float dome = p.height * std::sqrt(1.0f - d2) + 0.3f * grain;
                if (dome > h) {
                    h = dome;
                    const float speckle = 0.85f + 0.3f * valueNoise(float(x) * 3.0f, float(y) * 3.0f, width, seed + 3);
                    for (int k = 0; k < 3; ++k) col[k] = p.colour[k] * speckle;
                }
            }
            r.heights[i] = h;
            for (int k = 0; k < 3; ++k) r.albedo[i * 3 + k] = std::clamp(col[k], 0.0f, 1.0f);
        }
    return r;
}

std::vector<Vec3> spiralDomeLights(int count) {
    std::vector<Vec3> lights;
    const float golden = std::numbers::pi_v<float> * (3.0f - std::sqrt(5.0f));
    const float deg = std::numbers::pi_v<float> / 180.0f;
    for (int i = 0; i < count; ++i) {
        const float t = (float(i) + 0.5f) / float(count);
        const float elevation = (20.0f + 60.0f * t) * deg;
        const float azimuth = golden * float(i);
        lights.push_back(
            {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)});
    }
    return lights;
}

std::vector<std::uint8_t> photographRelief(const Relief& r, Vec3 light, float ambient, const Exec& exec) {
    if (r.width < 1 || r.height < 1 || r.heights.size() != std::size_t(r.width) * r.height ||
        r.albedo.size() != r.heights.size() * 3)
        throw Error("photographRelief: the heights and albedo do not match the size", {}, "relief");
    const int w = r.width, h = r.height;
    auto heightAt = [&](int x, int y) {
        x = ((x % w) + w) % w;
        y = ((y % h) + h) % h;
        return r.heights[std::size_t(y) * w + x];
    };
    auto heightBilinear = [&](float x, float y) {
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const float fx = x - float(x0), fy = y - float(y0);
        return (heightAt(x0, y0) * (1 - fx) + heightAt(x0 + 1, y0) * fx) * (1 - fy) +
               (heightAt(x0, y0 + 1) * (1 - fx) + heightAt(x0 + 1, y0 + 1) * fx) * fy;
    };
    float maxHeight = 0;
    for (float v : r.heights) maxHeight = std::max(maxHeight, v);

    const float horizontal = std::sqrt(light.x * light.x + light.y * light.y);
    const float rise = horizontal > 1e-6f ? light.z / horizontal : 1e6f;  // height gained per pixel travelled
    // Image rows grow downward while the light's y points up.
    const float stepX = horizontal > 1e-6f ? light.x / horizontal : 0.0f;
    const float stepY = horizontal > 1e-6f ? -light.y / horizontal : 0.0f;

    std::vector<std::uint8_t> img(std::size_t(w) * h * 3);
    detail::parallelFor(h, std::max(1, 16384 / w), exec, [&](std::int64_t y0, std::int64_t y1) {
        for (int y = int(y0); y < int(y1); ++y)
            for (int x = 0; x < w; ++x) {
                const float dhdx = 0.5f * (heightAt(x + 1, y) - heightAt(x - 1, y));
                const float dhdrow = 0.5f * (heightAt(x, y + 1) - heightAt(x, y - 1));
                // Surface normal with y up: the height gradient along +y is -dh/drow.
                float nx = -dhdx, ny = dhdrow, nz = 1.0f;
                const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
                nx /= len, ny /= len, nz /= len;
                float lit = std::max(0.0f, nx * light.x + ny * light.y + nz * light.z);
                if (lit > 0.0f && horizontal > 1e-6f) {
                    const float h0 = heightAt(x, y);
                    for (float s = 1.0f; h0 + s * rise < maxHeight; s += 0.75f)
                        if (heightBilinear(float(x) + s * stepX, float(y) + s * stepY) > h0 + s * rise + 0.05f) {
                            lit = 0.0f;  // cast shadow
                            break;
                        }
                }
                const std::size_t i = std::size_t(y) * w + x;
                for (int k = 0; k < 3; ++k) {
                    const float v = r.albedo[i * 3 + k] * (ambient + lit);
                    img[i * 3 + k] = std::uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
                }
            }
    });
    return img;
}

}  // namespace ptm
