// SPDX-License-Identifier: Apache-2.0
// Test helper of the 2D viewer's browser tests: writes a synthetic web RTI folder (an LRGB PTM
// in relight's plane order, 3 JPEGs per pixel) in any layout and size, so the tests can open
// large tiled publications without the source image they would need otherwise.
//   viewer_web_fixture OUTDIR WIDTH HEIGHT image|deepzoom|tarzoom|itarzoom TILESIZE
//   viewer_web_fixture types OUTROOT   (OUTROOT/TYPE_COLORSPACE, published by ptm::publishWebRti:
//                                       every type and colorspace, PCA bases included)
// The coefficients are an analytic relief sampled at each level's pixel centres (coarser levels
// are the relief sampled coarser, which suffices for a viewer test). Layout rules as OpenLIME
// reads them: level 0 one tile, each coarser level floor-halved, tiles numbered level by level
// and row by row in the .tzi offsets (itarzoom: every plane of a tile in turn).
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <jpeglib.h>  // after <cstdio>: it uses size_t and FILE without including them

#include "ptm/web_rti.hpp"

namespace {

namespace fs = std::filesystem;

constexpr int kJpegs = 3;  // plane_0: colour; plane_1: (1, x, y) terms; plane_2: (x^2, xy, y^2) terms
constexpr double kCoeffScale = 2, kCoeffBias = 0.5;  // value = (byte/255 - bias) * scale, in [-1, 1]
constexpr int kQuality = 90;

// The 9 planes at image point (x, y): colour, then the PTM terms of a bumpy relief.
void planesAt(double x, double y, double out[9]) {
    constexpr double k = 2 * std::numbers::pi;
    const double gx = 0.9 * std::cos(k * x / 37) + 0.4 * std::cos(k * (x + y) / 11);
    const double gy = 0.7 * std::sin(k * y / 53) + 0.4 * std::cos(k * (x + y) / 11);
    const double len = std::sqrt(gx * gx + gy * gy + 1), nu = -gx / len, nv = -gy / len, nw = 1 / len;
    out[0] = 0.3 + 0.6 * std::fmod(x / 997, 1.0);
    out[1] = 0.3 + 0.6 * std::fmod(y / 743, 1.0);
    out[2] = 0.55 + 0.35 * std::sin(x * 0.05);
    const double terms[6] = {0.85 * nw, 0.8 * nu, 0.8 * nv, -0.3 * nw, 0.2 * nu * nv, -0.25 * nw};
    for (int i = 0; i < 6; ++i) out[3 + i] = terms[i];
}

std::uint8_t quantise(double v, double scale, double bias) {
    const double b = std::round((v / scale + bias) * 255);
    return std::uint8_t(b < 0 ? 0 : b > 255 ? 255 : b);
}

std::vector<std::uint8_t> encodeJpeg(int w, int h, const std::vector<std::uint8_t>& rgb) {
    jpeg_compress_struct c{};
    jpeg_error_mgr err{};
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    unsigned char* mem = nullptr;
    unsigned long size = 0;
    jpeg_mem_dest(&c, &mem, &size);
    c.image_width = JDIMENSION(w), c.image_height = JDIMENSION(h), c.input_components = 3, c.in_color_space = JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, kQuality, TRUE);
    for (int i = 0; i < 3; ++i) c.comp_info[i].h_samp_factor = c.comp_info[i].v_samp_factor = 1;  // 4:4:4
    jpeg_start_compress(&c, TRUE);
    while (c.next_scanline < c.image_height) {
        JSAMPROW row = const_cast<JSAMPROW>(rgb.data() + std::size_t(c.next_scanline) * std::size_t(w) * 3);
        jpeg_write_scanlines(&c, &row, 1);
    }
    jpeg_finish_compress(&c);
    std::vector<std::uint8_t> out(mem, mem + size);
    jpeg_destroy_compress(&c);
    std::free(mem);
    return out;
}

void writeFile(const fs::path& path, const void* data, std::size_t size) {
    std::ofstream f(path, std::ios::binary);
    f.write(static_cast<const char*>(data), std::streamsize(size));
    if (!f) throw std::runtime_error("cannot write " + path.string());
}
void writeText(const fs::path& path, const std::string& text) { writeFile(path, text.data(), text.size()); }

// The 3 JPEGs of the region [x0, x0 + w) x [y0, y0 + h) of a level whose pixels are `step` image pixels.
std::vector<std::vector<std::uint8_t>> encodeRegion(int x0, int y0, int w, int h, int step) {
    std::vector<std::vector<std::uint8_t>> rgb(kJpegs, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h) * 3));
    double v[9];
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            planesAt((x0 + x + 0.5) * step - 0.5, (y0 + y + 0.5) * step - 0.5, v);
            const std::size_t o = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3;
            for (int c = 0; c < 3; ++c) rgb[0][o + std::size_t(c)] = quantise(v[c], 1, 0);
            for (int i = 0; i < 6; ++i)
                rgb[std::size_t(1 + i / 3)][o + std::size_t(i % 3)] = quantise(v[3 + i], kCoeffScale, kCoeffBias);
        }
    std::vector<std::vector<std::uint8_t>> jpegs;
    for (const auto& plane : rgb) jpegs.push_back(encodeJpeg(w, h, plane));
    return jpegs;
}

std::string offsetsJson(const std::vector<std::size_t>& offsets) {
    std::string s = "[";
    for (std::size_t i = 0; i < offsets.size(); ++i) {
        if (i) s += ',';
        s += std::to_string(offsets[i]);
    }
    return s + "]";
}

void writeInfo(const fs::path& dir, int w, int h) {
    std::string scale, bias;
    for (int p = 0; p < 9; ++p) {
        if (p) scale += ',', bias += ',';
        scale += p < 3 ? "1" : std::to_string(kCoeffScale);
        bias += p < 3 ? "0" : std::to_string(kCoeffBias);
    }
    writeText(dir / "info.json", "{\n\"width\": " + std::to_string(w) + ", \"height\": " + std::to_string(h) +
                                     ",\n\"format\": \"jpg\",\n\"type\": \"ptm\",\n\"colorspace\": \"lrgb\",\n"
                                     "\"nplanes\": 9,\n\"quality\": " +
                                     std::to_string(kQuality) + ",\n\"materials\": [{\"scale\": [" + scale +
                                     "], \"bias\": [" + bias + "]}]\n}\n");
}

void writeFolder(const fs::path& dir, int W, int H, const std::string& layout, int tile) {
    fs::create_directories(dir);
    writeInfo(dir, W, H);
    if (layout == "image") {
        const auto jpegs = encodeRegion(0, 0, W, H, 1);
        for (int j = 0; j < kJpegs; ++j)
            writeFile(dir / ("plane_" + std::to_string(j) + ".jpg"), jpegs[std::size_t(j)].data(),
                      jpegs[std::size_t(j)].size());
        return;
    }
    int nlevels = 1;
    while ((tile << (nlevels - 1)) < std::max(W, H)) ++nlevels;  // ceil(log2(max / tile)) + 1
    std::vector<std::vector<std::uint8_t>> blobs(kJpegs);        // tarzoom: one .tzb per plane
    std::vector<std::vector<std::size_t>> offsets(kJpegs, std::vector<std::size_t>{0});
    std::vector<std::uint8_t> interleaved;
    std::vector<std::size_t> interleavedOffsets{0};
    for (int level = 0; level < nlevels; ++level) {
        const int shift = nlevels - 1 - level, lw = W >> shift, lh = H >> shift;
        const int cols = (lw + tile - 1) / tile, rows = (lh + tile - 1) / tile;
        for (int ty = 0; ty < rows; ++ty)
            for (int tx = 0; tx < cols; ++tx) {
                const int x0 = tx * tile, y0 = ty * tile;
                const auto jpegs = encodeRegion(x0, y0, std::min(tile, lw - x0), std::min(tile, lh - y0), 1 << shift);
                for (int j = 0; j < kJpegs; ++j) {
                    const auto& jp = jpegs[std::size_t(j)];
                    if (layout == "deepzoom") {
                        const fs::path d = dir / ("plane_" + std::to_string(j) + "_files") / std::to_string(level);
                        fs::create_directories(d);
                        writeFile(d / (std::to_string(tx) + "_" + std::to_string(ty) + ".jpg"), jp.data(), jp.size());
                    } else if (layout == "tarzoom") {
                        blobs[std::size_t(j)].insert(blobs[std::size_t(j)].end(), jp.begin(), jp.end());
                        offsets[std::size_t(j)].push_back(blobs[std::size_t(j)].size());
                    } else {
                        interleaved.insert(interleaved.end(), jp.begin(), jp.end());
                        interleavedOffsets.push_back(interleaved.size());
                    }
                }
            }
    }
    const std::string common = "\"tilesize\": " + std::to_string(tile) +
                               ", \"overlap\": 0, \"format\": \"jpg\", \"width\": " + std::to_string(W) +
                               ", \"height\": " + std::to_string(H) + ", \"nlevels\": " + std::to_string(nlevels);
    for (int j = 0; j < kJpegs; ++j) {
        const std::string name = "plane_" + std::to_string(j);
        if (layout == "deepzoom")
            writeText(
                dir / (name + ".dzi"),
                "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                "<Image xmlns=\"http://schemas.microsoft.com/deepzoom/2008\" Format=\"jpg\" Overlap=\"0\" TileSize=\"" +
                    std::to_string(tile) + "\"><Size Height=\"" + std::to_string(H) + "\" Width=\"" +
                    std::to_string(W) + "\"/></Image>\n");
        if (layout == "tarzoom") {
            writeFile(dir / (name + ".tzb"), blobs[std::size_t(j)].data(), blobs[std::size_t(j)].size());
            writeText(dir / (name + ".tzi"),
                      "{" + common + ", \"offsets\": " + offsetsJson(offsets[std::size_t(j)]) + "}\n");
        }
    }
    if (layout == "itarzoom") {
        writeFile(dir / "planes.tzb", interleaved.data(), interleaved.size());
        writeText(dir / "planes.tzi", "{" + common + ", \"stride\": " + std::to_string(kJpegs) +
                                          ", \"offsets\": " + offsetsJson(interleavedOffsets) + "}\n");
    }
}

// A web RTI of `type` in `cs`: planes of soft stripes, and for the PCA types capture lights on
// two rings and a basis of bytes from a fixed-seed generator (mean bytes near mid-grey).
ptm::WebRti typedWeb(ptm::WebType type, ptm::WebColourspace cs, int nplanes, int w, int h) {
    ptm::WebRti web;
    web.width = w, web.height = h, web.type = type, web.colourspace = cs, web.nplanes = nplanes;
    web.scale.assign(std::size_t(nplanes), 1.0f);
    web.bias.assign(std::size_t(nplanes), 0.0f);
    web.planes.resize(std::size_t(nplanes) * web.pixelCount());
    for (int p = 0; p < nplanes; ++p)
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double base = p < 3 ? 0.55 : 0.15 * std::cos(0.7 * p);
                web.plane(p)[std::size_t(y) * std::size_t(w) + std::size_t(x)] =
                    float(base + 0.18 * std::sin(0.09 * (p + 1) * x + 0.05 * (p + 2) * y + p));
            }
    for (int i = 0; i < 16; ++i) {
        const double r = i < 8 ? 0.35 : 0.75, phi = i * std::numbers::pi / 4 + (i < 8 ? 0 : 0.4);
        web.lights.insert(web.lights.end(),
                          {float(r * std::cos(phi)), float(r * std::sin(phi)), float(std::sqrt(1 - r * r))});
    }
    if (cs == ptm::WebColourspace::Mrgb || cs == ptm::WebColourspace::Mycc) {
        if (type == ptm::WebType::Bilinear) web.resolution = 6;
        web.range.assign(std::size_t(nplanes), 250.0f);
        const std::size_t dims = std::size_t(web.dimensions());
        unsigned state = 12345;
        for (std::size_t o = 0; o < (std::size_t(nplanes) + 1) * dims * 3; ++o) {
            state = state * 1103515245u + 12345u;
            const int byte = int((state >> 16) & 255u);
            const bool mean = o < dims * 3;
            web.basis.push_back(mean ? float(110 + byte % 40) / 255.0f
                                     : (float(byte) - 127.0f) / web.range[o / (dims * 3) - 1]);
        }
    }
    if (cs == ptm::WebColourspace::Mycc) web.yccPlanes = {2, 2, nplanes - 4};
    return web;
}

void writeTypes(const fs::path& root) {
    struct Case {
        ptm::WebType type;
        ptm::WebColourspace cs;
        int nplanes;
    };
    const Case cases[] = {
        {ptm::WebType::Ptm, ptm::WebColourspace::Rgb, 18},      {ptm::WebType::Hsh, ptm::WebColourspace::Lrgb, 12},
        {ptm::WebType::Sh, ptm::WebColourspace::Rgb, 27},       {ptm::WebType::Rbf, ptm::WebColourspace::Mrgb, 9},
        {ptm::WebType::Bilinear, ptm::WebColourspace::Mrgb, 8}, {ptm::WebType::Rbf, ptm::WebColourspace::Mycc, 10},
        {ptm::WebType::Bilinear, ptm::WebColourspace::Mycc, 9}};
    for (const Case& c : cases) {
        const fs::path dir = root / (std::string(ptm::webTypeName(c.type)) + "_" + ptm::webColourspaceName(c.cs));
        fs::remove_all(dir);
        ptm::publishWebRti(typedWeb(c.type, c.cs, c.nplanes, 160, 120), dir.string());
    }
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::vector<std::string> a(argv + 1, argv + argc);
        if (a.size() == 2 && a[0] == "types") {
            writeTypes(a[1]);
            return 0;
        }
        const bool known =
            a.size() == 5 && (a[3] == "image" || a[3] == "deepzoom" || a[3] == "tarzoom" || a[3] == "itarzoom");
        if (!known) {
            std::fprintf(stderr,
                         "usage: viewer_web_fixture OUTDIR WIDTH HEIGHT image|deepzoom|tarzoom|itarzoom TILESIZE\n");
            return 2;
        }
        const int w = std::atoi(a[1].c_str()), h = std::atoi(a[2].c_str()), tile = std::atoi(a[4].c_str());
        if (w < 1 || h < 1 || w > 65536 || h > 65536 || tile < 16 || tile > 4096)
            throw std::runtime_error("bad size or tile size");
        writeFolder(a[0], w, h, a[3], tile);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "viewer_web_fixture: %s\n", e.what());
        return 1;
    }
}
