// SPDX-License-Identifier: Apache-2.0
// Reading a web RTI folder: info.json, then the JPEGs of whichever layout the folder holds.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "format/codec.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/web_rti.hpp"
#include "util/json.hpp"
#include "web/web_index.hpp"
#include "web/web_jpeg.hpp"
#include "web/web_layout.hpp"

namespace fs = std::filesystem;

namespace ptm {

const char* webTypeName(WebType t) {
    switch (t) {
        case WebType::Ptm:
            return "ptm";
        case WebType::Hsh:
            return "hsh";
        case WebType::Sh:
            return "sh";
        case WebType::Rbf:
            return "rbf";
        case WebType::Bilinear:
            return "bilinear";
    }
    return "?";
}
const char* webColourspaceName(WebColourspace c) {
    switch (c) {
        case WebColourspace::Rgb:
            return "rgb";
        case WebColourspace::Lrgb:
            return "lrgb";
        case WebColourspace::Mrgb:
            return "mrgb";
        case WebColourspace::Mycc:
            return "mycc";
    }
    return "?";
}
const char* webLayoutName(WebLayout l) {
    switch (l) {
        case WebLayout::Image:
            return "image";
        case WebLayout::DeepZoom:
            return "deepzoom";
        case WebLayout::TarZoom:
            return "tarzoom";
        case WebLayout::ITarZoom:
            return "itarzoom";
    }
    return "?";
}
WebLayout webLayoutFromName(const std::string& name) {
    for (WebLayout l : {WebLayout::Image, WebLayout::DeepZoom, WebLayout::TarZoom, WebLayout::ITarZoom})
        if (name == webLayoutName(l)) return l;
    throw Error("unknown layout '" + name + "' (image, deepzoom, tarzoom or itarzoom)", {}, "layout");
}

int WebRti::dimensions() const noexcept {
    if (type == WebType::Rbf) return int(lights.size() / 3);
    if (type == WebType::Bilinear) return resolution * resolution;
    return 0;
}

namespace {

using detail::json::Value;

// The largest image the reader accepts (per side, and in pixels): beyond any published RTI,
// and small enough that the planes' size cannot overflow.
constexpr int kMaxSide = 1 << 18;
constexpr std::int64_t kMaxPixels = std::int64_t(1) << 32;
constexpr int kMaxPlanes = 3 * 64;

std::string readText(const fs::path& p, std::size_t maxBytes) {
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    if (ec) throw Error("cannot read: " + ec.message(), p.string());
    if (size > maxBytes)
        throw Error(
            "is " + std::to_string(size) + " bytes, more than the " + std::to_string(maxBytes) + " an index may have",
            p.string());
    const std::vector<std::uint8_t> bytes = readFileBytes(p.string());
    return std::string(bytes.begin(), bytes.end());
}

const Value& member(const Value& obj, const char* key, const std::string& file) {
    const Value* v = obj.find(key);
    if (!v) throw Error("missing field", file, key);
    return *v;
}

int integer(const Value& v, const std::string& file, const std::string& field, int lo, int hi) {
    if (!v.isNumber() || v.number != std::floor(v.number) || v.number < lo || v.number > hi)
        throw Error("must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi), file, field);
    return int(v.number);
}

std::vector<float> numbers(const Value& v, const std::string& file, const std::string& field, std::size_t count) {
    if (!v.isArray()) throw Error("must be an array of numbers", file, field);
    if (count != std::size_t(-1) && v.size() != count)
        throw Error("has " + std::to_string(v.size()) + " values, expected " + std::to_string(count), file, field);
    if (!v.array.empty()) throw Error("holds a non-number", file, field);
    std::vector<float> out;
    out.reserve(v.numbers.size());
    for (const double x : v.numbers) {
        if (!std::isfinite(float(x))) throw Error("holds a non-number", file, field);
        out.push_back(float(x));
    }
    return out;
}

std::string stringField(const Value& v, const std::string& file, const std::string& field) {
    if (!v.isString()) throw Error("must be a string", file, field);
    return v.string;
}

// The number of light weights a basis type gives the rgb/lrgb shaders.
int weightCount(WebType t) { return t == WebType::Ptm ? 6 : 9; }

int xmlAttribute(const std::string& text, const std::string& key, const std::string& file) {
    const std::string k = key + "=\"";
    std::size_t at = 0;
    while ((at = text.find(k, at)) != std::string::npos) {
        if (at == 0 || text[at - 1] == ' ' || text[at - 1] == '\n' || text[at - 1] == '\t' || text[at - 1] == '\r')
            break;
        ++at;
    }
    if (at == std::string::npos) throw Error("missing attribute", file, key);
    const std::size_t start = at + k.size(), end = text.find('"', start);
    if (end == std::string::npos || end == start || end - start > 9) throw Error("malformed attribute", file, key);
    int v = 0;
    for (std::size_t i = start; i < end; ++i) {
        if (text[i] < '0' || text[i] > '9') throw Error("must be a non-negative integer", file, key);
        v = v * 10 + (text[i] - '0');
    }
    return v;
}

}  // namespace

namespace detail {

void parseWebInfo(std::string_view text, const std::string& file, WebRti& w) {
    const Value doc = detail::json::parse(text, file);
    if (!doc.isObject()) throw Error("info.json must hold an object", file);
    w.width = integer(member(doc, "width", file), file, "width", 1, kMaxSide);
    w.height = integer(member(doc, "height", file), file, "height", 1, kMaxSide);
    if (std::int64_t(w.width) * w.height > kMaxPixels) throw Error("image too large", file, "width");
    if (const Value* f = doc.find("format")) {
        const std::string fmt = stringField(*f, file, "format");
        if (fmt != "jpg" && fmt != "jpeg") throw Error("unsupported image format '" + fmt + "'", file, "format");
    }
    const std::string type = stringField(member(doc, "type", file), file, "type");
    bool known = false;
    for (WebType t : {WebType::Ptm, WebType::Hsh, WebType::Sh, WebType::Rbf, WebType::Bilinear})
        if (type == webTypeName(t)) w.type = t, known = true;
    if (!known) throw Error("unknown type '" + type + "'", file, "type");
    const std::string cs = stringField(member(doc, "colorspace", file), file, "colorspace");
    known = false;
    for (WebColourspace c : {WebColourspace::Rgb, WebColourspace::Lrgb, WebColourspace::Mrgb, WebColourspace::Mycc})
        if (cs == webColourspaceName(c)) w.colourspace = c, known = true;
    if (!known) throw Error("unknown colorspace '" + cs + "'", file, "colorspace");

    const bool pca = w.colourspace == WebColourspace::Mrgb || w.colourspace == WebColourspace::Mycc;
    const bool pcaType = w.type == WebType::Rbf || w.type == WebType::Bilinear;
    if (pca != pcaType)
        throw Error(
            std::string("type ") + type + " does not go with colorspace " + cs + " (rbf and bilinear use mrgb or mycc)",
            file, "colorspace");

    if (w.colourspace == WebColourspace::Mycc) {
        const std::vector<float> ycc = numbers(member(doc, "yccplanes", file), file, "yccplanes", 3);
        int sum = 0;
        for (int i = 0; i < 3; ++i) {
            if (ycc[i] < 0 || ycc[i] > kMaxPlanes || ycc[i] != std::floor(ycc[i]))
                throw Error("must hold plane counts", file, "yccplanes");
            w.yccPlanes[i] = int(ycc[i]);
            sum += w.yccPlanes[i];
        }
        if (sum < 1 || sum > kMaxPlanes) throw Error("plane counts out of range", file, "yccplanes");
        if (const Value* n = doc.find("nplanes"); n && (!n->isNumber() || n->number != sum))
            throw Error("contradicts yccplanes", file, "nplanes");
        w.nplanes = sum;
    } else {
        w.nplanes = integer(member(doc, "nplanes", file), file, "nplanes", 1, kMaxPlanes);
    }

    // Plane counts each colourspace's shader can use.
    const int np = w.nplanes;
    if (w.colourspace == WebColourspace::Rgb) {
        if (np % 3 != 0 || np / 3 > weightCount(w.type) || (w.type == WebType::Ptm && np != 18))
            throw Error("nplanes " + std::to_string(np) + " does not fit an rgb " + type, file, "nplanes");
    } else if (w.colourspace == WebColourspace::Lrgb) {
        if (np < 4 || np - 3 > weightCount(w.type) || (w.type == WebType::Ptm && np != 9))
            throw Error("nplanes " + std::to_string(np) + " does not fit an lrgb " + type, file, "nplanes");
    }

    if (const Value* l = doc.find("lights")) {
        w.lights = numbers(*l, file, "lights", std::size_t(-1));
        if (w.lights.size() % 3 != 0) throw Error("length is not a multiple of 3", file, "lights");
    }
    if (const Value* s = doc.find("sigma"); s && s->isNumber()) w.sigma = float(s->number);
    if (const Value* q = doc.find("quality"); q && q->isNumber()) w.quality = integer(*q, file, "quality", 0, 100);
    if (const Value* p = doc.find("pixelSizeInMM"); p && p->isNumber()) w.pixelSizeInMM = p->number;
    if (w.type == WebType::Rbf && (w.lights.empty() || w.lights.size() / 3 > 4096))
        throw Error("rbf needs 1..4096 light directions", file, "lights");
    if (w.type == WebType::Bilinear) w.resolution = integer(member(doc, "resolution", file), file, "resolution", 2, 64);

    const Value& mats = member(doc, "materials", file);
    if (!mats.isArray() || mats.array.empty() || !mats.array[0].isObject())
        throw Error("must be an array holding one material", file, "materials");
    const Value& m = mats.array[0];
    w.scale = numbers(member(m, "scale", file), file, "materials[0].scale", std::size_t(np));
    w.bias = numbers(member(m, "bias", file), file, "materials[0].bias", std::size_t(np));
    if (pca) {
        w.range = numbers(member(m, "range", file), file, "materials[0].range", std::size_t(np));
        for (float r : w.range)
            if (r == 0) throw Error("holds a zero", file, "materials[0].range");
        const std::size_t dims = std::size_t(w.dimensions());
        const std::vector<float> raw =
            numbers(member(doc, "basis", file), file, "basis", (std::size_t(np) + 1) * dims * 3);
        w.basis.resize(raw.size());
        // As OpenLIME dequantises it: the mean in byte / 255, the components around 127 by range.
        for (std::size_t p = 0; p <= std::size_t(np); ++p)
            for (std::size_t i = 0; i < dims * 3; ++i) {
                const std::size_t o = p * dims * 3 + i;
                if (raw[o] < 0 || raw[o] > 255) throw Error("holds a value outside 0..255", file, "basis");
                w.basis[o] = p == 0 ? raw[o] / 255.0f : (raw[o] - 127.0f) / w.range[p - 1];
            }
    }
}

DziIndex parseDzi(std::string_view view, const std::string& file) {
    const std::string text(view);
    DziIndex d;
    const std::size_t fmt = text.find("Format=\"");
    if (fmt == std::string::npos) throw Error("missing attribute", file, "Format");
    const std::size_t end = text.find('"', fmt + 8);
    if (end == std::string::npos) throw Error("malformed attribute", file, "Format");
    d.format = text.substr(fmt + 8, end - fmt - 8);
    if (d.format != "jpg" && d.format != "jpeg")
        throw Error("unsupported tile format '" + d.format + "'", file, "Format");
    d.tileSize = xmlAttribute(text, "TileSize", file);
    d.overlap = xmlAttribute(text, "Overlap", file);
    d.width = xmlAttribute(text, "Width", file);
    d.height = xmlAttribute(text, "Height", file);
    if (d.tileSize < 1 || d.tileSize > 1 << 14) throw Error("out of range", file, "TileSize");
    if (d.overlap > d.tileSize) throw Error("out of range", file, "Overlap");
    if (d.width < 1 || d.width > kMaxSide || d.height < 1 || d.height > kMaxSide)
        throw Error("out of range", file, "Width");
    return d;
}

TziIndex parseTzi(std::string_view text, const std::string& file, std::uint64_t size, bool interleaved, int minStride) {
    const Value doc = detail::json::parse(text, file);
    if (!doc.isObject()) throw Error("must hold an object", file);
    TziIndex t;
    t.tileSize = integer(member(doc, "tilesize", file), file, "tilesize", 1, 1 << 14);
    t.overlap = doc.find("overlap") ? integer(*doc.find("overlap"), file, "overlap", 0, t.tileSize) : 0;
    t.width = integer(member(doc, "width", file), file, "width", 1, kMaxSide);
    t.height = integer(member(doc, "height", file), file, "height", 1, kMaxSide);
    t.levels = integer(member(doc, "nlevels", file), file, "nlevels", 1, 40);
    const std::vector<PyramidLevel> levels = webPyramid(t.width, t.height, t.tileSize, t.levels);
    if (levels.front().tilesX != 1 || levels.front().tilesY != 1)
        throw Error("level 0 is not a single tile", file, "nlevels");
    if (interleaved) t.stride = integer(member(doc, "stride", file), file, "stride", 1, kMaxPlanes);
    if (t.stride < minStride)
        throw Error("stride " + std::to_string(t.stride) + " holds fewer than the " + std::to_string(minStride) +
                        " JPEGs of nplanes",
                    file, "stride");
    const std::size_t expected = webTileCount(levels) * std::size_t(t.stride) + 1;
    const Value& off = member(doc, "offsets", file);
    if (!off.isArray() || off.size() != expected)
        throw Error("must hold " + std::to_string(expected) + " offsets (tiles + 1)", file, "offsets");
    if (!off.array.empty()) throw Error("holds a non-offset", file, "offsets");
    t.offsets.reserve(expected);
    for (const double number : off.numbers) {
        if (number < 0 || number != std::floor(number) || number > 1e18)
            throw Error("holds a non-offset", file, "offsets");
        const std::uint64_t o = std::uint64_t(number);
        if (!t.offsets.empty() && o < t.offsets.back()) throw Error("not in increasing order", file, "offsets");
        if (o > size)
            throw Error(
                "offset " + std::to_string(o) + " is beyond the end of the .tzb (" + std::to_string(size) + " bytes)",
                file, "offsets");
        t.offsets.push_back(o);
    }
    return t;
}

}  // namespace detail

namespace {

void parseInfo(const std::string& file, WebRti& w) { detail::parseWebInfo(readText(file, 64u << 20), file, w); }

// One JPEG's RGB pixels at full resolution, whatever the layout.
class PlaneSource {
public:
    virtual ~PlaneSource() = default;
    /// Checks every index and header against the files (before anything large is allocated).
    virtual void check(const WebRti& w) = 0;
    /// Fills rgb[(y * w + x) * 3 + c] with JPEG j.
    virtual void read(const WebRti& w, int j, std::uint8_t* rgb, const Exec& exec) = 0;
};

std::string planeName(int j) { return "plane_" + std::to_string(j); }

std::vector<std::uint8_t> readRange(const fs::path& file, std::uint64_t begin, std::uint64_t end) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw Error("cannot open", file.string());
    std::vector<std::uint8_t> out(std::size_t(end - begin));
    in.seekg(std::streamoff(begin));
    in.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size()));
    if (!in) throw Error("ends before byte " + std::to_string(end), file.string());
    return out;
}

void requireFile(const fs::path& p, const std::string& why) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) throw Error("missing (" + why + ")", p.string());
}

class ImageSource : public PlaneSource {
public:
    explicit ImageSource(fs::path dir) : dir_(std::move(dir)) {}
    void check(const WebRti& w) override {
        for (int j = 0; j < w.jpegCount(); ++j) {
            const fs::path p = dir_ / (planeName(j) + ".jpg");
            requireFile(p,
                        "nplanes " + std::to_string(w.nplanes) + " needs " + std::to_string(w.jpegCount()) + " JPEGs");
            const std::vector<std::uint8_t> head = readRange(p, 0, std::min<std::uint64_t>(fs::file_size(p), 1 << 16));
            int jw = 0, jh = 0;
            detail::rgbJpegSize(head, jw, jh, p.string());
            if (jw != w.width || jh != w.height)
                throw Error("is " + std::to_string(jw) + "x" + std::to_string(jh) + ", info.json says " +
                                std::to_string(w.width) + "x" + std::to_string(w.height),
                            p.string(), "width");
        }
    }
    void read(const WebRti& w, int j, std::uint8_t* rgb, const Exec&) override {
        const fs::path p = dir_ / (planeName(j) + ".jpg");
        detail::decodeRgbJpeg(readFileBytes(p.string()), w.width, w.height, rgb, p.string());
    }

private:
    fs::path dir_;
};

// A tile pyramid: where tile (x, y) of the finest level of JPEG j is, and its geometry.
class TiledSource : public PlaneSource {
public:
    void read(const WebRti& w, int j, std::uint8_t* rgb, const Exec& exec) override {
        const detail::PyramidLevel& L = levels_.back();
        const std::int64_t tiles = std::int64_t(L.tilesX) * L.tilesY;
        detail::parallelFor(tiles, 1, exec, [&](std::int64_t t0, std::int64_t t1) {
            for (std::int64_t t = t0; t < t1; ++t) {
                const int tx = int(t % L.tilesX), ty = int(t / L.tilesX);
                const int x0 = tx * tileSize_, y0 = ty * tileSize_;
                const int cw = std::min(tileSize_, w.width - x0), ch = std::min(tileSize_, w.height - y0);
                const int left = tx > 0 ? overlap_ : 0, top = ty > 0 ? overlap_ : 0;
                const int jw = cw + left + (tx + 1 < L.tilesX ? overlap_ : 0);
                const int jh = ch + top + (ty + 1 < L.tilesY ? overlap_ : 0);
                std::string name;
                const std::vector<std::uint8_t> bytes = tile(j, tx, ty, name);
                std::vector<std::uint8_t> px(std::size_t(jw) * jh * 3);
                detail::decodeRgbJpeg(bytes, jw, jh, px.data(), name);
                for (int y = 0; y < ch; ++y)
                    std::copy_n(px.data() + (std::size_t(y + top) * jw + left) * 3, std::size_t(cw) * 3,
                                rgb + (std::size_t(y0 + y) * w.width + x0) * 3);
            }
        });
    }

protected:
    virtual std::vector<std::uint8_t> tile(int j, int x, int y, std::string& name) = 0;
    void checkGeometry(const std::string& file, int tileSize, int overlap) {
        if (tileSize < 1 || tileSize > 1 << 14) throw Error("out of range", file, "tilesize");
        if (overlap < 0 || overlap > tileSize) throw Error("out of range", file, "overlap");
        tileSize_ = tileSize;
        overlap_ = overlap;
    }
    int tileSize_ = 256, overlap_ = 0;
    std::vector<detail::PyramidLevel> levels_;
};

class DeepZoomSource : public TiledSource {
public:
    explicit DeepZoomSource(fs::path dir) : dir_(std::move(dir)) {}
    void check(const WebRti& w) override {
        for (int j = 0; j < w.jpegCount(); ++j) {
            const fs::path p = dir_ / (planeName(j) + ".dzi");
            requireFile(p, "deepzoom plane");
            const std::string file = p.string();
            const detail::DziIndex d = detail::parseDzi(readText(p, 1 << 16), file);
            if (j == 0)
                suffix_ = d.format, checkGeometry(file, d.tileSize, d.overlap);
            else if (d.format != suffix_ || d.tileSize != tileSize_ || d.overlap != overlap_)
                throw Error("differs between planes", file, "TileSize");
            if (d.width != w.width || d.height != w.height)
                throw Error("is " + std::to_string(d.width) + "x" + std::to_string(d.height) + ", info.json says " +
                                std::to_string(w.width) + "x" + std::to_string(w.height),
                            file, "Width");
        }
        levels_ = detail::webPyramid(w.width, w.height, tileSize_, detail::webLevelCount(w.width, w.height, tileSize_));
        // Every tile of the finest level must be there before the planes are allocated.
        const detail::PyramidLevel& L = levels_.back();
        for (int j = 0; j < w.jpegCount(); ++j)
            for (int y = 0; y < L.tilesY; ++y)
                for (int x = 0; x < L.tilesX; ++x) requireFile(tilePath(j, x, y), "a tile of the finest level");
    }

private:
    fs::path tilePath(int j, int x, int y) const {
        return dir_ / (planeName(j) + "_files") / std::to_string(levels_.size() - 1) /
               (std::to_string(x) + "_" + std::to_string(y) + "." + suffix_);
    }
    std::vector<std::uint8_t> tile(int j, int x, int y, std::string& name) override {
        const fs::path p = tilePath(j, x, y);
        name = p.string();
        return readFileBytes(name);
    }
    fs::path dir_;
    std::string suffix_ = "jpg";
};

// A .tzi index: the pyramid and the byte offsets of its tiles in the .tzb.
struct TarIndex {
    fs::path tzb;
    std::vector<std::uint64_t> offsets;
};

// TarZoom (one .tzi/.tzb per JPEG) and ITarZoom (one interleaved pair, `stride` JPEGs per tile).
class TarZoomSource : public TiledSource {
public:
    TarZoomSource(fs::path dir, bool interleaved) : dir_(std::move(dir)), interleaved_(interleaved) {}
    void check(const WebRti& w) override {
        const int files = interleaved_ ? 1 : w.jpegCount();
        for (int j = 0; j < files; ++j) {
            const std::string base = interleaved_ ? "planes" : planeName(j);
            const fs::path tzi = dir_ / (base + ".tzi");
            requireFile(tzi, interleaved_ ? "itarzoom index" : "tarzoom plane");
            const std::string file = tzi.string();
            TarIndex index;
            index.tzb = dir_ / (base + ".tzb");
            requireFile(index.tzb, "tiles of " + file);
            detail::TziIndex t = detail::parseTzi(readText(tzi, 256u << 20), file, fs::file_size(index.tzb),
                                                  interleaved_, interleaved_ ? w.jpegCount() : 1);
            if (j == 0)
                checkGeometry(file, t.tileSize, t.overlap);
            else if (t.tileSize != tileSize_ || t.overlap != overlap_)
                throw Error("differs between planes", file, "tilesize");
            if (t.width != w.width || t.height != w.height)
                throw Error("is " + std::to_string(t.width) + "x" + std::to_string(t.height) + ", info.json says " +
                                std::to_string(w.width) + "x" + std::to_string(w.height),
                            file, "width");
            if (j > 0 && t.levels != int(levels_.size())) throw Error("differs between planes", file, "nlevels");
            levels_ = detail::webPyramid(w.width, w.height, t.tileSize, t.levels);
            stride_ = t.stride;
            index.offsets = std::move(t.offsets);
            indexes_.push_back(std::move(index));
        }
    }

private:
    std::vector<std::uint8_t> tile(int j, int x, int y, std::string& name) override {
        const detail::PyramidLevel& L = levels_.back();
        const std::size_t t = L.firstTile + std::size_t(y) * L.tilesX + std::size_t(x);
        const TarIndex& index = indexes_[interleaved_ ? 0 : std::size_t(j)];
        const std::size_t k = interleaved_ ? t * std::size_t(stride_) + std::size_t(j) : t;
        name = index.tzb.string() + " (tile " + std::to_string(x) + "," + std::to_string(y) +
               (interleaved_ ? ", plane image " + std::to_string(j) : std::string()) + ")";
        if (index.offsets[k + 1] == index.offsets[k]) throw Error("tile is empty", name);
        return readRange(index.tzb, index.offsets[k], index.offsets[k + 1]);
    }
    fs::path dir_;
    bool interleaved_;
    int stride_ = 1;
    std::vector<TarIndex> indexes_;
};

std::unique_ptr<PlaneSource> sourceFor(const fs::path& dir, WebLayout& layout) {
    std::error_code ec;
    if (fs::exists(dir / "plane_0.jpg", ec)) {
        layout = WebLayout::Image;
        return std::make_unique<ImageSource>(dir);
    }
    if (fs::exists(dir / "planes.tzi", ec)) {
        layout = WebLayout::ITarZoom;
        return std::make_unique<TarZoomSource>(dir, true);
    }
    if (fs::exists(dir / "plane_0.tzi", ec)) {
        layout = WebLayout::TarZoom;
        return std::make_unique<TarZoomSource>(dir, false);
    }
    if (fs::exists(dir / "plane_0.dzi", ec)) {
        layout = WebLayout::DeepZoom;
        return std::make_unique<DeepZoomSource>(dir);
    }
    throw Error("holds no planes (plane_0.jpg, planes.tzi, plane_0.tzi or plane_0.dzi)", dir.string());
}

fs::path folderOf(const std::string& path) {
    std::error_code ec;
    const fs::path p(path);
    if (fs::is_directory(p, ec)) return p;
    return p.parent_path().empty() ? fs::path(".") : p.parent_path();
}

}  // namespace

bool isWebRtiPath(const std::string& path) {
    std::error_code ec;
    const fs::path p(path);
    if (fs::is_directory(p, ec)) return fs::is_regular_file(p / "info.json", ec);
    return p.filename() == "info.json";
}

namespace {
WebRti readInfo(const std::string& path, std::unique_ptr<PlaneSource>& source) {
    const fs::path dir = folderOf(path);
    const fs::path info = dir / "info.json";
    requireFile(info, "a web RTI folder holds info.json");
    WebRti w;
    parseInfo(info.string(), w);
    source = sourceFor(dir, w.layout);
    source->check(w);
    return w;
}
}  // namespace

WebRti readWebRtiInfo(const std::string& path) {
    std::unique_ptr<PlaneSource> source;
    return readInfo(path, source);
}

WebRti readWebRti(const std::string& path, const Exec& exec) {
    std::unique_ptr<PlaneSource> source;
    WebRti w = readInfo(path, source);
    std::vector<std::uint8_t> rgb;
    const std::size_t n = w.pixelCount();
    detail::allocateOrRefuse(
        [&] {
            w.planes.assign(std::size_t(w.nplanes) * n, 0.0f);
            rgb.resize(n * 3);
        },
        (4 * std::uint64_t(w.nplanes) + 3) * n,
        "a " + std::to_string(w.width) + "x" + std::to_string(w.height) + " web RTI of " + std::to_string(w.nplanes) +
            " planes",
        path);
    for (int j = 0; j < w.jpegCount(); ++j) {
        source->read(w, j, rgb.data(), exec);
        for (int c = 0; c < 3 && 3 * j + c < w.nplanes; ++c) {
            const int p = 3 * j + c;
            const float s = w.scale[std::size_t(p)], b = w.bias[std::size_t(p)];
            float* dst = w.plane(p);
            for (std::size_t k = 0; k < n; ++k) dst[k] = (float(rgb[k * 3 + std::size_t(c)]) / 255.0f - b) * s;
        }
    }
    return w;
}

}  // namespace ptm
