// SPDX-License-Identifier: Apache-2.0
#pragma once
// The composition's blend (compose_kernels.cpp), one table per SIMD level. Built without FMA
// contraction: w·s + (1 − w)·v rounds alike at every level, so the canvas is the same bytes.

#include "simd/simd.hpp"

namespace ptm::detail {

struct ComposeKernels {
    /// v[k] = w[k] >= 1 ? s[k] : w[k]·s[k] + (1 − w[k])·v[k] where w[k] > 0, for k < n.
    void (*blendRun)(const float* w, const float* s, float* v, int n);
};
PTMKIT_SIMD_TABLES(ComposeKernels, kComposeKernels)

/// The table of the active level.
inline const ComposeKernels& composeKernels() { return simd::select(kComposeKernelsLevels()); }

}  // namespace ptm::detail
