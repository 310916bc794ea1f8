// SPDX-License-Identifier: Apache-2.0
// Light-set validation, the design matrix and its pseudo-inverse, sample conversion and the
// per-pixel LRGB solve.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "fit/fit_detail.hpp"
#include "ptm/error.hpp"

namespace ptm {
namespace detail {
using Mat6 = std::array<std::array<double, 6>, 6>;
Mat6 gramOf(std::span<const Vec3> lights);
std::array<double, 6> symmetricEigenvalues(Mat6 m);
Mat6 inverseSpd(const Mat6& g);
}  // namespace detail

namespace {
std::string lightName(std::size_t i, const Vec3& l) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "light %zu (%.4g, %.4g, %.4g)", i, double(l.x), double(l.y), double(l.z));
    return buf;
}
}  // namespace

std::vector<Vec3> checkLights(std::span<const Vec3> lights) {
    const std::size_t n = lights.size();
    if (n < 6) throw Error("a PTM needs at least 6 light directions, got " + std::to_string(n), {}, "lights");
    std::vector<Vec3> out(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& l = lights[i];
        if (!std::isfinite(l.x) || !std::isfinite(l.y) || !std::isfinite(l.z) || (l.x == 0 && l.y == 0 && l.z == 0))
            throw Error(lightName(i, l) + " is zero or not finite", {}, "lights");
        out[i] = normalized(l);
        if (!(out[i].z > 0.0f)) throw Error(lightName(i, l) + " is not above the surface (z <= 0)", {}, "lights");
    }
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
            const double d =
                std::fabs(out[i].x - out[j].x) + std::fabs(out[i].y - out[j].y) + std::fabs(out[i].z - out[j].z);
            if (d < 1e-5)
                throw Error(
                    "lights " + std::to_string(i) + " and " + std::to_string(j) + " are the same direction (duplicate)",
                    {}, "lights");
        }
    // Collinear projections: the (lu, lv) scatter has no spread across some line.
    double mu = 0, mv = 0;
    for (const auto& l : out) mu += l.x, mv += l.y;
    mu /= double(n), mv /= double(n);
    double suu = 0, svv = 0, suv = 0;
    for (const auto& l : out)
        suu += (l.x - mu) * (l.x - mu), svv += (l.y - mv) * (l.y - mv), suv += (l.x - mu) * (l.y - mv);
    const double tr = suu + svv, det = suu * svv - suv * suv;
    const double minEig = tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det));
    if (minEig < 1e-8 * double(n))
        throw Error("the " + std::to_string(n) +
                        " lights lie on one line in (lu, lv): the biquadratic is undetermined across it",
                    {}, "lights");
    // cond(A) = sqrt(cond(AᵀA)).
    const auto ev = detail::symmetricEigenvalues(detail::gramOf(out));
    const double lo = *std::min_element(ev.begin(), ev.end()), hi = *std::max_element(ev.begin(), ev.end());
    const double cond = lo > 0 ? std::sqrt(hi / lo) : INFINITY;
    if (cond > 1e5) {
        double rmin = INFINITY, rmax = 0;
        for (const auto& l : out) {
            const double r2 = double(l.x) * l.x + double(l.y) * l.y;
            rmin = std::min(rmin, r2), rmax = std::max(rmax, r2);
        }
        if (rmax - rmin < 1e-6)
            throw Error("all " + std::to_string(n) +
                            " lights have the same elevation (one ring): lu²+lv² is constant, so a0+a1 and a5 "
                            "cannot be told apart; add lights at another elevation",
                        {}, "lights");
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "the lights are degenerate (they lie on one conic in (lu, lv)): design matrix condition "
                      "number %.3g > 1e5",
                      cond);
        throw Error(buf, {}, "lights");
    }
    return out;
}

namespace detail {

Mat6 gramOf(std::span<const Vec3> lights) {
    Mat6 g{};
    for (const auto& l : lights) {
        const auto r = designRow(l);
        for (int a = 0; a < 6; ++a)
            for (int b = 0; b < 6; ++b) g[a][b] += r[a] * r[b];
    }
    return g;
}

// Cyclic Jacobi rotations: plenty for a 6×6 matrix evaluated once per light set.
std::array<double, 6> symmetricEigenvalues(Mat6 m) {
    for (int sweep = 0; sweep < 50; ++sweep) {
        double off = 0, diag = 0;
        for (int i = 0; i < 6; ++i) {
            diag += m[i][i] * m[i][i];
            for (int j = i + 1; j < 6; ++j) off += m[i][j] * m[i][j];
        }
        if (off <= 1e-30 * diag) break;
        for (int p = 0; p < 6; ++p)
            for (int q = p + 1; q < 6; ++q) {
                if (m[p][q] == 0) continue;
                const double theta = (m[q][q] - m[p][p]) / (2 * m[p][q]);
                const double t = (theta >= 0 ? 1 : -1) / (std::fabs(theta) + std::sqrt(theta * theta + 1));
                const double c = 1 / std::sqrt(t * t + 1), s = t * c;
                for (int k = 0; k < 6; ++k) {  // columns p, q
                    const double kp = m[k][p], kq = m[k][q];
                    m[k][p] = c * kp - s * kq, m[k][q] = s * kp + c * kq;
                }
                for (int k = 0; k < 6; ++k) {  // rows p, q
                    const double pk = m[p][k], qk = m[q][k];
                    m[p][k] = c * pk - s * qk, m[q][k] = s * pk + c * qk;
                }
            }
    }
    std::array<double, 6> ev{};
    for (int i = 0; i < 6; ++i) ev[i] = m[i][i];
    return ev;
}

// Inverse of a symmetric positive definite 6×6 matrix by Gauss-Jordan with partial pivoting.
Mat6 inverseSpd(const Mat6& g) {
    double a[6][12] = {};
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) a[i][j] = g[i][j];
        a[i][6 + i] = 1;
    }
    for (int c = 0; c < 6; ++c) {
        int piv = c;
        for (int r = c + 1; r < 6; ++r)
            if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
        if (a[piv][c] == 0) throw Error("singular design matrix", {}, "lights");
        for (int j = 0; j < 12; ++j) std::swap(a[c][j], a[piv][j]);
        const double inv = 1 / a[c][c];
        for (int j = 0; j < 12; ++j) a[c][j] *= inv;
        for (int r = 0; r < 6; ++r)
            if (r != c) {
                const double f = a[r][c];
                for (int j = 0; j < 12; ++j) a[r][j] -= f * a[c][j];
            }
    }
    Mat6 out{};
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) out[i][j] = a[i][6 + j];
    return out;
}

bool cholesky6(const double* g, float* r, double relTol) {
    double d[6][6];
    double maxDiag = 0;
    for (int i = 0; i < 6; ++i) maxDiag = std::max(maxDiag, g[i * 6 + i]);
    bool ok = maxDiag > 0;
    for (int i = 0; i < 6 && ok; ++i) {
        for (int j = i; j < 6; ++j) {
            double s = g[i * 6 + j];
            for (int k = 0; k < i; ++k) s -= d[k][i] * d[k][j];
            if (j == i) {
                if (s <= relTol * maxDiag) {
                    ok = false;
                    break;
                }
                d[i][i] = std::sqrt(s);
            } else {
                d[i][j] = s / d[i][i];
            }
        }
    }
    if (!ok) return false;
    for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) r[packedIndex(i, j)] = float(d[i][j]);
    return true;
}

Design makeDesign(std::span<const Vec3> lights) {
    Design d;
    d.n = int(lights.size());
    for (int i = 0; i < d.n; ++i) {
        d.rows.push_back(designRow(lights[std::size_t(i)]));
        for (int k = 0; k < 6; ++k) d.meanRow[k] += d.rows.back()[k] / d.n;
    }
    const Mat6 g = gramOf(lights);
    // Normal equations in double: checkLights bounds cond(A) by 1e5, so cond(AᵀA) <= 1e10 and
    // the pseudo-inverse keeps ~6 significant digits more than the float arithmetic needs.
    const Mat6 ginv = inverseSpd(g);
    auto p = [&](int k, int i) {
        double s = 0;
        for (int j = 0; j < 6; ++j) s += ginv[k][j] * d.rows[std::size_t(i)][j];
        return s;
    };
    d.pinv.resize(std::size_t(6) * d.n);
    for (int k = 0; k < 6; ++k)
        for (int i = 0; i < d.n; ++i) d.pinv[std::size_t(k) * d.n + i] = p(k, i);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) d.gram[i * 6 + j] = g[i][j];
    if (!cholesky6(d.gram.data(), d.cholesky.data(), 1e-14))
        throw Error("the light directions do not determine a biquadratic (singular design matrix)", {}, "lights");
    d.hat.resize(std::size_t(d.n));
    for (int i = 0; i < d.n; ++i) {
        double h = 0;
        for (int k = 0; k < 6; ++k) h += d.rows[std::size_t(i)][k] * p(k, i);
        d.hat[std::size_t(i)] = h;
    }
    return d;
}

SampleConverter::SampleConverter(SampleType type, bool linearize)
    : type_(type),
      linearize_(linearize),
      rawScale_(type == SampleType::U8    ? 1.0f / 255.0f
                : type == SampleType::U16 ? 1.0f / 65535.0f
                                          : 1.0f) {
    if (type != SampleType::F32 && linearize) {
        const int n = type == SampleType::U8 ? 256 : 65536;
        lut_.resize(std::size_t(n));
        for (int i = 0; i < n; ++i) lut_[std::size_t(i)] = srgbToLinear(float(i) * rawScale_);
    }
}

namespace {
template <typename T, typename F>
void loadTyped(const T* src, int channels, bool bgr, int count, float* const* dst, F&& convert) {
    if (channels == 1) {
        for (int x = 0; x < count; ++x) dst[0][x] = convert(src[x]);
        return;
    }
    float* r = dst[bgr ? 2 : 0];
    float* g = dst[1];
    float* b = dst[bgr ? 0 : 2];
    for (int x = 0; x < count; ++x) {
        r[x] = convert(src[3 * x]);
        g[x] = convert(src[3 * x + 1]);
        b[x] = convert(src[3 * x + 2]);
    }
}
}  // namespace

void SampleConverter::load(const ImageView& v, int y, int x0, int count, float* const* dst, bool scaled) const {
    const auto* row = static_cast<const std::uint8_t*>(v.data) + std::ptrdiff_t(y) * v.stride();
    const bool bgr = v.order == ChannelOrder::Bgr;
    const std::size_t off = std::size_t(x0) * std::size_t(v.channels);
    const float* lut = lut_.data();
    const float scale = scaled ? rawScale_ : 1.0f;
    switch (type_) {
        case SampleType::U8: {
            const auto* s = row + off;
            if (lut)
                loadTyped(s, v.channels, bgr, count, dst, [lut](std::uint8_t b) { return lut[b]; });
            else
                loadTyped(s, v.channels, bgr, count, dst, [scale](std::uint8_t b) { return float(b) * scale; });
            break;
        }
        case SampleType::U16: {
            const auto* s = reinterpret_cast<const std::uint16_t*>(row) + off;
            if (lut)
                loadTyped(s, v.channels, bgr, count, dst, [lut](std::uint16_t b) { return lut[b]; });
            else
                loadTyped(s, v.channels, bgr, count, dst, [scale](std::uint16_t b) { return float(b) * scale; });
            break;
        }
        case SampleType::F32: {
            const auto* s = reinterpret_cast<const float*>(row) + off;
            if (linearize_)
                loadTyped(s, v.channels, bgr, count, dst,
                          [](float f) { return srgbToLinear(std::clamp(f, 0.0f, 1.0f)); });
            else
                loadTyped(s, v.channels, bgr, count, dst, [](float f) { return f; });
            break;
        }
    }
}

void lrgbPixel(const float* r, const float* meanRow, const float f[3][6], float out[9]) {
    lrgbSolve<float>(r, meanRow, f, out);
}

void checkView(const ImageView& v, int width, int rows, const std::string& what) {
    if (!v.data) throw Error(what + ": no pixel data");
    if (v.channels != 1 && v.channels != 3)
        throw Error(what + ": " + std::to_string(v.channels) + " channels (1 or 3 supported)");
    if (v.width != width || v.height != rows)
        throw Error(what + ": size " + std::to_string(v.width) + "x" + std::to_string(v.height) + ", expected " +
                    std::to_string(width) + "x" + std::to_string(rows));
    const std::ptrdiff_t packedRow = std::ptrdiff_t(v.width) * v.channels * std::ptrdiff_t(v.sampleBytes());
    if (v.rowStride != 0 && v.rowStride < packedRow)
        throw Error(what + ": row stride " + std::to_string(v.rowStride) + " bytes is shorter than a row (" +
                    std::to_string(packedRow) + ")");
}

}  // namespace detail

double regionMean(const ImageView& image, const Rect& region, bool linearize) {
    if (region.width <= 0 || region.height <= 0 || region.x < 0 || region.y < 0 ||
        region.x + region.width > image.width || region.y + region.height > image.height)
        throw Error("reference region " + std::to_string(region.width) + "x" + std::to_string(region.height) + "+" +
                        std::to_string(region.x) + "+" + std::to_string(region.y) + " is outside the " +
                        std::to_string(image.width) + "x" + std::to_string(image.height) + " image",
                    {}, "white patch");
    detail::SampleConverter conv(image.type, linearize);
    std::vector<float> buf(std::size_t(region.width) * 3);
    float* dst[3] = {buf.data(), buf.data() + region.width, buf.data() + 2 * region.width};
    double sum = 0;
    for (int y = region.y; y < region.y + region.height; ++y) {
        conv.load(image, y, region.x, region.width, dst, true);
        for (int c = 0; c < image.channels; ++c)
            for (int x = 0; x < region.width; ++x) sum += dst[c][x];
    }
    return sum / (double(region.width) * region.height * image.channels);
}

std::vector<float> gainsFromMeans(std::span<const double> means, std::span<const Vec3> lights) {
    if (means.size() != lights.size())
        throw Error(std::to_string(means.size()) + " patch means for " + std::to_string(lights.size()) + " lights", {},
                    "white patch");
    std::vector<double> e;
    double ref = 0;
    for (std::size_t i = 0; i < means.size(); ++i) {
        const Vec3 l = normalized(lights[i]);
        if (!(means[i] > 1e-6) || !(l.z > 0))
            throw Error("the reference region is black in image " + std::to_string(i), {}, "white patch");
        e.push_back(means[i] / l.z);
        ref += e.back() / double(means.size());
    }
    std::vector<float> g;
    for (double v : e) g.push_back(float(ref / v));
    return g;
}

}  // namespace ptm
