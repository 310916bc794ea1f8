#include "viewer/textures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ptm/error.hpp"
#include "ptm/relight.hpp"

namespace ptmkit::viewer {
namespace {

// The 8-bit lattice a plane of a PTM read from a file lies on: value = coeffFromByte(b, scale, bias).
struct Lattice {
    float scale;
    int bias;
};

Lattice fileLattice(const ptm::Ptm& p, int plane) {
    if (p.kind() == ptm::Kind::Lrgb && plane >= 6) return {1.0f, 0};  // colour: byte / 255
    const int i = plane % 6;
    return {p.file.scale[i], p.file.bias[i]};
}

// Bytes of `plane` on the file's lattice, or false when some value is not on it (a PTM that
// was computed rather than read, or edited since).
bool packOnLattice(const float* values, std::size_t n, Lattice lat, std::uint8_t* out, std::size_t stride) {
    if (!std::isfinite(lat.scale) || lat.scale == 0) return false;
    float lut[256];
    for (int b = 0; b < 256; ++b) lut[b] = ptm::units::coeffFromByte(b, lat.scale, lat.bias);
    for (std::size_t k = 0; k < n; ++k) {
        const double guess = std::round(double(values[k]) * 255.0 / lat.scale + lat.bias);
        if (!(guess >= 0 && guess <= 255) || lut[int(guess)] != values[k]) return false;
        out[k * stride] = std::uint8_t(guess);
    }
    return true;
}

// Fallback: the plane's own [min, max] in 255 steps. Returns the largest error made.
float packByRange(const float* values, std::size_t n, std::uint8_t* out, std::size_t stride, float& mul, float& add) {
    const auto [lo, hi] = std::minmax_element(values, values + n);
    add = *lo;
    mul = *hi - *lo;
    float worst = 0;
    for (std::size_t k = 0; k < n; ++k) {
        const int b = mul > 0 ? int(std::lround((values[k] - add) / mul * 255.0f)) : 0;
        out[k * stride] = std::uint8_t(std::clamp(b, 0, 255));
        worst = std::max(worst, std::abs(float(b) / 255.0f * mul + add - values[k]));
    }
    return worst;
}

}  // namespace

ViewerTextures packTextures(const ptm::Ptm& p, const ptm::Exec& exec) {
    if (p.empty()) throw ptm::Error("cannot view an empty PTM", {}, "ptm");
    for (float v : p.data())
        if (!std::isfinite(v)) throw ptm::Error("the PTM has non-finite coefficients", {}, "coefficients");

    ViewerTextures t;
    t.width = p.width();
    t.height = p.height();
    t.kind = p.kind();
    const std::size_t n = p.pixelCount();
    t.layers.resize(std::size_t(p.planes() / 3));
    for (std::size_t l = 0; l < t.layers.size(); ++l) {
        TextureLayer& layer = t.layers[l];
        layer.rgb.resize(n * 3);
        for (int k = 0; k < 3; ++k) {
            const int plane = int(l) * 3 + k;
            const Lattice lat = fileLattice(p, plane);
            if (packOnLattice(p.plane(plane), n, lat, layer.rgb.data() + k, 3)) {
                // (b/255)*scale - bias*scale/255 == (b - bias)*scale/255
                layer.mul[k] = lat.scale;
                layer.add[k] = -float(lat.bias) * lat.scale / 255.0f;
            } else {
                t.maxError = std::max(t.maxError, packByRange(p.plane(plane), n, layer.rgb.data() + k, 3,
                                                              layer.mul[k], layer.add[k]));
            }
        }
    }

    const std::vector<float> normals = ptm::computeNormals(p, exec);
    t.normals.resize(normals.size());
    for (std::size_t k = 0; k < normals.size(); ++k)
        t.normals[k] = std::uint16_t(std::lround(std::clamp((normals[k] + 1.0f) * 0.5f, 0.0f, 1.0f) * 65535.0f));
    return t;
}

namespace {

std::string jsonString(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20 || c == '<') {  // '<': never "</script>" even if inlined in a page
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += char(c);
        }
    }
    return out + "\"";
}

std::string jsonFloats(const std::array<float, 3>& v) {
    std::string out = "[";
    for (std::size_t k = 0; k < v.size(); ++k) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%s%.9g", k ? "," : "", double(v[k]));  // %.9g: floats round-trip
        out += buf;
    }
    return out + "]";
}

}  // namespace

std::string metadataScript(const ViewerTextures& t, const std::string& sourceName,
                           const std::vector<std::string>& layerUrls, const std::string& normalsUrl) {
    if (layerUrls.size() != t.layers.size())
        throw ptm::Error("expected " + std::to_string(t.layers.size()) + " layer URLs, got " +
                             std::to_string(layerUrls.size()),
                         {}, "layerUrls");
    std::string s = "// Written by `ptmkit view`: what the textures beside this file hold.\n";
    s += "window.PTM_VIEWER_DATA = {\n";
    s += "  \"source\": " + jsonString(sourceName) + ",\n";
    s += "  \"width\": " + std::to_string(t.width) + ", \"height\": " + std::to_string(t.height) + ",\n";
    s += std::string("  \"kind\": \"") + (t.kind == ptm::Kind::Lrgb ? "lrgb" : "rgb") + "\",\n";
    char err[64];
    std::snprintf(err, sizeof err, "%.9g", double(t.maxError));
    s += std::string("  \"maxCoefficientError\": ") + err + ",\n";
    s += "  \"layers\": [\n";
    for (std::size_t l = 0; l < t.layers.size(); ++l)
        s += "    {\"url\": " + jsonString(layerUrls[l]) + ", \"mul\": " + jsonFloats(t.layers[l].mul) +
             ", \"add\": " + jsonFloats(t.layers[l].add) + "}" + (l + 1 < t.layers.size() ? ",\n" : "\n");
    s += "  ],\n";
    s += "  \"normals\": {\"url\": " + jsonString(normalsUrl) + "}\n";
    s += "};\n";
    return s;
}

std::string pngDataUrl(const std::vector<std::uint8_t>& png) {
    static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out = "data:image/png;base64,";
    out.reserve(out.size() + (png.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < png.size(); i += 3) {
        const std::size_t left = png.size() - i;
        const std::uint32_t v = std::uint32_t(png[i]) << 16 | (left > 1 ? std::uint32_t(png[i + 1]) << 8 : 0) |
                                (left > 2 ? std::uint32_t(png[i + 2]) : 0);
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += left > 1 ? kAlphabet[(v >> 6) & 63] : '=';
        out += left > 2 ? kAlphabet[v & 63] : '=';
    }
    return out;
}

}  // namespace ptmkit::viewer
