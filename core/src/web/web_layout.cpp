// SPDX-License-Identifier: Apache-2.0
#include "web/web_layout.hpp"

#include <algorithm>
#include <string_view>

namespace ptm::detail {

int webLevelCount(int width, int height, int tileSize) {
    const std::int64_t side = std::max(width, height);
    int n = 1;
    while (std::int64_t(tileSize) << (n - 1) < side) ++n;
    return n;
}

std::vector<PyramidLevel> webPyramid(int width, int height, int tileSize, int levels) {
    std::vector<PyramidLevel> out(std::size_t(std::max(levels, 0)));
    int w = width, h = height;
    for (int l = levels - 1; l >= 0; --l) {
        PyramidLevel& L = out[std::size_t(l)];
        L.width = w;
        L.height = h;
        L.tilesX = (w + tileSize - 1) / tileSize;
        L.tilesY = (h + tileSize - 1) / tileSize;
        w = std::max(1, w >> 1);
        h = std::max(1, h >> 1);
    }
    std::size_t first = 0;
    for (PyramidLevel& L : out) {
        L.firstTile = first;
        first += std::size_t(L.tilesX) * std::size_t(L.tilesY);
    }
    return out;
}

std::size_t webTileCount(const std::vector<PyramidLevel>& levels) {
    return levels.empty() ? 0 : levels.back().firstTile + std::size_t(levels.back().tilesX) * levels.back().tilesY;
}

bool isWebPublicationName(const std::string& name, const std::vector<std::string>& extraNames) {
    if (name == "info.json" || name == "planes.tzi" || name == "planes.tzb") return true;
    if (std::find(extraNames.begin(), extraNames.end(), name) != extraNames.end()) return true;
    // plane_<N> or normals, then .jpg, .dzi, .tzi, .tzb or _files.
    std::string_view rest(name);
    if (rest.substr(0, 7) == "normals") {
        rest.remove_prefix(7);
    } else if (rest.substr(0, 6) == "plane_") {
        rest.remove_prefix(6);
        std::size_t digits = 0;
        while (digits < rest.size() && rest[digits] >= '0' && rest[digits] <= '9') ++digits;
        if (digits == 0) return false;
        rest.remove_prefix(digits);
    } else {
        return false;
    }
    return rest == ".jpg" || rest == ".dzi" || rest == ".tzi" || rest == ".tzb" || rest == "_files";
}

}  // namespace ptm::detail
