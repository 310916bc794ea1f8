// SPDX-License-Identifier: Apache-2.0
#pragma once
// An independent reference of what OpenLIME shows for a web RTI folder, written from its
// ShaderRTI.js (light weights per type, the colourspaces' render functions) and LayerRTI.js
// (setLight: the disc clamp). It reads the folder itself (a few fields of info.json by plain
// text search, the plane JPEGs with libjpeg), so it shares no code with the core's reader.

#include <jpeglib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace ptm::test {

struct ReferenceFolder {
    int width = 0, height = 0, nplanes = 0, resolution = 0, ny0 = 0;
    std::string type, colorspace;
    std::vector<double> scale, bias, range, lights, basis;  // basis as OpenLIME dequantises it
    std::vector<std::vector<std::uint8_t>> jpegs;           // RGB bytes per plane image
};

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The text after "key": (first occurrence).
inline std::size_t valueAt(const std::string& s, const std::string& key) {
    const std::size_t k = s.find("\"" + key + "\"");
    if (k == std::string::npos) return std::string::npos;
    return s.find(':', k) + 1;
}
inline double numberOf(const std::string& s, const std::string& key, double fallback = 0) {
    const std::size_t at = valueAt(s, key);
    return at == std::string::npos ? fallback : std::strtod(s.c_str() + at, nullptr);
}
inline std::string stringOf(const std::string& s, const std::string& key) {
    const std::size_t at = s.find('"', valueAt(s, key));
    return s.substr(at + 1, s.find('"', at + 1) - at - 1);
}
inline std::vector<double> arrayOf(const std::string& s, const std::string& key) {
    std::vector<double> out;
    const std::size_t at = valueAt(s, key);
    if (at == std::string::npos) return out;
    std::size_t i = s.find('[', at) + 1;
    const std::size_t end = s.find(']', i);
    while (i < end) {
        char* e = nullptr;
        const double v = std::strtod(s.c_str() + i, &e);
        if (e == s.c_str() + i) break;
        out.push_back(v);
        i = std::size_t(e - s.c_str());
        while (i < end && (s[i] == ',' || s[i] == ' ' || s[i] == '\n')) ++i;
    }
    return out;
}

inline std::vector<std::uint8_t> decodeJpeg(const std::filesystem::path& p, int& w, int& h) {
    const std::string bytes = slurp(p);
    jpeg_decompress_struct cinfo;
    jpeg_error_mgr jerr;
    cinfo.err = jpeg_std_error(&jerr);
    jpeg_create_decompress(&cinfo);
    jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()),
                 static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&cinfo, TRUE);
    cinfo.out_color_space = JCS_RGB;
    jpeg_start_decompress(&cinfo);
    w = int(cinfo.output_width);
    h = int(cinfo.output_height);
    std::vector<std::uint8_t> out(std::size_t(w) * h * 3);
    while (cinfo.output_scanline < cinfo.output_height) {
        JSAMPROW row = out.data() + std::size_t(cinfo.output_scanline) * w * 3;
        jpeg_read_scanlines(&cinfo, &row, 1);
    }
    jpeg_finish_decompress(&cinfo);
    jpeg_destroy_decompress(&cinfo);
    return out;
}

/// A folder in the image layout (plane_N.jpg).
inline ReferenceFolder loadReference(const std::filesystem::path& dir) {
    ReferenceFolder f;
    const std::string info = slurp(dir / "info.json");
    f.width = int(numberOf(info, "width"));
    f.height = int(numberOf(info, "height"));
    f.type = stringOf(info, "type");
    f.colorspace = stringOf(info, "colorspace");
    f.lights = arrayOf(info, "lights");
    f.resolution = int(numberOf(info, "resolution"));
    if (f.colorspace == "mycc") {
        const std::vector<double> ycc = arrayOf(info, "yccplanes");
        f.nplanes = int(ycc[0] + ycc[1] + ycc[2]);
        f.ny0 = int(ycc[0]);
    } else {
        f.nplanes = int(numberOf(info, "nplanes"));
    }
    f.scale = arrayOf(info, "scale");
    f.bias = arrayOf(info, "bias");
    f.range = arrayOf(info, "range");
    const std::vector<double> raw = arrayOf(info, "basis");
    const int dims = f.type == "rbf" ? int(f.lights.size() / 3) : f.resolution * f.resolution;
    for (std::size_t o = 0; o < raw.size(); ++o) {
        const std::size_t plane = o / (std::size_t(dims) * 3);
        f.basis.push_back(plane == 0 ? raw[o] / 255 : (raw[o] - 127) / f.range[plane - 1]);
    }
    for (int j = 0; j * 3 < f.nplanes; ++j) {
        int w = 0, h = 0;
        f.jpegs.push_back(decodeJpeg(dir / ("plane_" + std::to_string(j) + ".jpg"), w, h));
        if (w != f.width || h != f.height) throw std::runtime_error("reference: plane size");
    }
    return f;
}

// lightWeights(light): (nplanes + 1) * 3 floats, as the shader's base uniform.
inline std::vector<double> referenceWeights(const ReferenceFolder& f, const double v[3]) {
    std::vector<double> base(std::size_t(f.nplanes + 1) * 3, 0.0);
    auto fill = [&](const std::vector<double>& b) {
        for (std::size_t i = 0; i < b.size() && 3 * i + 2 < base.size(); ++i)
            base[3 * i] = base[3 * i + 1] = base[3 * i + 2] = b[i];
    };
    const double PI = 3.1415;
    if (f.type == "ptm") {
        fill({1.0, v[0], v[1], v[0] * v[0], v[0] * v[1], v[1] * v[1]});
    } else if (f.type == "hsh") {
        double phi = std::atan2(v[1], v[0]);
        if (phi < 0) phi = 2 * PI + phi;
        const double theta = std::min(std::acos(v[2]), PI / 2 - 0.15);
        const double cosP = std::cos(phi), cosT = std::cos(theta), cosT2 = cosT * cosT;
        fill({1.0 / std::sqrt(2 * PI), std::sqrt(6 / PI) * (cosP * std::sqrt(cosT - cosT2)),
              std::sqrt(3 / (2 * PI)) * (-1 + 2 * cosT), std::sqrt(6 / PI) * (std::sqrt(cosT - cosT2) * std::sin(phi)),
              std::sqrt(30 / PI) * (std::cos(2 * phi) * (-cosT + cosT2)),
              std::sqrt(30 / PI) * (cosP * (-1 + 2 * cosT) * std::sqrt(cosT - cosT2)),
              std::sqrt(5 / (2 * PI)) * (1 - 6 * cosT + 6 * cosT2),
              std::sqrt(30 / PI) * ((-1 + 2 * cosT) * std::sqrt(cosT - cosT2) * std::sin(phi)),
              std::sqrt(30 / PI) * ((-cosT + cosT2) * std::sin(2 * phi))});
    } else if (f.type == "sh") {
        const double A = 0.5 * std::sqrt(3.0 / PI), B = 0.5 * std::sqrt(15 / PI);
        fill({0.5 / std::sqrt(PI), A * v[0], A * v[2], A * v[1], B * v[0] * v[1], B * v[0] * v[2],
              0.5 * std::sqrt(5 / PI) * (3 * v[2] * v[2] - 1), B * v[1] * v[2], 0.5 * B * (v[1] * v[1] - v[0] * v[0])});
    } else if (f.type == "rbf") {
        const int n = int(f.lights.size() / 3);
        std::vector<std::pair<int, double>> nb;
        for (int i = 0; i < n; ++i) {
            const double dx = f.lights[3 * i] - v[0], dy = f.lights[3 * i + 1] - v[1], dz = f.lights[3 * i + 2] - v[2];
            nb.push_back({i, std::sqrt(dx * dx + dy * dy + dz * dz)});
        }
        std::sort(nb.begin(), nb.end(), [](auto& a, auto& b) { return a.second < b.second; });
        double num = 0, den = 0;
        for (auto& [i, d] : nb) num += d * std::exp(-2 * d), den += std::exp(-2 * d);
        const double eps = 8 / (num / den);
        double sum = 0;
        std::vector<std::pair<int, double>> w;
        for (auto& [i, d] : nb) w.push_back({i, std::exp(-eps * d * d)}), sum += w.back().second;
        for (int p = 0; p < f.nplanes + 1; ++p)
            for (int k = 0; k < 3; ++k)
                for (auto& [i, x] : w) base[3 * p + k] += x / sum * f.basis[(std::size_t(p) * n + i) * 3 + k];
    } else if (f.type == "bilinear") {
        const int r = f.resolution;
        const double s = std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]);
        double x = (v[0] + v[1]) / s, y = (v[1] - v[0]) / s;
        x = (x + 1) / 2 * (r - 1.0);
        y = (y + 1) / 2 * (r - 1.0);
        const int sx = std::min(r - 2, std::max(0, int(std::floor(x)))),
                  sy = std::min(r - 2, std::max(0, int(std::floor(y))));
        const double dx = x - sx, dy = y - sy;
        auto at = [&](int p, int gx, int gy, int k) {
            return f.basis[(std::size_t(p) * r * r + (gx + gy * r)) * 3 + k];
        };
        for (int p = 0; p < f.nplanes + 1; ++p)
            for (int k = 0; k < 3; ++k)
                base[3 * p + k] = (1 - dx) * (1 - dy) * at(p, sx, sy, k) + dx * (1 - dy) * at(p, sx + 1, sy, k) +
                                  (1 - dx) * dy * at(p, sx, sy + 1, k) + dx * dy * at(p, sx + 1, sy + 1, k);
    }
    return base;
}

/// The 8-bit image OpenLIME shows under the control light (x, y).
inline std::vector<std::uint8_t> referenceRelight(const ReferenceFolder& f, double x, double y) {
    const double r = std::sqrt(x * x + y * y);
    if (r > 1) x /= r, y /= r;
    const double light[3] = {x, y, std::sqrt(std::max(0.0, 1 - x * x - y * y))};
    const std::vector<double> base = referenceWeights(f, light);
    const std::size_t n = std::size_t(f.width) * f.height;
    std::vector<std::uint8_t> out(n * 3);
    const int njpegs = int(f.jpegs.size());
    for (std::size_t i = 0; i < n; ++i) {
        // c.xyz of texture plane j, dequantised with bias[j], scale[j] (vec3 uniforms).
        auto r3 = [&](int j, int k) {
            const int p = 3 * j + k;
            if (p >= f.nplanes) return 0.0;
            return (f.jpegs[j][i * 3 + k] / 255.0 - f.bias[p]) * f.scale[p];
        };
        double rgb[3] = {0, 0, 0};
        if (f.colorspace == "rgb") {
            for (int j = 0; j < njpegs; ++j)
                for (int k = 0; k < 3; ++k) rgb[k] += base[3 * j + k] * r3(j, k);
        } else if (f.colorspace == "lrgb") {
            double l = 0;
            for (int j = 1, k = 0; j < njpegs; ++j, k += 3)
                for (int c = 0; c < 3; ++c) l += base[3 * (k + c)] * r3(j, c);
            for (int c = 0; c < 3; ++c) rgb[c] = l * r3(0, c);
        } else if (f.colorspace == "mrgb") {
            for (int c = 0; c < 3; ++c) rgb[c] = base[c];
            for (int j = 0; j < njpegs; ++j)
                for (int m = 0; m < 3 && 3 * j + m < f.nplanes; ++m)  // a last JPEG's unused channels weigh nothing
                    for (int c = 0; c < 3; ++c) rgb[c] += base[3 * (j * 3 + 1 + m) + c] * r3(j, m);
        } else if (f.colorspace == "mycc") {
            double ycc[3] = {base[0], base[1], base[2]};
            for (int j = 0; j < njpegs; ++j) {
                for (int m = 0; m < 3 && 3 * j + m < f.nplanes; ++m) {
                    if (j < f.ny0)
                        ycc[m] += base[3 * (j * 3 + 1 + m) + m] * r3(j, m);
                    else
                        ycc[0] += base[3 * (j * 3 + 1 + m)] * r3(j, m);
                }
            }
            rgb[1] = ycc[0] + ycc[2] / 2;
            rgb[2] = ycc[0] - ycc[2] / 2 - ycc[1] / 2;
            rgb[0] = rgb[2] + ycc[1];
        }
        for (int c = 0; c < 3; ++c) out[i * 3 + c] = std::uint8_t(std::lround(std::clamp(rgb[c], 0.0, 1.0) * 255));
    }
    return out;
}

}  // namespace ptm::test
