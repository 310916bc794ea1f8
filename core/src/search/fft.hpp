// SPDX-License-Identifier: Apache-2.0
#pragma once
// Radix-2 complex FFTs of kFftLanes sequences at once, for the spectral search bound.
//
// A tile holds kFftLanes interleaved sequences of length n in split form: re[i * kFftLanes + l]
// and im[i * kFftLanes + l] are element i of sequence l. Every butterfly then works on one
// SIMD register of lanes, and a tile of a few thousand elements stays in the L1 cache.

#include <vector>

namespace ptm::detail {

constexpr int kFftLanes = 8;
struct FftPlan;

class FftTile {
public:
    /// Transforms of length n, a power of two.
    explicit FftTile(int n);
    int size() const { return n_; }
    /// In place, unnormalised: X[k] = Σ x[i]·exp(∓2πi·ik/n) (− forward, + inverse).
    void transform(double* re, double* im, bool inverse) const;
    /// transform() of a sequence stored in bit-reversed order (row i holds element rev(i)), as
    /// bitReverse() or forwardPruned(..., true) leave it: the same values without the
    /// permutation pass.
    void transformBitReversed(double* re, double* im, bool inverse) const;
    /// Rows i and rev(i) exchanged (rev reverses the log2 n bits of i; its own inverse).
    void bitReverse(double* re, double* im) const;
    /// The forward transform of sequences that are zero from element m on, m = small.size() a
    /// power of two < n: out (n rows) from in (m rows; in is overwritten). Costs n·(log2 m + 1)
    /// butterflies instead of n·log2 n: X[r·k + j] = Σ_{i<m} (x[i]·ω_n^{ij})·ω_m^{ik}, r = n / m,
    /// one twiddle multiplication and an m-point transform per j (log2 m + 1 <= log2 n stages,
    /// so relativeError() holds). `scratch` holds 2·m·kFftLanes doubles. With bitReversedOutput,
    /// X[k] goes to row rev(k) instead (for a product with a spectrum stored so, then
    /// transformBitReversed).
    void forwardPruned(const double* inRe, const double* inIm, const FftTile& small, double* outRe, double* outIm,
                       double* scratch, bool bitReversedOutput = false) const;
    /// Bound on ‖computed − exact‖₂ / ‖exact‖₂ of one transform of a sequence (Higham,
    /// "Accuracy and Stability of Numerical Algorithms", Thm 24.2: t·η / (1 − t·η), t = log2 n,
    /// η = μ + γ4·(√2 + μ), μ = the twiddle factors' error).
    double relativeError() const { return relativeError_; }
    /// The length and tables, as the SIMD kernels (search_kernels.hpp) read them.
    FftPlan plan() const;

private:
    int n_;
    std::vector<int> bitReversed_;
    std::vector<double> cos_, sin_;  // exp(−2πi·k/n) = cos_[k] + i·sin_[k], k < n/2
    double relativeError_;
};

}  // namespace ptm::detail
