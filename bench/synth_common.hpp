// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by bench/synth.cpp and bench/synth_quality.cpp: the shared data and example crops.
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ptm/model.hpp"

namespace ptm::bench {

/// Path of a shared data file ($PTMKIT_TEST_DATA, else the configured folder), or "" when absent.
inline std::string dataFile(const std::string& rel) {
    const char* env = std::getenv("PTMKIT_TEST_DATA");
    const std::string root = env && *env ? env : PTMKIT_TEST_DATA_DEFAULT;
    if (root.empty()) return {};
    const auto p = std::filesystem::path(root) / rel;
    return std::filesystem::exists(p) ? p.string() : std::string{};
}

/// The w x h sub-image of a PTM at (x0, y0).
inline Ptm crop(const Ptm& src, int x0, int y0, int w, int h) {
    Ptm out(w, h, src.kind());
    for (int c = 0; c < src.planes(); ++c)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) out.at(c, x, y) = src.at(c, x0 + x, y0 + y);
    return out;
}

}  // namespace ptm::bench
