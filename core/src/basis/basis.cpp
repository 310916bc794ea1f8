// SPDX-License-Identifier: Apache-2.0
#include "ptm/basis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "basis/split.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"

namespace ptm {
namespace {

using Mat6 = std::array<std::array<double, 6>, 6>;

// Gram-Schmidt order of the monomials: 1, lu, lv, lu·lv, lu², lv², given as exponents (p, q) of
// lu^p lv^q, and the PTM coefficient (a0..a5) that multiplies each.
constexpr int kExpU[6] = {0, 1, 0, 1, 2, 0};
constexpr int kExpV[6] = {0, 0, 1, 1, 0, 2};
constexpr int kPtmIndex[6] = {5, 3, 4, 2, 0, 1};

// ∫∫ lu^p lv^q over the domain, exactly. Odd powers vanish on both (symmetric) domains.
double moment(Basis basis, int p, int q) {
    if (p % 2 || q % 2) return 0.0;
    if (basis == Basis::Legendre) return (2.0 / (p + 1)) * (2.0 / (q + 1));
    // Unit disk: ∫∫ x^2i y^2j = 2 Γ(i+½) Γ(j+½) / ((2i+2j+2) Γ(i+j+1)).
    const double i = p / 2, j = q / 2;
    return 2.0 * std::tgamma(i + 0.5) * std::tgamma(j + 0.5) / ((2 * i + 2 * j + 2) * std::tgamma(i + j + 1));
}

// The transform b = U·a_ordered, with U = Lᵀ from the Cholesky factorisation G = L·Lᵀ of the
// Gram matrix of the ordered monomials: then aᵀGa = ‖Lᵀa‖², and since Lᵀ is upper triangular,
// the basis functions (L⁻¹·monomials) are exactly the Gram-Schmidt sequence.
struct Transform {
    Mat6 forward{};  // b = forward · a (a in PTM order a0..a5)
    Mat6 back{};     // a = back · b
};

Transform makeTransform(Basis basis) {
    double g[6][6];
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) g[r][c] = moment(basis, kExpU[r] + kExpU[c], kExpV[r] + kExpV[c]);
    double l[6][6] = {};
    for (int j = 0; j < 6; ++j) {
        double d = g[j][j];
        for (int k = 0; k < j; ++k) d -= l[j][k] * l[j][k];
        l[j][j] = std::sqrt(d);
        for (int i = j + 1; i < 6; ++i) {
            double s = g[i][j];
            for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
            l[i][j] = s / l[j][j];
        }
    }
    // Inverse of the upper-triangular U = Lᵀ by back substitution.
    double u[6][6] = {}, uinv[6][6] = {};
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) u[r][c] = l[c][r];
    for (int c = 0; c < 6; ++c) {
        for (int r = 5; r >= 0; --r) {
            double s = (r == c) ? 1.0 : 0.0;
            for (int k = r + 1; k < 6; ++k) s -= u[r][k] * uinv[k][c];
            uinv[r][c] = s / u[r][r];
        }
    }
    Transform t;
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) {
            t.forward[r][kPtmIndex[c]] = u[r][c];
            t.back[kPtmIndex[r]][c] = uinv[r][c];
        }
    return t;
}

const Transform& transform(Basis basis) {
    static const Transform legendre = makeTransform(Basis::Legendre);
    static const Transform disk = makeTransform(Basis::Disk);
    return basis == Basis::Legendre ? legendre : disk;
}

std::array<double, 6> mul(const Mat6& m, const std::array<double, 6>& v) {
    std::array<double, 6> out{};
    for (int r = 0; r < 6; ++r) {
        double s = 0;
        for (int c = 0; c < 6; ++c) s += m[r][c] * v[c];
        out[r] = s;
    }
    return out;
}

}  // namespace

const char* basisName(Basis b) { return b == Basis::Legendre ? "legendre" : "disk"; }

std::array<double, 6> toBasis(Basis basis, const std::array<double, 6>& a) { return mul(transform(basis).forward, a); }
std::array<double, 6> fromBasis(Basis basis, const std::array<double, 6>& b) { return mul(transform(basis).back, b); }
double basisDomainArea(Basis basis) { return basis == Basis::Legendre ? 4.0 : std::numbers::pi; }

FeatureImage::FeatureImage(int w, int h, int c) : width(w), height(h), channels(c) {
    if (w < 0 || h < 0 || c < 0) throw Error("negative feature image size", {}, "FeatureImage");
    data.assign(std::size_t(w) * std::size_t(h) * std::size_t(c), 0.0f);
}

Ptm canonicalSplit(const Ptm& ptm, const Exec& exec) {
    Ptm out = ptm;
    if (ptm.kind() != PtmFormat::Lrgb || ptm.empty()) return out;
    const std::size_t n = ptm.pixelCount();
    detail::parallelFor(std::int64_t(n), 1 << 14, Exec{exec.threads, {}}, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
            float a[6];
            for (int k = 0; k < 6; ++k) a[k] = ptm.plane(k)[i];
            const double mean = diskMean(a);
            if (!(mean >= kCanonicalMinMean) || !std::isfinite(mean)) continue;
            for (int k = 0; k < 6; ++k) out.plane(k)[i] = float(a[k] / mean);
            for (int c = 0; c < 3; ++c) out.plane(6 + c)[i] = float(ptm.plane(6 + c)[i] * mean);
        }
    });
    return out;
}

Ptm boundedSplit(Ptm ptm, const Exec& exec) {
    if (ptm.kind() != PtmFormat::Lrgb || ptm.empty()) return ptm;
    detail::parallelFor(std::int64_t(ptm.pixelCount()), 1 << 14, Exec{exec.threads, {}},
                        [&](std::int64_t b, std::int64_t e) {
                            for (std::int64_t i = b; i < e; ++i) {
                                const float top = detail::colourPeak(ptm, std::size_t(i));
                                if (top > 0.0f && std::isfinite(top))
                                    detail::splitAtColourPeak(ptm, std::size_t(i), top);
                            }
                        });
    return ptm;
}

int featureChannels(PtmFormat kind, const FeatureParams& options) {
    return (kind == PtmFormat::Rgb || options.space == FeatureSpace::Appearance) ? 18 : 9;
}

FeatureImage toFeatures(const Ptm& input, const FeatureParams& options, const Exec& exec) {
    if (input.empty()) throw Error("empty PTM", {}, "features");
    if (!(options.colourWeight >= 0) || !std::isfinite(options.colourWeight))
        throw Error("colour weight must be a finite number >= 0, got " + std::to_string(options.colourWeight), {},
                    "colourWeight");
    const Ptm ptm = options.canonical ? canonicalSplit(input, exec) : input;
    const int channels = featureChannels(ptm.kind(), options);
    FeatureImage f(ptm.width(), ptm.height(), channels);
    const Transform* t = options.space == FeatureSpace::Raw ? nullptr : &transform(options.basis);
    const float colourScale = float(std::sqrt(options.colourWeight * basisDomainArea(options.basis)));
    const int functions = ptm.kind() == PtmFormat::Rgb ? 3 : 1;
    const std::size_t n = ptm.pixelCount();
    detail::parallelFor(std::int64_t(n), 1 << 14, Exec{exec.threads, {}}, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
            for (int fn = 0; fn < functions; ++fn) {
                std::array<double, 6> a;
                for (int k = 0; k < 6; ++k) a[k] = ptm.plane(6 * fn + k)[i];
                const std::array<double, 6> v = t ? mul(t->forward, a) : a;
                if (ptm.kind() == PtmFormat::Lrgb && options.space == FeatureSpace::Appearance) {
                    for (int c = 0; c < 3; ++c) {
                        const double rgb = ptm.plane(6 + c)[i];
                        for (int k = 0; k < 6; ++k) f.plane(6 * c + k)[i] = float(v[k] * rgb);
                    }
                } else {
                    for (int k = 0; k < 6; ++k) f.plane(6 * fn + k)[i] = float(v[k]);
                }
            }
            if (channels == 9)
                for (int c = 0; c < 3; ++c) f.plane(6 + c)[i] = ptm.plane(6 + c)[i] * colourScale;
        }
    });
    return f;
}

Ptm fromFeatures(const FeatureImage& f, PtmFormat kind, const FeatureParams& options, const Exec& exec) {
    if (kind == PtmFormat::Lrgb && options.space == FeatureSpace::Appearance)
        throw Error("the appearance space of an LRGB PTM cannot be converted back to LRGB coefficients", {},
                    "features");
    if (f.channels != featureChannels(kind, options))
        throw Error("feature image has " + std::to_string(f.channels) + " channels, expected " +
                        std::to_string(featureChannels(kind, options)),
                    {}, "features");
    Ptm ptm(f.width, f.height, kind);
    const Transform* t = options.space == FeatureSpace::Raw ? nullptr : &transform(options.basis);
    const double colourScale = std::sqrt(options.colourWeight * basisDomainArea(options.basis));
    if (kind == PtmFormat::Lrgb && !(colourScale > 0))
        throw Error("colour weight 0 loses the colour: features cannot be converted back", {}, "colourWeight");
    const int functions = kind == PtmFormat::Rgb ? 3 : 1;
    detail::parallelFor(std::int64_t(ptm.pixelCount()), 1 << 14, Exec{exec.threads, {}},
                        [&](std::int64_t b, std::int64_t e) {
                            for (std::int64_t i = b; i < e; ++i) {
                                for (int fn = 0; fn < functions; ++fn) {
                                    std::array<double, 6> v;
                                    for (int k = 0; k < 6; ++k) v[k] = f.plane(6 * fn + k)[i];
                                    const std::array<double, 6> a = t ? mul(t->back, v) : v;
                                    for (int k = 0; k < 6; ++k) ptm.plane(6 * fn + k)[i] = float(a[k]);
                                }
                                if (kind == PtmFormat::Lrgb)
                                    for (int c = 0; c < 3; ++c)
                                        ptm.plane(6 + c)[i] = float(f.plane(6 + c)[i] / colourScale);
                            }
                        });
    return ptm;
}

}  // namespace ptm
