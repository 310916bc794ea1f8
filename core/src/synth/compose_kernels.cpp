// SPDX-License-Identifier: Apache-2.0
// The composition's blend, compiled once per SIMD level (simd/simd.hpp; synth/compose_kernels.hpp).

#include "synth/compose_kernels.hpp"

namespace ptm::detail::PTMKIT_SIMD_NS {
namespace {

void blendRun(const float* w, const float* s, float* v, int n) {
    for (int k = 0; k < n; ++k) {
        const float wk = w[k];
        if (wk > 0.0f) v[k] = wk >= 1.0f ? s[k] : wk * s[k] + (1.0f - wk) * v[k];
    }
}

}  // namespace

extern const ComposeKernels kComposeKernels{blendRun};

}  // namespace ptm::detail::PTMKIT_SIMD_NS
