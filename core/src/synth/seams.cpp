// SPDX-License-Identifier: Apache-2.0
#include "synth/seams.hpp"

#include <algorithm>
#include <limits>

namespace ptm::detail {
namespace {

// Dynamic-programming table of a seam through a strip: the path makes `along` steps (one pixel
// each, moving at most one position across per step) within positions [lo, hi). cum(i, j) is the
// cheapest cost of a path from (i, j) to the far end i = along-1; next(i, j) its position at i+1.
struct SeamTable {
    int along = 0, lo = 0, hi = 0;
    std::vector<double> cum;
    std::vector<int> next;
    double at(int i, int j) const { return cum[std::size_t(i) * (hi - lo) + (j - lo)]; }
};

template <class Cost>
SeamTable seamTable(int along, int lo, int hi, Cost cost) {
    SeamTable t{along, lo, hi, std::vector<double>(std::size_t(along) * (hi - lo)),
                std::vector<int>(std::size_t(along) * (hi - lo), 0)};
    const int n = hi - lo;
    for (int i = along - 1; i >= 0; --i)
        for (int j = lo; j < hi; ++j) {
            double best = 0;
            int bestJ = j;
            if (i + 1 < along) {
                // Prefer going straight, then left, then right: a fixed order keeps ties deterministic.
                best = t.at(i + 1, j);
                for (int dj : {-1, 1})
                    if (j + dj >= lo && j + dj < hi && t.at(i + 1, j + dj) < best) {
                        best = t.at(i + 1, j + dj);
                        bestJ = j + dj;
                    }
            }
            t.cum[std::size_t(i) * n + (j - lo)] = cost(i, j) + best;
            t.next[std::size_t(i) * n + (j - lo)] = bestJ;
        }
    return t;
}

// The path from (i0, j0) to the far end: position per step, for steps i0..along-1.
std::vector<int> trace(const SeamTable& t, int i0, int j0) {
    std::vector<int> path(std::size_t(t.along), j0);
    int j = j0;
    for (int i = i0; i < t.along; ++i) {
        path[std::size_t(i)] = j;
        j = t.next[std::size_t(i) * (t.hi - t.lo) + (j - t.lo)];
    }
    return path;
}

// The start of a free seam: the cheapest position at step 0 (the lowest on ties).
int cheapestStart(const SeamTable& t) {
    int best = t.lo;
    for (int j = t.lo + 1; j < t.hi; ++j)
        if (t.at(0, j) < t.at(0, best)) best = j;
    return best;
}

// Weight of one side for a signed distance d into the new side (d >= 0: new). A hard cut for
// feather 0; otherwise a linear ramp about feather+1 pixels wide centred on the cut.
float sideWeight(int d, int feather) {
    const float w = 0.5f + (float(d) + 0.5f) / float(feather + 1);
    return std::clamp(w, 0.0f, 1.0f);
}

}  // namespace

std::vector<Rect> overlapRects(const BlockPlacement& p, int b) {
    std::vector<Rect> rects;
    const int midW = b - p.overlapLeft - p.overlapRight;
    const Rect candidates[4] = {{0, 0, p.overlapLeft, b},
                                {b - p.overlapRight, 0, p.overlapRight, b},
                                {p.overlapLeft, 0, midW, p.overlapTop},
                                {p.overlapLeft, b - p.overlapBottom, midW, p.overlapBottom}};
    for (const Rect& r : candidates)
        if (r.w > 0 && r.h > 0) rects.push_back(r);
    return rects;
}

std::vector<std::int16_t> minimumErrorBoundary(const BlockPlacement& p, int b, const std::vector<double>& cost) {
    std::vector<std::int16_t> bound(std::size_t(4) * b);
    std::int16_t* left = bound.data();
    std::int16_t* right = left + b;
    std::int16_t* top = right + b;
    std::int16_t* bottom = top + b;
    std::fill(left, left + b, std::int16_t(0));
    std::fill(right, right + b, std::int16_t(b));
    std::fill(top, top + b, std::int16_t(0));
    std::fill(bottom, bottom + b, std::int16_t(b));
    auto e = [&](int r, int c) { return cost[std::size_t(r) * b + c]; };

    // Vertical seams run over rows (step = row, position = column); horizontal ones over columns.
    const SeamTable vLeft = seamTable(b, 0, std::max(p.overlapLeft, 1), [&](int r, int c) { return e(r, c); });
    const SeamTable hTop = seamTable(b, 0, std::max(p.overlapTop, 1), [&](int c, int r) { return e(r, c); });
    if (p.overlapLeft > 0 && p.overlapTop > 0) {
        // L-shaped: both seams leave from the corner point of least combined cost.
        int ri = 0, ci = 0;
        double best = std::numeric_limits<double>::infinity();
        for (int r = 0; r < p.overlapTop; ++r)
            for (int c = 0; c < p.overlapLeft; ++c) {
                const double total = vLeft.at(r, c) + hTop.at(c, r) - e(r, c);
                if (total < best) best = total, ri = r, ci = c;
            }
        const std::vector<int> v = trace(vLeft, ri, ci), h = trace(hTop, ci, ri);
        for (int r = 0; r < b; ++r) left[r] = std::int16_t(r < ri ? ci : v[std::size_t(r)]);
        for (int c = 0; c < b; ++c) top[c] = std::int16_t(c < ci ? ri : h[std::size_t(c)]);
    } else if (p.overlapLeft > 0) {
        const std::vector<int> v = trace(vLeft, 0, cheapestStart(vLeft));
        for (int r = 0; r < b; ++r) left[r] = std::int16_t(v[std::size_t(r)]);
    } else if (p.overlapTop > 0) {
        const std::vector<int> h = trace(hTop, 0, cheapestStart(hTop));
        for (int c = 0; c < b; ++c) top[c] = std::int16_t(h[std::size_t(c)]);
    }
    // Wrap-around seams of a tileable output: the seam pixel stays on the new side.
    if (p.overlapRight > 0) {
        const SeamTable t = seamTable(b, b - p.overlapRight, b, [&](int r, int c) { return e(r, c); });
        const std::vector<int> v = trace(t, 0, cheapestStart(t));
        for (int r = 0; r < b; ++r) right[r] = std::int16_t(v[std::size_t(r)] + 1);
    }
    if (p.overlapBottom > 0) {
        const SeamTable t = seamTable(b, b - p.overlapBottom, b, [&](int c, int r) { return e(r, c); });
        const std::vector<int> h = trace(t, 0, cheapestStart(t));
        for (int c = 0; c < b; ++c) bottom[c] = std::int16_t(h[std::size_t(c)] + 1);
    }
    return bound;
}

std::vector<float> blockWeights(const BlockPlacement& p, int b, SeamMode seam, int feather) {
    std::vector<float> w(std::size_t(b) * b, 1.0f);
    const bool cut = seam == SeamMode::Cut && p.boundary.size() == std::size_t(4) * b;
    const std::int16_t* left = cut ? p.boundary.data() : nullptr;
    const std::int16_t* right = cut ? left + b : nullptr;
    const std::int16_t* top = cut ? right + b : nullptr;
    const std::int16_t* bottom = cut ? top + b : nullptr;
    // Blend: a linear ramp across each overlap, from the old block's side to the new one's.
    auto ramp = [](int inside, int width) { return float(inside + 1) / float(width + 1); };
    for (int r = 0; r < b; ++r)
        for (int c = 0; c < b; ++c) {
            float v = 1.0f;
            if (c < p.overlapLeft) v *= cut ? sideWeight(c - left[r], feather) : ramp(c, p.overlapLeft);
            if (c >= b - p.overlapRight)
                v *= cut ? sideWeight(right[r] - 1 - c, feather) : ramp(b - 1 - c, p.overlapRight);
            if (r < p.overlapTop) v *= cut ? sideWeight(r - top[c], feather) : ramp(r, p.overlapTop);
            if (r >= b - p.overlapBottom)
                v *= cut ? sideWeight(bottom[c] - 1 - r, feather) : ramp(b - 1 - r, p.overlapBottom);
            w[std::size_t(r) * b + c] = v;
        }
    return w;
}

}  // namespace ptm::detail
