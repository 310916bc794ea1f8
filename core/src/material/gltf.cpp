// SPDX-License-Identifier: Apache-2.0
// glTF 2.0 (JSON and binary .glb) for a material on a plane: plain text and bytes, no dependency.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "ptm/error.hpp"
#include "ptm/material.hpp"

namespace ptm {
namespace {

std::string base64(std::span<const std::uint8_t> bytes) {
    static const char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::uint32_t v = std::uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                                (i + 2 < bytes.size() ? bytes[i + 2] : 0);
        out += table[v >> 18 & 63];
        out += table[v >> 12 & 63];
        out += i + 1 < bytes.size() ? table[v >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? table[v & 63] : '=';
    }
    return out;
}

// JSON string literal (names and URIs: escape quotes, backslashes and control characters).
std::string quoted(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\')
            out += '\\', out += c;
        else if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else
            out += c;
    }
    return out + "\"";
}

// The plane's vertex data: positions, normals, tangents, texture coordinates, then 6 indices.
struct Geometry {
    std::vector<std::uint8_t> bytes;
    float halfX = 0, halfZ = 0;
    static constexpr std::size_t kPositions = 0, kNormals = 48, kTangents = 96, kUvs = 160, kIndices = 192, kSize = 204;
};

Geometry planeGeometry(const GltfMaterial& m) {
    if (m.width < 1 || m.height < 1) throw Error("glTF: texture size must be at least 1x1", {}, "size");
    Geometry g;
    const float repeats = m.tiled ? 2.0f : 1.0f;
    g.halfX = 0.5f * repeats;
    // A multiple of 1/1024: exact in float and in the JSON's decimal min/max, which must match it.
    g.halfZ = std::round(1024.0f * 0.5f * repeats * float(m.height) / float(m.width)) / 1024.0f;
    // Corners: far left (texture's top left), far right, near right, near left; v grows toward +z.
    const float pos[12] = {-g.halfX, 0, -g.halfZ, g.halfX, 0, -g.halfZ, g.halfX, 0, g.halfZ, -g.halfX, 0, g.halfZ};
    const float nrm[12] = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
    // Tangent +x (u); w = 1 makes the bitangent cross(n, t) = -z, the texture's up (v decreasing),
    // as glTF's normal textures expect (+y up).
    const float tan[16] = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
    const float uv[8] = {0, 0, repeats, 0, repeats, repeats, 0, repeats};
    const std::uint16_t idx[6] = {0, 3, 2, 0, 2, 1};  // counter-clockwise seen from +y
    g.bytes.resize(Geometry::kSize);
    std::memcpy(&g.bytes[Geometry::kPositions], pos, sizeof pos);
    std::memcpy(&g.bytes[Geometry::kNormals], nrm, sizeof nrm);
    std::memcpy(&g.bytes[Geometry::kTangents], tan, sizeof tan);
    std::memcpy(&g.bytes[Geometry::kUvs], uv, sizeof uv);
    std::memcpy(&g.bytes[Geometry::kIndices], idx, sizeof idx);
    return g;
}

// The JSON; `images` is the "images" array's text, `bufferViews` any extra views after the
// geometry's five, `buffer` the one buffer's description.
std::string gltfJson(const GltfMaterial& m, const Geometry& g, const std::string& buffer, const std::string& images,
                     const std::string& extraViews) {
    std::ostringstream j;
    j.precision(12);
    j << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"ptmkit\"},"
      << "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"name\":" << quoted(m.name) << "}],"
      << "\"meshes\":[{\"name\":" << quoted(m.name) << ",\"primitives\":[{\"attributes\":{\"POSITION\":0,"
      << "\"NORMAL\":1,\"TANGENT\":2,\"TEXCOORD_0\":3},\"indices\":4,\"material\":0}]}],"
      << "\"materials\":[{\"name\":" << quoted(m.name) << ",\"pbrMetallicRoughness\":{\"baseColorTexture\":"
      << "{\"index\":0},\"metallicFactor\":0.0,\"roughnessFactor\":1.0,\"metallicRoughnessTexture\":{\"index\":2}},"
      << "\"normalTexture\":{\"index\":1},\"occlusionTexture\":{\"index\":2}";
    if (!m.heightUri.empty()) j << ",\"extras\":{\"heightTexture\":" << quoted(m.heightUri) << "}";
    j << "}],"
      << "\"textures\":[{\"sampler\":0,\"source\":0},{\"sampler\":0,\"source\":1},{\"sampler\":0,\"source\":2}],"
      << "\"samplers\":[{\"magFilter\":9729,\"minFilter\":9987,\"wrapS\":10497,\"wrapT\":10497}],"
      << "\"images\":" << images << ","
      << "\"accessors\":["
      << "{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\",\"min\":[" << -g.halfX << ",0,"
      << -g.halfZ << "],\"max\":[" << g.halfX << ",0," << g.halfZ << "]},"
      << "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
      << "{\"bufferView\":2,\"componentType\":5126,\"count\":4,\"type\":\"VEC4\"},"
      << "{\"bufferView\":3,\"componentType\":5126,\"count\":4,\"type\":\"VEC2\"},"
      << "{\"bufferView\":4,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\"}],"
      << "\"bufferViews\":["
      << "{\"buffer\":0,\"byteOffset\":" << Geometry::kPositions << ",\"byteLength\":48,\"target\":34962},"
      << "{\"buffer\":0,\"byteOffset\":" << Geometry::kNormals << ",\"byteLength\":48,\"target\":34962},"
      << "{\"buffer\":0,\"byteOffset\":" << Geometry::kTangents << ",\"byteLength\":64,\"target\":34962},"
      << "{\"buffer\":0,\"byteOffset\":" << Geometry::kUvs << ",\"byteLength\":32,\"target\":34962},"
      << "{\"buffer\":0,\"byteOffset\":" << Geometry::kIndices << ",\"byteLength\":12,\"target\":34963}" << extraViews
      << "],"
      << "\"buffers\":[" << buffer << "]}";
    return j.str();
}

void appendU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out.push_back(std::uint8_t(v >> (8 * k)));
}

}  // namespace

std::string encodeMaterialGltf(const GltfMaterial& m) {
    const Geometry g = planeGeometry(m);
    for (const std::string* uri : {&m.baseColourUri, &m.normalUri, &m.ormUri})
        if (uri->empty()) throw Error("glTF: every texture needs a URI", {}, "uri");
    const std::string images = "[{\"uri\":" + quoted(m.baseColourUri) + "},{\"uri\":" + quoted(m.normalUri) +
                               "},{\"uri\":" + quoted(m.ormUri) + "}]";
    const std::string buffer = "{\"byteLength\":" + std::to_string(g.bytes.size()) +
                               ",\"uri\":\"data:application/octet-stream;base64," + base64(g.bytes) + "\"}";
    return gltfJson(m, g, buffer, images, "") + "\n";
}

std::vector<std::uint8_t> encodeMaterialGlb(const GltfMaterial& m) {
    const Geometry g = planeGeometry(m);
    std::vector<std::uint8_t> bin = g.bytes;
    std::string views, images = "[";
    int view = 5;
    for (const auto* png : {&m.baseColourPng, &m.normalPng, &m.ormPng}) {
        if (png->empty()) throw Error("glTF: every texture needs its PNG bytes", {}, "png");
        while (bin.size() % 4) bin.push_back(0);
        views += ",{\"buffer\":0,\"byteOffset\":" + std::to_string(bin.size()) +
                 ",\"byteLength\":" + std::to_string(png->size()) + "}";
        images += std::string(view > 5 ? "," : "") + "{\"bufferView\":" + std::to_string(view) +
                  ",\"mimeType\":\"image/png\"}";
        ++view;
        bin.insert(bin.end(), png->begin(), png->end());
    }
    images += "]";
    while (bin.size() % 4) bin.push_back(0);
    std::string json = gltfJson(m, g, "{\"byteLength\":" + std::to_string(bin.size()) + "}", images, views);
    while (json.size() % 4) json += ' ';  // the JSON chunk is padded with spaces
    std::vector<std::uint8_t> out;
    out.reserve(12 + 8 + json.size() + 8 + bin.size());
    appendU32(out, 0x46546C67);  // "glTF"
    appendU32(out, 2);
    appendU32(out, std::uint32_t(12 + 8 + json.size() + 8 + bin.size()));
    appendU32(out, std::uint32_t(json.size()));
    appendU32(out, 0x4E4F534A);  // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    appendU32(out, std::uint32_t(bin.size()));
    appendU32(out, 0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

}  // namespace ptm
