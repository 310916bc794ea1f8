// SPDX-License-Identifier: Apache-2.0
// Least-squares integration of normals into a relief (docs/materials.md, "Height").
//
// The unknowns are one height per pixel; every pair of 4-neighbours is an equation "the step
// between them equals the mean of their slopes", weighted. The normal equations are a weighted
// graph Laplacian. With unit weights that Laplacian is diagonalised by the DCT-II (real borders:
// Neumann conditions) or by the real Fourier basis (periodic borders), so it is solved exactly by
// two separable transforms. Masks and robust weights make the weights vary: then the unit-weight
// solve preconditions conjugate gradients, which converge in a few tens of iterations.

#include "ptm/height.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>

#include "ptm/error.hpp"

namespace ptm {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kMaxSlope = 10.0;
// Edges touching a pixel outside the mask: a weak pull towards a flat fill, so the system stays
// connected (one solution up to a constant) without those pixels' normals counting.
constexpr double kOutsideWeight = 1e-3;
// Each iteration costs two transforms (O(w·h·(w + h))): the caps bound the masked and robust solves.
constexpr int kMaxIterations = 100;
constexpr double kTolerance = 1e-5;  // relative residual norm that ends the iterations
constexpr int kRobustRounds = 3;
constexpr int kRobustIterations = 15;  // per round, warm-started from the previous round
constexpr int kMaxSide = 16384;        // the transforms are dense n x n matrices

// An orthonormal basis diagonalising the path (or cycle) Laplacian of n nodes, one vector per row,
// and the eigenvalue of each.
struct Basis {
    RowMatrix vectors;
    Eigen::VectorXd eigenvalues;
};

Basis pathBasis(int n, bool periodic) {
    Basis b{RowMatrix(n, n), Eigen::VectorXd(n)};
    const double pi = std::numbers::pi;
    if (!periodic) {  // DCT-II
        for (int k = 0; k < n; ++k) {
            const double s = std::sqrt((k == 0 ? 1.0 : 2.0) / n);
            for (int i = 0; i < n; ++i) b.vectors(k, i) = s * std::cos(pi * k * (i + 0.5) / n);
            b.eigenvalues(k) = 2 - 2 * std::cos(pi * k / n);
        }
        return b;
    }
    // Real Fourier basis: the constant, cos/sin pairs, and for even n the alternating vector.
    int row = 0;
    auto add = [&](int k, auto&& value, double scale) {
        for (int i = 0; i < n; ++i) b.vectors(row, i) = scale * value(i);
        b.eigenvalues(row++) = 2 - 2 * std::cos(2 * pi * k / n);
    };
    add(
        0, [](int) { return 1.0; }, std::sqrt(1.0 / n));
    for (int k = 1; 2 * k < n; ++k) {
        add(
            k, [&](int i) { return std::cos(2 * pi * k * i / n); }, std::sqrt(2.0 / n));
        add(
            k, [&](int i) { return std::sin(2 * pi * k * i / n); }, std::sqrt(2.0 / n));
    }
    if (n % 2 == 0)
        add(
            n / 2, [](int i) { return i % 2 ? -1.0 : 1.0; }, std::sqrt(1.0 / n));
    return b;
}

class Integrator {
public:
    Integrator(int width, int height, bool periodic)
        : w_(width),
          h_(height),
          periodic_(periodic),
          rows_(pathBasis(height, periodic)),
          cols_(pathBasis(width, periodic)) {
        // Short periodic sides stay consistent with the Fourier basis: a cycle of 2 pixels has its edge
        // twice (eigenvalue 4), a cycle of 1 a self-loop that cancels out (eigenvalue 0).
    }

    int width() const { return w_; }
    int height() const { return h_; }
    int hEdges() const { return periodic_ ? w_ : w_ - 1; }  // per row
    int vEdges() const { return periodic_ ? h_ : h_ - 1; }  // rows of vertical edges

    // Solves the unit-weight Laplacian: z with L z = r, zero mean (r must sum to zero).
    Eigen::VectorXd unitSolve(const Eigen::VectorXd& r) const {
        Eigen::Map<const RowMatrix> R(r.data(), h_, w_);
        RowMatrix spectrum = rows_.vectors * R * cols_.vectors.transpose();
        for (int k = 0; k < h_; ++k)
            for (int l = 0; l < w_; ++l) {
                const double lambda = rows_.eigenvalues(k) + cols_.eigenvalues(l);
                spectrum(k, l) = lambda > 1e-12 ? spectrum(k, l) / lambda : 0.0;
            }
        Eigen::VectorXd z(r.size());
        Eigen::Map<RowMatrix>(z.data(), h_, w_) = rows_.vectors.transpose() * spectrum * cols_.vectors;
        return z;
    }

    // Horizontal edge e = (y, x) joins (y, x) and (y, x+1 mod w); vertical edge (y, x) joins (y, x)
    // and (y+1 mod h, x). Weighted Laplacian times z.
    Eigen::VectorXd apply(const Eigen::VectorXd& z, const std::vector<double>& wh,
                          const std::vector<double>& wv) const {
        Eigen::VectorXd out = Eigen::VectorXd::Zero(z.size());
        forEachEdge(
            [&](std::size_t i, std::size_t j, double weight) {
                const double flux = weight * (z[j] - z[i]);
                out[i] -= flux;
                out[j] += flux;
            },
            wh, wv);
        return out;
    }

    // Calls f(i, j, weight[e]) for every horizontal then every vertical edge, in edge order.
    template <class F>
    void forEachEdge(F&& f, const std::vector<double>& wh, const std::vector<double>& wv) const {
        std::size_t e = 0;
        for (int y = 0; y < h_; ++y)
            for (int x = 0; x < hEdges(); ++x, ++e)
                f(std::size_t(y) * w_ + x, std::size_t(y) * w_ + (x + 1) % w_, wh[e]);
        e = 0;
        for (int y = 0; y < vEdges(); ++y)
            for (int x = 0; x < w_; ++x, ++e) f(std::size_t(y) * w_ + x, std::size_t((y + 1) % h_) * w_ + x, wv[e]);
    }

private:
    int w_, h_;
    bool periodic_;
    Basis rows_, cols_;
};

// Preconditioned conjugate gradients on the weighted Laplacian, from `z`.
void solveWeighted(const Integrator& in, const std::vector<double>& wh, const std::vector<double>& wv,
                   const Eigen::VectorXd& b, Eigen::VectorXd& z, int maxIterations, const Exec& exec, double progress0,
                   double progress1) {
    Eigen::VectorXd r = b - in.apply(z, wh, wv);
    const double bNorm = std::max(b.norm(), 1e-300);
    Eigen::VectorXd s = in.unitSolve(r), p = s;
    double rs = r.dot(s);
    for (int it = 0; it < maxIterations && r.norm() > kTolerance * bNorm; ++it) {
        if (exec.progress && !exec.progress(progress0 + (progress1 - progress0) * it / maxIterations))
            throw Cancelled();
        const Eigen::VectorXd ap = in.apply(p, wh, wv);
        const double pap = p.dot(ap);
        if (!(pap > 0)) break;
        const double alpha = rs / pap;
        z += alpha * p;
        r -= alpha * ap;
        s = in.unitSolve(r);
        const double rsNext = r.dot(s);
        p = s + (rsNext / rs) * p;
        rs = rsNext;
    }
}

double slopeOf(double component, double nz) {
    return std::clamp(-component / std::max(nz, 1e-6), -kMaxSlope, kMaxSlope);
}

}  // namespace

std::vector<float> integrateNormals(int width, int height, std::span<const float> normals, const HeightParams& params,
                                    const Exec& exec) {
    if (width < 1 || height < 1) throw Error("height: image size must be at least 1x1", {}, "size");
    if (width > kMaxSide || height > kMaxSide)
        throw Error("height: sides up to " + std::to_string(kMaxSide) + " pixels", {}, "size");
    const std::size_t n = std::size_t(width) * height;
    if (normals.size() != 3 * n) throw Error("height: normals must hold 3 floats per pixel", {}, "normals");
    if (!params.mask.empty() && params.mask.size() != n)
        throw Error("height: mask must hold one byte per pixel", {}, "mask");

    // Pixels used: in the mask, with a finite normal.
    std::vector<std::uint8_t> used(n);
    std::vector<double> sx(n, 0.0), sy(n, 0.0);
    std::size_t usedCount = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const float* v = &normals[3 * i];
        const bool finite = std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
        used[i] = finite && (params.mask.empty() || params.mask[i] != 0);
        if (!used[i]) continue;
        ++usedCount;
        sx[i] = slopeOf(v[0], v[2]);  // dz/dx, x right
        sy[i] = slopeOf(v[1], v[2]);  // dz/dy, y up
    }
    if (usedCount == 0) throw Error("height: the mask leaves no pixel with a usable normal", {}, "mask");

    const Integrator in(width, height, params.periodic);
    // Edge targets: the step along x is the mean of the two x slopes; a step down a row goes
    // against y, so it is minus the mean y slope.
    std::vector<double> gh(std::size_t(height) * in.hEdges()), gv(std::size_t(in.vEdges()) * width);
    std::vector<double> base_h(gh.size()), base_v(gv.size());
    {
        std::size_t e = 0;
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < in.hEdges(); ++x, ++e) {
                const std::size_t i = std::size_t(y) * width + x, j = std::size_t(y) * width + (x + 1) % width;
                const bool both = used[i] && used[j];
                gh[e] = both ? 0.5 * (sx[i] + sx[j]) : 0.0;
                base_h[e] = both ? 1.0 : kOutsideWeight;
            }
        e = 0;
        for (int y = 0; y < in.vEdges(); ++y)
            for (int x = 0; x < width; ++x, ++e) {
                const std::size_t i = std::size_t(y) * width + x, j = std::size_t((y + 1) % height) * width + x;
                const bool both = used[i] && used[j];
                gv[e] = both ? -0.5 * (sy[i] + sy[j]) : 0.0;
                base_v[e] = both ? 1.0 : kOutsideWeight;
            }
    }
    auto rightHandSide = [&](const std::vector<double>& wh, const std::vector<double>& wv) {
        Eigen::VectorXd b = Eigen::VectorXd::Zero(Eigen::Index(n));
        std::size_t eh = 0, ev = 0;
        // forEachEdge visits horizontal edges then vertical ones: the counters follow it.
        in.forEachEdge(
            [&](std::size_t i, std::size_t j, double weight) {
                const double g = eh < gh.size() ? gh[eh++] : gv[ev++];
                b[i] -= weight * g;
                b[j] += weight * g;
            },
            wh, wv);
        return b;
    };

    std::vector<double> wh = base_h, wv = base_v;
    Eigen::VectorXd z = in.unitSolve(rightHandSide(wh, wv));  // exact when every weight is 1
    const bool uniform = usedCount == n;
    if (!uniform)
        solveWeighted(in, wh, wv, rightHandSide(wh, wv), z, kMaxIterations, exec, 0.0, params.robust ? 0.3 : 1.0);

    if (params.robust) {
        // IRLS with Cauchy weights: an edge whose slope disagrees with the relief by c·sigma gets
        // weight 1/2, sigma the median absolute residual (scaled to a standard deviation).
        std::vector<double> residuals;
        for (int round = 0; round < kRobustRounds; ++round) {
            residuals.clear();
            std::size_t eh = 0, ev = 0;
            std::vector<double> all;
            in.forEachEdge(
                [&](std::size_t i, std::size_t j, double weight) {
                    const double g = eh < gh.size() ? gh[eh++] : gv[ev++];
                    const double r = std::abs(z[j] - z[i] - g);
                    all.push_back(r);
                    if (weight > kOutsideWeight) residuals.push_back(r);
                },
                base_h, base_v);
            if (residuals.empty()) break;
            std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
            const double sigma = std::max(1.4826 * residuals[residuals.size() / 2], 1e-4);
            const double c = 2.385 * sigma;  // Cauchy's 95 %-efficiency constant
            for (std::size_t e = 0; e < all.size(); ++e) {
                const double weight = 1.0 / (1.0 + (all[e] / c) * (all[e] / c));
                if (e < wh.size())
                    wh[e] = base_h[e] * weight;
                else
                    wv[e - wh.size()] = base_v[e - wh.size()] * weight;
            }
            solveWeighted(in, wh, wv, rightHandSide(wh, wv), z, kRobustIterations, exec,
                          0.3 + 0.7 * round / kRobustRounds, 0.3 + 0.7 * (round + 1) / kRobustRounds);
        }
    }

    double mean = 0;
    for (std::size_t i = 0; i < n; ++i) mean += used[i] ? z[Eigen::Index(i)] : 0.0;
    mean /= double(usedCount);
    std::vector<float> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = float(z[Eigen::Index(i)] - mean);
    if (exec.progress && !exec.progress(1.0)) throw Cancelled();
    return out;
}

double seamStepRatio(int width, int height, int channels, std::span<const float> values) {
    if (width < 1 || height < 1 || channels < 1 || values.size() != std::size_t(width) * height * channels)
        throw Error("seamStepRatio: values must hold width*height*channels floats", {}, "values");
    auto at = [&](int x, int y, int c) { return double(values[(std::size_t(y) * width + x) * channels + c]); };
    double ratio = 0;
    // Along x (the seam between the last and first column), then along y.
    for (int axis = 0; axis < 2; ++axis) {
        const int along = axis == 0 ? width : height, across = axis == 0 ? height : width;
        if (along < 3) continue;
        double inside = 0, seam = 0;
        for (int a = 0; a < across; ++a)
            for (int c = 0; c < channels; ++c) {
                auto v = [&](int k) { return axis == 0 ? at(k, a, c) : at(a, k, c); };
                for (int k = 0; k + 1 < along; ++k) inside += std::abs(v(k + 1) - v(k));
                seam += std::abs(v(0) - v(along - 1));
            }
        inside /= double(along - 1);
        ratio = std::max(ratio, inside > 0 ? seam / inside : (seam > 0 ? 1e9 : 1.0));
    }
    return ratio;
}

std::vector<std::uint8_t> encodeHeightPly(int width, int height, std::span<const float> heights, int step,
                                          std::span<const std::uint8_t> mask) {
    if (width < 1 || height < 1 || heights.size() != std::size_t(width) * height)
        throw Error("PLY mesh: heights must hold width*height floats", {}, "heights");
    if (!mask.empty() && mask.size() != heights.size())
        throw Error("PLY mesh: mask must hold one byte per pixel", {}, "mask");
    if (step < 1) throw Error("PLY mesh: --step must be at least 1", {}, "step");
    auto samples = [step](int n) {
        std::vector<int> s;
        for (int i = 0; i < n; i += step) s.push_back(i);
        if (s.back() != n - 1) s.push_back(n - 1);
        return s;
    };
    const std::vector<int> xs = samples(width), ys = samples(height);
    const std::size_t cols = xs.size(), rows = ys.size();
    auto inside = [&](std::size_t r, std::size_t c) {
        return mask.empty() || mask[std::size_t(ys[r]) * width + xs[c]] != 0;
    };
    std::vector<std::uint32_t> faces;
    for (std::size_t r = 0; r + 1 < rows; ++r)
        for (std::size_t c = 0; c + 1 < cols; ++c) {
            if (!(inside(r, c) && inside(r, c + 1) && inside(r + 1, c) && inside(r + 1, c + 1))) continue;
            const auto v00 = std::uint32_t(r * cols + c), v01 = v00 + 1, v10 = std::uint32_t(v00 + cols), v11 = v10 + 1;
            // Counter-clockwise seen from +z (y up: row r+1 is below row r).
            faces.insert(faces.end(), {v00, v10, v11, v00, v11, v01});
        }
    const std::string header =
        "ply\nformat binary_little_endian 1.0\ncomment ptmkit relief, pixel units\n"
        "element vertex " +
        std::to_string(rows * cols) +
        "\nproperty float x\nproperty float y\nproperty float z\n"
        "element face " +
        std::to_string(faces.size() / 3) + "\nproperty list uchar int vertex_indices\nend_header\n";
    std::vector<std::uint8_t> out(header.begin(), header.end());
    out.reserve(out.size() + rows * cols * 12 + faces.size() / 3 * 13);
    auto put = [&out](const void* p, std::size_t size) {  // little-endian hosts (checked below)
        const auto* b = static_cast<const std::uint8_t*>(p);
        out.insert(out.end(), b, b + size);
    };
    static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
    for (std::size_t r = 0; r < rows; ++r)
        for (std::size_t c = 0; c < cols; ++c) {
            const float v[3] = {float(xs[c]), float(height - 1 - ys[r]), heights[std::size_t(ys[r]) * width + xs[c]]};
            put(v, sizeof v);
        }
    for (std::size_t f = 0; f < faces.size(); f += 3) {
        const std::uint8_t count = 3;
        put(&count, 1);
        const std::int32_t idx[3] = {std::int32_t(faces[f]), std::int32_t(faces[f + 1]), std::int32_t(faces[f + 2])};
        put(idx, sizeof idx);
    }
    return out;
}

}  // namespace ptm
