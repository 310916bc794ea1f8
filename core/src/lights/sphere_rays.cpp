// SPDX-License-Identifier: Apache-2.0
// Lamp positions from several chrome spheres (lights.hpp): the rays of each lamp's highlights and
// their least-squares intersection, and a diagnostic picture of spheres, highlights and rays.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "lights/sphere_draw.hpp"
#include "ptm/error.hpp"
#include "ptm/lights.hpp"

namespace ptm {

LightRay highlightRay(const Circle& s, double hx, double hy, int width, int height, double imageWidth) {
    if (!(s.r > 0)) throw Error("sphere radius must be positive", {}, "circle");
    if (width < 1 || height < 1 || !(imageWidth > 0)) throw Error("the photos' size and width must be positive");
    const double px = imageWidth / width;
    // Orthographic: the normal from the position on the disc, viewer V = +z, L = 2(N·V)N − V.
    const double nx = (hx - s.x) / s.r, ny = -(hy - s.y) / s.r, nz = std::sqrt(std::max(0.0, 1.0 - nx * nx - ny * ny));
    const double rho = s.r * px;
    const double cx = (s.x - 0.5 * width) * px, cy = (0.5 * height - s.y) * px, cz = rho;  // resting on the plane
    LightRay ray;
    const double n[3] = {nx, ny, nz}, c[3] = {cx, cy, cz};
    for (int k = 0; k < 3; ++k) ray.origin[k] = c[k] + rho * n[k];
    const double l[3] = {2 * nz * nx, 2 * nz * ny, 2 * nz * nz - 1};
    const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    for (int k = 0; k < 3; ++k) ray.direction[k] = l[k] / len;
    return ray;
}

std::vector<LampFromRays> lampsFromSpheres(std::span<const SphereHighlights> spheres, int width, int height,
                                           double imageWidth, double maxMiss) {
    if (spheres.size() < 2)
        throw Error("lamp positions need at least 2 spheres, got " + std::to_string(spheres.size()));
    const std::size_t n = spheres[0].highlights.size();
    for (const auto& s : spheres)
        if (s.highlights.size() != n)
            throw Error("the spheres have " + std::to_string(s.highlights.size()) + " and " + std::to_string(n) +
                        " photos");
    std::vector<LampFromRays> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        LampFromRays& lamp = out[i];
        std::vector<LightRay> rays;
        for (const auto& s : spheres)
            if (s.highlights[i].found)
                rays.push_back(highlightRay(s.circle, s.highlights[i].x, s.highlights[i].y, width, height, imageWidth));
        lamp.rays = int(rays.size());
        if (rays.size() < 2) {
            lamp.reason =
                "its highlight was found on " + std::to_string(rays.size()) + " sphere(s); a position needs 2";
            continue;
        }
        // The point p minimising Σ |(I − uuᵀ)(p − o)|²: (Σ I − uuᵀ) p = Σ (I − uuᵀ) o.
        Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (const auto& r : rays) {
            const Eigen::Vector3d u(r.direction[0], r.direction[1], r.direction[2]),
                o(r.origin[0], r.origin[1], r.origin[2]);
            const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - u * u.transpose();
            m += proj;
            b += proj * o;
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
        const Eigen::Vector3d p = m.ldlt().solve(b);
        // Nearly parallel rays: the smallest eigenvalue is about (angle between them)²; the point
        // runs off to a distance of baseline / angle.
        if (!(eig.eigenvalues()[0] > 1e-12) || !p.allFinite() || p.norm() > 1000 * imageWidth) {
            lamp.reason = "its rays are parallel: they meet nowhere or beyond 1000 image widths";
            continue;
        }
        lamp.position = {float(p.x()), float(p.y()), float(p.z())};
        double miss = 0;
        bool behind = false;
        for (const auto& r : rays) {
            const Eigen::Vector3d u(r.direction[0], r.direction[1], r.direction[2]),
                o(r.origin[0], r.origin[1], r.origin[2]);
            const Eigen::Vector3d d = p - o;
            behind = behind || d.dot(u) <= 0;
            miss = std::max(miss, (d - d.dot(u) * u).norm());
        }
        lamp.missDistance = miss;
        char buf[200];
        if (behind || !(p.z() > 0)) {
            std::snprintf(buf, sizeof buf,
                          "its rays meet at (%.4g, %.4g, %.4g), behind a sphere or below the object plane", p.x(),
                          p.y(), p.z());
            lamp.reason = buf;
            continue;
        }
        if (miss > maxMiss * p.norm()) {
            std::snprintf(buf, sizeof buf,
                          "its rays do not meet: they miss the nearest point by %.4g (%.2f%% of its distance %.4g; at "
                          "most %.2f%%)",
                          miss, 100 * miss / p.norm(), p.norm(), 100 * maxMiss);
            lamp.reason = buf;
            continue;
        }
        lamp.found = true;
    }
    return out;
}

namespace {

void put(Image8& im, int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
    auto* p = im.pixels.data() + (std::size_t(y) * im.width + x) * 3;
    p[0] = r, p[1] = g, p[2] = b;
}

}  // namespace

Image8 spheresDiagnostic(std::span<const ImageView> photos, std::span<const SphereHighlights> spheres,
                         std::span<const LampFromRays> lamps, double imageWidth) {
    if (spheres.empty()) throw Error("no spheres for the diagnostic picture");
    // The one-sphere picture: the photos' maximum, the first circle and its highlights.
    Image8 im = sphereDiagnostic(photos, spheres[0].circle, spheres[0].highlights);
    const double px = imageWidth / im.width;
    for (std::size_t k = 0; k < spheres.size(); ++k) {
        const auto& s = spheres[k];
        if (k > 0) detail::drawSphere(im, s.circle, s.highlights);
        for (std::size_t i = 0; i < s.highlights.size() && i < lamps.size(); ++i) {
            const auto& h = s.highlights[i];
            if (!h.found || !lamps[i].found) continue;
            // The ray's image: from the highlight toward the lamp's foot on the image plane.
            const double lx = lamps[i].position.x / px + 0.5 * im.width,
                         ly = 0.5 * im.height - lamps[i].position.y / px;
            const double dx = lx - h.x, dy = ly - h.y, len = std::hypot(dx, dy);
            if (len < 1) continue;
            const int steps = int(std::min(len, 4.0 * (im.width + im.height)));
            for (int t = 4; t < steps; ++t)
                put(im, int(std::floor(h.x + dx * t / len)), int(std::floor(h.y + dy * t / len)), 0, 220, 255);
        }
    }
    return im;
}

}  // namespace ptm
