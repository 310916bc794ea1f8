// SPDX-License-Identifier: Apache-2.0
#pragma once
// The per-pixel step of the bounded LRGB split, shared by ptm::boundedSplit (synthesis output)
// and the .ptm writer (colours above 1 brought into a byte's range).
#include <algorithm>
#include <cstddef>

#include "ptm/model.hpp"

namespace ptm::detail {

/// The largest colour component of LRGB pixel q.
inline float colourPeak(const Ptm& ptm, std::size_t q) {
    return std::max({ptm.plane(6)[q], ptm.plane(7)[q], ptm.plane(8)[q]});
}

/// Moves LRGB pixel q to the split whose colour peak is 1: L · top and C / top, which relights the
/// same. `top` is colourPeak(ptm, q), a positive finite number.
inline void splitAtColourPeak(Ptm& ptm, std::size_t q, float top) {
    for (int k = 0; k < 6; ++k) ptm.plane(k)[q] *= top;
    for (int c = 6; c < 9; ++c) ptm.plane(c)[q] /= top;
}

}  // namespace ptm::detail
