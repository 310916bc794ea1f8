// SPDX-License-Identifier: Apache-2.0
#pragma once
// The SIMD levels this CPU and build run, scalar first: what the per-level tests iterate over.

#include <vector>

#include "simd/simd.hpp"

namespace ptm::test {

inline std::vector<simd::Level> supportedLevels() {
    std::vector<simd::Level> out;
    for (int l = 0; l < simd::kLevels; ++l)
        if (simd::supported(simd::Level(l))) out.push_back(simd::Level(l));
    return out;
}

}  // namespace ptm::test
