// SPDX-License-Identifier: Apache-2.0
#include "search/fft.hpp"

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <numbers>
#include <utility>

#include "ptm/error.hpp"
#include "search/search_kernels.hpp"

namespace ptm::detail {

FftTile::FftTile(int n) : n_(n) {
    if (n < 1 || !std::has_single_bit(unsigned(n)))
        throw Error("internal: FFT length must be a power of two", {}, "search");
    const int bits = std::countr_zero(unsigned(n));
    bitReversed_.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
        int r = 0;
        for (int b = 0; b < bits; ++b) r |= ((i >> b) & 1) << (bits - 1 - b);
        bitReversed_[std::size_t(i)] = r;
    }
    for (int k = 0; k < n / 2; ++k) {
        const double a = 2.0 * std::numbers::pi * double(k) / double(n);
        cos_.push_back(std::cos(a));
        sin_.push_back(-std::sin(a));
    }
    // Twiddle error: the angle carries a few roundings (~2π·3u absolute), cos/sin add < 1 ulp;
    // 16u is a comfortable bound.
    const double u = DBL_EPSILON / 2, mu = 16 * u, gamma4 = 4 * u / (1 - 4 * u);
    const double eta = mu + gamma4 * (std::sqrt(2.0) + mu), t = double(bits);
    relativeError_ = t * eta / (1 - t * eta);
}

FftPlan FftTile::plan() const { return {n_, bitReversed_.data(), cos_.data(), sin_.data()}; }

void FftTile::transform(double* re, double* im, bool inverse) const {
    searchKernels().fftTransform(plan(), re, im, inverse);
}

void FftTile::transformBitReversed(double* re, double* im, bool inverse) const {
    searchKernels().fftStages(plan(), re, im, inverse);
}

void FftTile::bitReverse(double* re, double* im) const { searchKernels().fftBitReverse(plan(), re, im); }

void FftTile::forwardPruned(const double* inRe, const double* inIm, const FftTile& small, double* outRe, double* outIm,
                            double* scratch, bool bitReversedOutput) const {
    const int m = small.size(), r = n_ / m;
    if (m >= n_ || r * m != n_) throw Error("internal: pruned FFT length must divide the full length", {}, "search");
    searchKernels().fftForwardPruned(plan(), inRe, inIm, small.plan(), outRe, outIm, scratch, bitReversedOutput);
}

}  // namespace ptm::detail
