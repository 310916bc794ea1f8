// SPDX-License-Identifier: Apache-2.0
#pragma once
// Which SIMD level the hot kernels run at. A portable build carries its kernels compiled for
// several levels and picks the best one the CPU supports when first used; the environment
// variable PTMKIT_SIMD=scalar|sse4|avx2|avx512 caps it (docs/relighting.md, "SIMD dispatch").

#include <string>

namespace ptm {

/// The level in use: "scalar", "sse4", "avx2" or "avx512".
const char* simdLevel();

/// The level in use and those this CPU and build support above scalar, e.g.
/// "avx2 (available: sse4 avx2)" ("scalar (available: scalar)" when none is).
std::string simdSummary();

}  // namespace ptm
