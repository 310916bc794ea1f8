// SPDX-License-Identifier: Apache-2.0
#include "viewer/textures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "ptm/error.hpp"
#include "ptm/material.hpp"
#include "ptm/relight.hpp"

namespace ptmkit::viewer {
namespace {

// The 8-bit lattice a plane read from a file lies on: byte b stands for value[b], which the
// viewer computes as b/255 * mul + add.
struct Lattice {
    float mul = 0, add = 0;
    float value[256];
};

Lattice ptmLattice(const ptm::Ptm& p, int plane) {
    // The colour planes of an LRGB PTM are byte / 255; the others (byte - bias) * scale / 255.
    const bool colour = p.kind() == ptm::PtmFormat::Lrgb && plane >= 6;
    const float scale = colour ? 1.0f : p.file.scale[plane % 6];
    const int bias = colour ? 0 : p.file.bias[plane % 6];
    Lattice lat;
    lat.mul = scale;  // (b/255)*scale - bias*scale/255 == (b - bias)*scale/255
    lat.add = -float(bias) * scale / 255.0f;
    for (int b = 0; b < 256; ++b) lat.value[b] = ptm::units::coeffFromByte(b, scale, bias);
    return lat;
}

Lattice rtiLattice(float scale, float bias) {
    Lattice lat;
    lat.mul = scale, lat.add = bias;
    for (int b = 0; b < 256; ++b) lat.value[b] = float(b) / 255.0f * scale + bias;  // as decodeRti
    return lat;
}

// Bytes of `values` on the lattice, or false when some value is not on it (an image that was
// computed rather than read, or edited since). "On it" allows one float rounding: the reader
// may have fused the multiply-add that the lattice's table did not.
bool packOnLattice(const float* values, std::size_t n, const Lattice& lat, std::uint8_t* out, std::size_t stride) {
    if (!std::isfinite(lat.mul) || lat.mul == 0 || !std::isfinite(lat.add)) return false;
    const float slack = 2 * std::numeric_limits<float>::epsilon() * (std::abs(lat.mul) + std::abs(lat.add));
    for (std::size_t k = 0; k < n; ++k) {
        const double guess = std::round((double(values[k]) - lat.add) * 255.0 / lat.mul);
        if (!(guess >= 0 && guess <= 255) || !(std::abs(lat.value[int(guess)] - values[k]) <= slack)) return false;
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

// Channel k of `layer`: the plane on its lattice when it lies on it, else over its range.
void packPlane(const float* values, std::size_t n, const Lattice& lat, TextureLayer& layer, int k, float& maxError) {
    if (packOnLattice(values, n, lat, layer.rgb.data() + k, 3)) {
        layer.mul[std::size_t(k)] = lat.mul;
        layer.add[std::size_t(k)] = lat.add;
    } else {
        maxError = std::max(maxError, packByRange(values, n, layer.rgb.data() + k, 3, layer.mul[std::size_t(k)],
                                                  layer.add[std::size_t(k)]));
    }
}

std::vector<std::uint16_t> packNormals(const std::vector<float>& normals) {
    std::vector<std::uint16_t> out(normals.size());
    for (std::size_t k = 0; k < normals.size(); ++k)
        out[k] = std::uint16_t(std::lround(std::clamp((normals[k] + 1.0f) * 0.5f, 0.0f, 1.0f) * 65535.0f));
    return out;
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
            packPlane(p.plane(plane), n, ptmLattice(p, plane), layer, k, t.maxError);
        }
    }
    t.normals = packNormals(ptm::computeNormals(p, exec));
    try {
        const ptm::MaterialMaps m = ptm::computeSurfaceMaps(p, exec);
        t.material.resize(n * 4);
        auto byte = [](float v) { return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); };
        for (std::size_t i = 0; i < n; ++i) {
            for (int k = 0; k < 3; ++k) t.material[4 * i + k] = byte(m.baseColour[3 * i + k]);
            t.material[4 * i + 3] = byte(m.roughness[i]);
        }
    } catch (const ptm::Error&) {
        t.material.clear();  // no pixel reflects light: nothing to show as a material
    }
    return t;
}

ViewerTextures packTextures(const ptm::Rti& r, const ptm::Exec& exec) {
    if ((r.bands != 1 && r.bands != 3) || (r.terms != 1 && r.terms != 4 && r.terms != 9) || r.pixelCount() == 0 ||
        r.coeffs.size() != r.pixelCount() * std::size_t(r.bands) * std::size_t(r.terms))
        throw ptm::Error("cannot view this HSH image: expected 1 or 3 bands of 1, 4 or 9 terms and every coefficient",
                         {}, "rti");
    for (float v : r.coeffs)
        if (!std::isfinite(v)) throw ptm::Error("the HSH image has non-finite coefficients", {}, "coefficients");
    const bool onGrid = r.scale.size() == std::size_t(r.terms) && r.bias.size() == std::size_t(r.terms);

    ViewerTextures t;
    t.width = r.width;
    t.height = r.height;
    t.hshBands = r.bands;
    t.hshTerms = r.terms;
    const std::size_t n = r.pixelCount();
    const int planes = r.bands * r.terms;
    t.layers.resize(std::size_t((planes + 2) / 3));
    for (std::size_t l = 0; l < t.layers.size(); ++l) {
        TextureLayer& layer = t.layers[l];
        layer.rgb.assign(n * 3, 0);  // padding planes stay 0 with mul = add = 0
        for (int k = 0; k < 3 && int(l) * 3 + k < planes; ++k) {
            const int plane = int(l) * 3 + k, band = plane / r.terms, term = plane % r.terms;
            const Lattice lat = onGrid ? rtiLattice(r.scale[std::size_t(term)], r.bias[std::size_t(term)]) : Lattice{};
            packPlane(r.plane(band, term), n, lat, layer, k, t.maxError);
        }
    }
    t.normals = packNormals(ptm::computeNormals(r, exec));
    return t;
}

std::string ViewerTextures::kindName() const {
    if (hshTerms > 0) return "hsh";
    return kind == ptm::PtmFormat::Lrgb ? "lrgb" : "rgb";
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
                           const std::vector<std::string>& layerUrls, const std::string& normalsUrl,
                           const std::string& materialUrl) {
    if (layerUrls.size() != t.layers.size())
        throw ptm::Error(
            "expected " + std::to_string(t.layers.size()) + " layer URLs, got " + std::to_string(layerUrls.size()), {},
            "layerUrls");
    std::string s = "// Written by `ptmkit view`: what the textures beside this file hold.\n";
    s += "window.PTM_VIEWER_DATA = {\n";
    s += "  \"source\": " + jsonString(sourceName) + ",\n";
    s += "  \"width\": " + std::to_string(t.width) + ", \"height\": " + std::to_string(t.height) + ",\n";
    s += "  \"kind\": \"" + t.kindName() + "\",\n";
    if (t.hshTerms > 0)
        s += "  \"bands\": " + std::to_string(t.hshBands) + ", \"terms\": " + std::to_string(t.hshTerms) + ",\n";
    char err[64];
    std::snprintf(err, sizeof err, "%.9g", double(t.maxError));
    s += std::string("  \"maxCoefficientError\": ") + err + ",\n";
    s += "  \"layers\": [\n";
    for (std::size_t l = 0; l < t.layers.size(); ++l)
        s += "    {\"url\": " + jsonString(layerUrls[l]) + ", \"mul\": " + jsonFloats(t.layers[l].mul) +
             ", \"add\": " + jsonFloats(t.layers[l].add) + "}" + (l + 1 < t.layers.size() ? ",\n" : "\n");
    s += "  ],\n";
    s += "  \"normals\": {\"url\": " + jsonString(normalsUrl) + "}" + (materialUrl.empty() ? "\n" : ",\n");
    if (!materialUrl.empty()) s += "  \"material\": {\"url\": " + jsonString(materialUrl) + "}\n";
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
