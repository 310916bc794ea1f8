// SPDX-License-Identifier: Apache-2.0
// Finding the chrome sphere's circle without a mask: a gradient-directed circular Hough
// transform on a robust maximum of the photos, candidates ranked by how much of their outline
// is seen, refined by a least-squares circle fit.
// Why a log scale: the outline is dim (a level or two), the edges must count by contrast, not by
// absolute brightness.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fit/fit_detail.hpp"
#include "ptm/error.hpp"
#include "ptm/lights.hpp"

namespace ptm {
namespace {

struct Gray {
    int w = 0, h = 0;
    std::vector<float> v;
    float at(int x, int y) const { return v[std::size_t(y) * w + x]; }
};

// Per pixel, the k-th brightest luminance over the photos (k = 3, fewer for small sets), on a
// log scale: each highlight is bright in one or two photos only and drops out, while the rim,
// lit by some light or other in most photos, stays.
Gray robustBrightest(std::span<const ImageView> photos, const Rect& r) {
    const int k = int(std::clamp<std::size_t>(photos.size() / 2, 1, 3));
    const std::size_t area = std::size_t(r.width) * r.height;
    std::vector<float> top(area * k, 0.0f);  // descending per pixel
    for (const ImageView& p : photos) {
        const std::vector<float> lum = detail::regionLuminance(p, r);
        for (std::size_t i = 0; i < area; ++i) {
            float s = lum[i];
            float* t = &top[i * k];
            for (int j = 0; j < k; ++j)
                if (s > t[j]) std::swap(s, t[j]);
        }
    }
    Gray g{r.width, r.height, std::vector<float>(std::size_t(r.width) * r.height)};
    // Half an 8-bit level: a chrome rim against a black background can be 1-2 levels bright
    // (measured on the captures: at 4 levels it vanished), and noise edges rarely point radially.
    const float offset = 0.5f / 255.0f;
    for (std::size_t i = 0; i < g.v.size(); ++i) g.v[i] = std::log(top[i * k + k - 1] + offset);
    return g;
}

struct Edge {
    float x, y;    // pixel centre in region coordinates
    float dx, dy;  // unit gradient
    float weight;  // gradient magnitude
};

// A ring around a circle (all of the image when `outer` is infinite).
struct Ring {
    double x = 0, y = 0, inner = 0, outer = std::numeric_limits<double>::infinity();
    bool contains(double px, double py) const {
        const double d = std::hypot(px - x, py - y);
        return d >= inner && d <= outer;
    }
};

// Sobel edges (inside `ring`) whose magnitude is in the top 10% there (at least a tenth of the peak).
std::vector<Edge> edgesOf(const Gray& g, const Ring& ring = {}) {
    std::vector<Edge> all;
    int x0 = 1, y0 = 1, x1 = g.w - 1, y1 = g.h - 1;
    if (std::isfinite(ring.outer)) {
        x0 = std::max(x0, int(ring.x - ring.outer) - 1), x1 = std::min(x1, int(ring.x + ring.outer) + 2);
        y0 = std::max(y0, int(ring.y - ring.outer) - 1), y1 = std::min(y1, int(ring.y + ring.outer) + 2);
    }
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            if (!ring.contains(x + 0.5, y + 0.5)) continue;
            const float gx = (g.at(x + 1, y - 1) + 2 * g.at(x + 1, y) + g.at(x + 1, y + 1)) -
                             (g.at(x - 1, y - 1) + 2 * g.at(x - 1, y) + g.at(x - 1, y + 1));
            const float gy = (g.at(x - 1, y + 1) + 2 * g.at(x, y + 1) + g.at(x + 1, y + 1)) -
                             (g.at(x - 1, y - 1) + 2 * g.at(x, y - 1) + g.at(x + 1, y - 1));
            const float m = std::hypot(gx, gy);
            if (m > 0) all.push_back({x + 0.5f, y + 0.5f, gx / m, gy / m, m});
        }
    if (all.empty()) return all;
    std::vector<float> mags;
    for (const Edge& e : all) mags.push_back(e.weight);
    const std::size_t k = mags.size() * 9 / 10;
    std::nth_element(mags.begin(), mags.begin() + std::ptrdiff_t(k), mags.end());
    const float peak = *std::max_element(mags.begin(), mags.end());
    const float threshold = std::max(mags[k], 0.1f * peak);
    std::vector<Edge> strong;
    for (const Edge& e : all)
        if (e.weight >= threshold) strong.push_back(e);
    return strong;
}

// Box average over f x f pixels (the remainder rows and columns are dropped).
Gray shrink(const Gray& g, int f) {
    Gray s{g.w / f, g.h / f, {}};
    s.v.assign(std::size_t(s.w) * s.h, 0.0f);
    for (int y = 0; y < s.h * f; ++y)
        for (int x = 0; x < s.w * f; ++x) s.v[std::size_t(y / f) * s.w + x / f] += g.at(x, y);
    for (float& v : s.v) v /= float(f * f);
    return s;
}

struct Candidate {
    double x = 0, y = 0, r = 0, score = -1;
};

// Fraction of the circle's 72 angular sectors (5° each) holding an edge within 1.5 px of it
// whose gradient points along the radius: how much of the outline the photos show.
double coverage(const std::vector<Edge>& edges, double cx, double cy, double r) {
    constexpr int kSectors = 72;
    bool hit[kSectors] = {};
    for (const Edge& e : edges) {
        const double px = e.x - cx, py = e.y - cy, d = std::hypot(px, py);
        if (d == 0 || std::abs(d - r) > 1.5 || std::abs((px * e.dx + py * e.dy) / d) < 0.8) continue;
        const double a = std::atan2(py, px) + M_PI;  // 0 .. 2π
        hit[std::min(kSectors - 1, int(a / (2 * M_PI) * kSectors))] = true;
    }
    return double(std::count(hit, hit + kSectors, true)) / kSectors;
}

// Hough votes: every edge votes for the centre one radius along its gradient, both ways (the
// sphere may be brighter or darker than what is behind it). The few best centres of each radius
// (3x3 vote sums) are candidates; the one whose outline covers the most sectors wins, the larger
// on a tie (a sphere's rim is long; small circles of texture are what it must beat).
Candidate houghSearch(const std::vector<Edge>& edges, int w, int h, int rMin, int rMax) {
    constexpr int kPerRadius = 3;
    std::vector<Candidate> candidates;
    std::vector<float> acc(std::size_t(w) * h);
    for (int r = rMin; r <= rMax; ++r) {
        std::fill(acc.begin(), acc.end(), 0.0f);
        for (const Edge& e : edges)
            for (const float sign : {-1.0f, 1.0f}) {
                const int cx = int(std::floor(e.x + sign * r * e.dx)), cy = int(std::floor(e.y + sign * r * e.dy));
                if (cx >= 0 && cy >= 0 && cx < w && cy < h) acc[std::size_t(cy) * w + cx] += 1.0f;
            }
        Candidate best[kPerRadius];
        for (int y = 1; y + 1 < h; ++y)
            for (int x = 1; x + 1 < w; ++x) {
                float s = 0;
                for (int j = -1; j <= 1; ++j)
                    for (int i = -1; i <= 1; ++i) s += acc[std::size_t(y + j) * w + x + i];
                if (s <= best[kPerRadius - 1].score) continue;
                // Keep the kPerRadius best centres at least r/4 apart.
                Candidate c{x + 0.5, y + 0.5, double(r), s};
                int slot = kPerRadius - 1;
                for (int q = 0; q < kPerRadius; ++q)
                    if (best[q].score >= 0 && std::hypot(best[q].x - c.x, best[q].y - c.y) < r / 4.0) slot = q;
                if (best[slot].score >= s) continue;
                best[slot] = c;
                std::sort(best, best + kPerRadius,
                          [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
            }
        for (const Candidate& c : best)
            if (c.score > 0) candidates.push_back(c);
    }
    Candidate winner;
    for (Candidate& c : candidates) {
        c.score = coverage(edges, c.x, c.y, c.r);
        if (c.score > winner.score || (c.score == winner.score && c.r > winner.r)) winner = c;
    }
    return winner;
}

// Least-squares (algebraic) circle through the edges within `band` px of `c` whose gradient points
// along the radius, repeated while the inliers change.
Candidate refine(const std::vector<Edge>& edges, Candidate c, double band) {
    for (int iter = 0; iter < 5; ++iter) {
        // x² + y² + D x + E y + F = 0, in coordinates relative to the current centre.
        double m[3][3] = {}, b[3] = {};
        int used = 0;
        for (const Edge& e : edges) {
            const double px = e.x - c.x, py = e.y - c.y, d = std::hypot(px, py);
            if (d == 0 || std::abs(d - c.r) > band) continue;
            if (std::abs((px * e.dx + py * e.dy) / d) < 0.8) continue;  // not radial
            const double row[3] = {px, py, 1.0}, rhs = -(px * px + py * py);
            for (int i = 0; i < 3; ++i) {
                b[i] += row[i] * rhs;
                for (int j = 0; j < 3; ++j) m[i][j] += row[i] * row[j];
            }
            ++used;
        }
        if (used < 12) break;
        double s[3];
        if (!detail::solve3(m, b, s)) break;
        const double nx = c.x - s[0] / 2, ny = c.y - s[1] / 2, r2 = s[0] * s[0] / 4 + s[1] * s[1] / 4 - s[2];
        if (!(r2 > 0)) break;
        const double moved = std::hypot(nx - c.x, ny - c.y) + std::abs(std::sqrt(r2) - c.r);
        c.x = nx, c.y = ny, c.r = std::sqrt(r2);
        if (moved < 0.01) break;
    }
    return c;
}

}  // namespace

Circle findSphere(std::span<const ImageView> photos, const SphereSearch& options) {
    if (photos.empty()) throw Error("no photos to find the sphere in", {}, "sphere");
    const int w = photos[0].width, h = photos[0].height;
    for (std::size_t i = 0; i < photos.size(); ++i) {
        detail::checkView(photos[i], w, h, "sphere photo " + std::to_string(i));
    }
    Rect r = options.region;
    if (r.width == 0 && r.height == 0) r = {0, 0, w, h};
    if (r.x < 0 || r.y < 0 || r.width < 1 || r.height < 1 || r.x + r.width > w || r.y + r.height > h)
        throw Error("search region " + std::to_string(r.width) + "x" + std::to_string(r.height) + "+" +
                        std::to_string(r.x) + "+" + std::to_string(r.y) + " is not inside the " + std::to_string(w) +
                        "x" + std::to_string(h) + " photos",
                    {}, "region");
    const int side = std::min(r.width, r.height);
    const int rMin = options.minRadius > 0 ? int(std::ceil(options.minRadius)) : std::max(8, side / 12);
    const int rMax = options.maxRadius > 0 ? int(std::floor(options.maxRadius)) : side / 2;
    if (rMin > rMax)
        throw Error("radius range " + std::to_string(rMin) + ".." + std::to_string(rMax) + " is empty for a " +
                        std::to_string(r.width) + "x" + std::to_string(r.height) + " region",
                    {}, "radius");
    // Large photos are searched at a reduced scale (about a megapixel, f x f box averages) and the
    // circle refined on the full-resolution rim: the vote loop costs (edges + area) per radius.
    const int f = std::max(1, int(std::ceil(std::sqrt(double(r.width) * r.height / 1.0e6))));
    const int sMin = std::max(2, rMin / f), sMax = rMax / f;
    if (sMin > sMax || double(r.width / f) * (r.height / f) * (sMax - sMin + 1) > 4e9)
        throw Error("search region too large for the radius range: give --region or a narrower radius range", {},
                    "region");

    const Gray g = robustBrightest(photos, r);
    const Gray shrunk = f > 1 ? shrink(g, f) : Gray{};
    const Gray& searched = f > 1 ? shrunk : g;
    Candidate found = houghSearch(edgesOf(searched), searched.w, searched.h, sMin, sMax);
    found.x *= f, found.y *= f, found.r *= f;
    if (found.score < options.minCoverage)
        throw Error("no sphere outline found (the best circle shows " +
                        std::to_string(int(100 * std::max(0.0, found.score))) +
                        "% of its outline); give a mask, a circle or a smaller search region",
                    {}, "sphere");
    const double band = std::max(3.0, 2.0 * f);
    const std::vector<Edge> rim = edgesOf(g, Ring{found.x, found.y, found.r - 2 * band, found.r + 2 * band});
    Candidate c = refine(rim, found, band);
    // The fit only polishes the Hough circle; if it wandered off, its inliers were something else.
    if (std::hypot(c.x - found.x, c.y - found.y) > 0.1 * found.r || std::abs(c.r - found.r) > 0.1 * found.r) c = found;
    return {c.x + r.x, c.y + r.y, c.r};
}

}  // namespace ptm
