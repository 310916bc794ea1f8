// SPDX-License-Identifier: Apache-2.0
#pragma once
// An HSH implementation written for the tests from the format's description, sharing no code
// with the library: the .rti parsed from its bytes and the basis written out from the spherical
// coordinates. The HSH fitting tests judge the files the library writes with it.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ptm/model.hpp"

namespace ptm::test {

struct File {
    int width = 0, height = 0, bands = 0, terms = 0;
    std::vector<float> scale, bias;
    std::vector<std::uint8_t> bytes;  // per pixel (rows top first), per band, per term

    double value(int x, int y, int band, int term) const {
        const std::size_t k = ((std::size_t(y) * width + x) * bands + band) * terms + term;
        return bytes[k] / 255.0 * scale[std::size_t(term)] + bias[std::size_t(term)];
    }
};

inline File read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t pos = 0;
    auto line = [&] {
        const std::size_t end = all.find('\n', pos);
        if (end == std::string::npos) throw std::runtime_error("rti header ends early");
        std::string l = all.substr(pos, end - pos);
        pos = end + 1;
        return l;
    };
    std::string l = line();
    while (!l.empty() && l[0] == '#') l = line();
    if (std::stoi(l) != 3) throw std::runtime_error("not an HSH rti");
    File f;
    std::istringstream(line()) >> f.width >> f.height >> f.bands;
    int basisType = 0, element = 0;
    std::istringstream(line()) >> f.terms >> basisType >> element;
    if (element != 1) throw std::runtime_error("element size");
    f.scale.resize(std::size_t(f.terms)), f.bias.resize(std::size_t(f.terms));
    std::memcpy(f.scale.data(), all.data() + pos, 4 * std::size_t(f.terms));
    std::memcpy(f.bias.data(), all.data() + pos + 4 * std::size_t(f.terms), 4 * std::size_t(f.terms));
    pos += 8 * std::size_t(f.terms);
    const std::size_t n = std::size_t(f.width) * f.height * f.bands * f.terms;
    if (all.size() - pos != n) throw std::runtime_error("rti payload has the wrong size");
    f.bytes.assign(all.begin() + std::ptrdiff_t(pos), all.end());
    return f;
}

/// H0..H8 at light l (unit, z ≥ 0): θ from the zenith, φ the azimuth.
inline std::vector<double> basis(ptm::Vec3 l) {
    const double pi = 3.14159265358979323846;
    const double len = std::sqrt(double(l.x) * l.x + double(l.y) * l.y + double(l.z) * l.z);
    const double theta = std::acos(std::min(1.0, std::max(0.0, l.z / len))), phi = std::atan2(double(l.y), double(l.x));
    const double ct = std::cos(theta), r = std::sqrt(ct - ct * ct);
    return {1 / std::sqrt(2 * pi),
            std::sqrt(6 / pi) * std::cos(phi) * r,
            std::sqrt(3 / (2 * pi)) * (2 * ct - 1),
            std::sqrt(6 / pi) * std::sin(phi) * r,
            std::sqrt(30 / pi) * std::cos(2 * phi) * (ct * ct - ct),
            std::sqrt(30 / pi) * std::cos(phi) * (2 * ct - 1) * r,
            std::sqrt(5 / (2 * pi)) * (6 * ct * ct - 6 * ct + 1),
            std::sqrt(30 / pi) * std::sin(phi) * (2 * ct - 1) * r,
            std::sqrt(30 / pi) * std::sin(2 * phi) * (ct * ct - ct)};
}

/// Band `band` of pixel (x, y) relit at l, clamped to [0, 1] as viewers show it.
inline double relight(const File& f, int x, int y, int band, const std::vector<double>& h) {
    double s = 0;
    for (int t = 0; t < f.terms; ++t) s += f.value(x, y, band, t) * h[std::size_t(t)];
    return std::min(1.0, std::max(0.0, s));
}

/// Least squares x minimising |A·x − b| through the normal equations (Gaussian elimination with
/// partial pivoting), A row-major rows × cols.
inline std::vector<double> leastSquares(const std::vector<double>& a, int rows, int cols,
                                        const std::vector<double>& b) {
    std::vector<double> m(std::size_t(cols) * (cols + 1), 0.0);
    for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) {
            for (int k = 0; k < cols; ++k)
                m[std::size_t(j) * (cols + 1) + k] += a[std::size_t(i) * cols + j] * a[std::size_t(i) * cols + k];
            m[std::size_t(j) * (cols + 1) + cols] += a[std::size_t(i) * cols + j] * b[std::size_t(i)];
        }
    for (int k = 0; k < cols; ++k) {
        int piv = k;
        for (int i = k + 1; i < cols; ++i)
            if (std::fabs(m[std::size_t(i) * (cols + 1) + k]) > std::fabs(m[std::size_t(piv) * (cols + 1) + k]))
                piv = i;
        for (int j = 0; j <= cols; ++j)
            std::swap(m[std::size_t(k) * (cols + 1) + j], m[std::size_t(piv) * (cols + 1) + j]);
        for (int i = 0; i < cols; ++i) {
            if (i == k) continue;
            const double f = m[std::size_t(i) * (cols + 1) + k] / m[std::size_t(k) * (cols + 1) + k];
            for (int j = k; j <= cols; ++j)
                m[std::size_t(i) * (cols + 1) + j] -= f * m[std::size_t(k) * (cols + 1) + j];
        }
    }
    std::vector<double> x(static_cast<std::size_t>(cols));
    for (int k = 0; k < cols; ++k)
        x[std::size_t(k)] = m[std::size_t(k) * (cols + 1) + cols] / m[std::size_t(k) * (cols + 1) + k];
    return x;
}

}  // namespace ptm::test
