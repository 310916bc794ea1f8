// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by the web suites: image comparison and small folder edits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ptm/image.hpp"

namespace ptm::test {

inline int maxDifference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    int m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(int(a[i]) - int(b[i])));
    return m;
}

inline double psnr(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) sum += double(int(a[i]) - int(b[i])) * (int(a[i]) - int(b[i]));
    const double mse = sum / double(a.size());
    return mse == 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

inline std::string readFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// 16 light directions (x, y) over the hemisphere: 4 elevations x 4 azimuths.
inline std::vector<std::pair<double, double>> sixteenLights() {
    std::vector<std::pair<double, double>> out;
    for (int e = 0; e < 4; ++e)
        for (int a = 0; a < 4; ++a) {
            const double r = 0.15 + 0.22 * e, phi = 0.4 + a * 1.5708 + e * 0.3;
            out.push_back({r * std::cos(phi), r * std::sin(phi)});
        }
    return out;
}

inline ptm::Vec3 lightOf(double x, double y) {
    return {float(x), float(y), float(std::sqrt(std::max(0.0, 1 - x * x - y * y)))};
}

}  // namespace ptm::test
