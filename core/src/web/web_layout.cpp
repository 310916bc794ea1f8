#include "web/web_layout.hpp"

#include <algorithm>
#include <regex>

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
    static const std::regex names(
        R"(info\.json|planes\.tz[ib]|(plane_[0-9]+|normals)(\.jpg|\.dzi|\.tzi|\.tzb|_files))");
    if (std::regex_match(name, names)) return true;
    return std::find(extraNames.begin(), extraNames.end(), name) != extraNames.end();
}

}  // namespace ptm::detail
