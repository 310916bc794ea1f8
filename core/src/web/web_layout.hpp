// SPDX-License-Identifier: Apache-2.0
#pragma once
// Facts about the tiled layouts shared by the reader and the publisher.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ptm::detail {

/// One level of a tile pyramid; level 0 is the coarsest (a single tile), the last the full image.
struct PyramidLevel {
    int width = 0, height = 0;
    int tilesX = 0, tilesY = 0;
    std::size_t firstTile = 0;  ///< index of tile (0, 0) in the level-major, row-major order of a .tzb
};

/// The levels OpenLIME counts for a w x h image in tiles of `tileSize`: the smallest n with
/// tileSize * 2^(n-1) >= max(w, h) (at least 1); each coarser level halves the sizes (floor, at least 1).
int webLevelCount(int width, int height, int tileSize);
/// The levels of an n-level pyramid, coarsest first.
std::vector<PyramidLevel> webPyramid(int width, int height, int tileSize, int levels);
/// Total tiles of a pyramid.
std::size_t webTileCount(const std::vector<PyramidLevel>& levels);

/// The file names of a publication (what a folder may hold to be replaced by another one).
bool isWebPublicationName(const std::string& name, const std::vector<std::string>& extraNames);

}  // namespace ptm::detail
