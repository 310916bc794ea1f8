// SPDX-License-Identifier: Apache-2.0
#pragma once
// Composing placed blocks onto a canvas: the one merge routine used both while synthesizing
// (on features) and when a map is applied to another image (PTM planes, normal maps, ...), so
// both produce exactly the same arithmetic.

#include <cstdint>
#include <vector>

#include "model/plane_memory.hpp"
#include "ptm/basis.hpp"
#include "ptm/synth.hpp"

namespace ptm::detail {

/// Offset of (x, y) (both >= 0) in a width x height plane whose coordinates wrap around.
inline std::size_t wrappedOffset(int x, int y, int width, int height) {
    return std::size_t(y % height) * std::size_t(width) + std::size_t(x % width);
}

/// A planar float canvas; coordinates wrap around (a tileable output is a torus; a plain one is
/// large enough that they never do).
struct Canvas {
    int width = 0, height = 0, channels = 0;
    // Plane memory (huge pages, already zero): a fresh canvas of several MB is otherwise
    // zeroed twice and faulted in 4 KB page by page, which cost ~10% of a synthesis.
    std::vector<float, PlaneAllocator<float>> data;
    Canvas(int w, int h, int c) : width(w), height(h), channels(c), data(std::size_t(w) * h * c) {}
    float& at(int c, int x, int y) { return data[planeOffset(c) + wrappedOffset(x, y, width, height)]; }
    float at(int c, int x, int y) const { return data[planeOffset(c) + wrappedOffset(x, y, width, height)]; }
    std::size_t planeOffset(int c) const { return std::size_t(c) * std::size_t(width) * std::size_t(height); }
};

/// Read-only planar view of the example-sized image blocks are copied from; reads wrap around.
struct PlanarSource {
    int width = 0, height = 0;
    std::vector<const float*> planes;
    static PlanarSource of(const FeatureImage& f);
    static PlanarSource of(const Ptm& p);
    float at(int c, int x, int y) const { return planes[std::size_t(c)][wrappedOffset(x, y, width, height)]; }
};

/// Which source dominates each canvas pixel (see SynthesisMap::sourceX).
struct PrimaryMap {
    std::vector<std::int32_t, PlaneAllocator<std::int32_t>> x, y;
    std::vector<float, PlaneAllocator<float>> weight;
};

/// Merges one block: canvas = w·source + (1 − w)·canvas per pixel (w = 1 copies, w = 0 keeps),
/// in the channels [channelBegin, channelEnd) (end < 0: all), and updates `primary` when given.
void composeBlock(const BlockPlacement& p, int block, const std::vector<float>& weights, const PlanarSource& src,
                  Canvas& canvas, PrimaryMap* primary, int channelBegin = 0, int channelEnd = -1);

/// Applies a map's recipe to planar `src` (the example's size): composes every block and crops
/// into out[c] (map.width x map.height floats per plane). When `pixels` is given, fills its
/// sourceX/sourceY/weight.
void composePlanes(const SynthesisMap& m, const PlanarSource& src, const std::vector<float*>& out, const Exec& exec,
                   SynthesisMap* pixels);

/// Applies a map's recipe to a PTM of the example's size (LRGB brought to the canonical split):
/// composes every block and crops. When `pixels` is given, fills its sourceX/sourceY/weight.
Ptm composeMap(const SynthesisMap& map, const Ptm& example, const Exec& exec, SynthesisMap* pixels);

}  // namespace ptm::detail
