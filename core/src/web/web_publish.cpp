// SPDX-License-Identifier: Apache-2.0
// Publishing a web RTI folder: per-plane quantisation, the tile pyramids, the JPEGs (encoded on
// ptm::Exec's threads), info.json, and the staged folder renamed into place.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "format/quantise_kernels.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/web_rti.hpp"
#include "web/web_jpeg.hpp"
#include "web/web_layout.hpp"

namespace fs = std::filesystem;

namespace ptm {
namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out.write(text.data(), std::streamsize(text.size()));
    out.close();
    if (!out) throw Error("cannot write", p.string());
}

void writeBytes(std::ofstream& out, const std::vector<std::uint8_t>& b, const fs::path& p) {
    out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    if (!out) throw Error("cannot write", p.string());
}

// The largest share of a plane's sampled values a range may leave outside it, at each end.
constexpr double kMaxClipped = 1e-2;

// Rearranges `sample` (values in [lo, hi]) so that its first and last `tail` elements are those of
// the sorted sample, in order, the rest in no order. A histogram of the values finds the bins that
// hold the tails and only their elements are sorted: sorting (or selecting in) the whole sample
// was most of the publisher's time at 512².
void sortTails(std::vector<std::pair<float, float>>& sample, std::size_t tail, float lo, float hi) {
    constexpr int kBins = 1024;
    const std::size_t m = sample.size();
    if (2 * tail >= m || !(hi > lo)) {
        std::sort(sample.begin(), sample.end());
        return;
    }
    const double perValue = kBins / (double(hi) - double(lo));
    std::vector<std::uint16_t> bins(m);
    std::array<std::size_t, kBins> count{};
    for (std::size_t k = 0; k < m; ++k) {
        // Monotone in the value, so a lower bin holds only lower values.
        bins[k] = std::uint16_t(std::min(kBins - 1, int((double(sample[k].first) - double(lo)) * perValue)));
        ++count[bins[k]];
    }
    int lowBin = 0, highBin = kBins - 1;
    for (std::size_t c = count[0]; c < tail;) c += count[++lowBin];
    for (std::size_t c = count[kBins - 1]; c < tail;) c += count[--highBin];
    if (lowBin >= highBin) {  // the tails share a bin: a narrow distribution
        std::sort(sample.begin(), sample.end());
        return;
    }
    std::vector<std::pair<float, float>> ordered;
    ordered.reserve(m);
    for (std::size_t k = 0; k < m; ++k)
        if (bins[k] <= lowBin) ordered.push_back(sample[k]);
    std::sort(ordered.begin(), ordered.end());
    for (std::size_t k = 0; k < m; ++k)
        if (bins[k] > lowBin && bins[k] < highBin) ordered.push_back(sample[k]);
    const std::size_t highStart = ordered.size();
    for (std::size_t k = 0; k < m; ++k)
        if (bins[k] >= highBin) ordered.push_back(sample[k]);
    std::sort(ordered.begin() + std::ptrdiff_t(highStart), ordered.end());
    sample.swap(ordered);
}

// Scale and bias of each plane: the [lo, hi] mapped onto bytes 0..255 that minimises the plane's
// written error as it shows when relit, estimated on a fixed sample of pixels: values outside are
// clipped (squared distance), values inside cost the byte step² · (1/12 + 1) (rounding, and about
// one level of JPEG error). Candidates trim the sorted sample at both ends by up to 1 %; pixel
// weights are those of the relit error (an lrgb luminance plane's error shows times the colour).
void chooseQuantisation(const WebRti& web, const std::vector<const float*>& planes, std::vector<float>& scale,
                        std::vector<float>& bias, const Exec& exec) {
    const std::size_t n = web.pixelCount();
    scale.resize(planes.size());
    bias.resize(planes.size());
    const std::size_t stride = std::max<std::size_t>(1, n / (1 << 16));
    const bool lrgb = web.colourspace == WebColourspace::Lrgb;
    detail::parallelFor(std::int64_t(planes.size()), 1, exec, [&](std::int64_t p0, std::int64_t p1) {
        for (std::size_t p = std::size_t(p0); p < std::size_t(p1); ++p) {
            const float* v = planes[p];
            const detail::PlaneRange range = detail::quantiseKernels().range(v, n);
            if (!range.finite)  // name the first bad pixel
                for (std::size_t k = 0; k < n; ++k)
                    if (!std::isfinite(v[k]))
                        throw Error(
                            "plane " + std::to_string(p) + " holds a non-finite value at pixel " + std::to_string(k),
                            {}, "planes");
            const float lo = range.lo, hi = range.hi;
            std::vector<std::pair<float, float>> sample;  // (value, weight)
            sample.reserve(n / stride + 1);
            double totalWeight = 0;
            for (std::size_t k = 0; k < n; k += stride) {
                float w = 1;
                if (lrgb && p >= 3) {
                    w = 0;
                    for (int c = 0; c < 3; ++c) w += planes[std::size_t(c)][k] * planes[std::size_t(c)][k] / 3;
                }
                sample.emplace_back(v[k], w);
                totalWeight += w;
            }
            // The candidates clip at most 1 % at each end, and a value inside a range costs only the
            // step: the two tails alone, in order, decide both.
            const std::size_t m = sample.size();
            sortTails(sample, std::size_t(kMaxClipped * double(m)) + 1, lo, hi);
            auto cost = [&](float a, float b, std::size_t clipped) {
                const double step = double(b - a) / 255;
                double e = step * step * (1.0 / 12 + 1) * totalWeight;
                for (std::size_t k = 0; k < clipped; ++k) {  // the low tail, then the high one
                    const auto [x, w] = sample[k];
                    e += x < a ? w * double(a - x) * double(a - x) : 0.0;
                }
                for (std::size_t k = m - clipped; k < m; ++k) {
                    const auto [x, w] = sample[k];
                    e += x > b ? w * double(x - b) * double(x - b) : 0.0;
                }
                return e;
            };
            float bestLo = lo, bestHi = hi;
            double best = cost(lo, hi, 0);
            for (double q : {1e-5, 1e-4, 1e-3, 3e-3, kMaxClipped}) {
                const std::size_t t = std::size_t(q * double(m));
                if (t == 0 || 2 * t >= m) continue;
                const float a = sample[t].first, b = sample[m - 1 - t].first;
                if (!(b > a)) continue;
                if (const double e = cost(a, b, t); e < best) best = e, bestLo = a, bestHi = b;
            }
            const float s = bestHi > bestLo ? bestHi - bestLo : 1.0f;
            scale[p] = s;
            bias[p] = -bestLo / s;
        }
    });
}

std::string infoJson(const WebRti& w, const std::vector<float>& scale, const std::vector<float>& bias, int quality,
                     bool normals) {
    auto list = [](const std::vector<float>& v) {
        std::string s = "[";
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (i) s += ',';
            s += num(v[i]);
        }
        return s + "]";
    };
    std::string s = "{\n\"width\": " + std::to_string(w.width) + ", \"height\": " + std::to_string(w.height) +
                    ",\n\"format\": \"jpg\",\n\"type\":\"" + webTypeName(w.type) + "\",\n\"colorspace\":\"" +
                    webColourspaceName(w.colourspace) + "\",\n";
    if (w.type == WebType::Bilinear) s += "\"resolution\": " + std::to_string(w.resolution) + ",\n";
    if (w.sigma > 0) s += "\"sigma\": " + num(w.sigma) + ",\n";
    if (!w.lights.empty()) s += "\"lights\": " + list(w.lights) + ",\n";
    if (w.colourspace == WebColourspace::Mycc)
        s += "\"yccplanes\": [" + std::to_string(w.yccPlanes[0]) + "," + std::to_string(w.yccPlanes[1]) + "," +
             std::to_string(w.yccPlanes[2]) + "],\n";
    s += "\"nplanes\": " + std::to_string(w.nplanes) + ",\n\"quality\": " + std::to_string(quality) + ",\n";
    if (w.pixelSizeInMM > 0) s += "\"pixelSizeInMM\": " + num(w.pixelSizeInMM) + ",\n";
    if (normals) s += "\"normals\": true,\n";
    s += "\"materials\": [\n{\n \"scale\": " + list(scale) + ",\n \"bias\": " + list(bias);
    if (!w.range.empty()) s += ",\n \"range\": " + list(w.range);
    s += "\n}\n]";
    if (!w.basis.empty()) {
        // Back to the bytes OpenLIME dequantises: the mean * 255, the components * range + 127.
        const std::size_t per = std::size_t(w.dimensions()) * 3;
        s += ",\n\"basis\": [";
        for (std::size_t o = 0; o < w.basis.size(); ++o) {
            const std::size_t p = o / per;
            const double b = p == 0 ? w.basis[o] * 255.0 : w.basis[o] * w.range[p - 1] + 127.0;
            if (o) s += ',';
            s += std::to_string(int(std::clamp(std::lround(b), 0L, 255L)));
        }
        s += "]";
    }
    return s + "\n}\n";
}

// The three channels of one JPEG at one level: planar floats (a missing channel is nullptr, stored as 0).
struct LevelPlanes {
    int width = 0, height = 0;
    const float* channel[3] = {nullptr, nullptr, nullptr};
};

// The next coarser level: each pixel the mean of its 2x2 block (clamped at odd edges) into `out`
// (3 planes of the coarse size), which `coarse` then points at.
LevelPlanes halve(const LevelPlanes& f, std::vector<float>& out, const Exec& exec) {
    LevelPlanes c;
    c.width = std::max(1, f.width >> 1);
    c.height = std::max(1, f.height >> 1);
    const std::size_t n = std::size_t(c.width) * c.height;
    out.resize(3 * n);
    detail::parallelFor(c.height, 32, exec, [&](std::int64_t y0, std::int64_t y1) {
        for (int k = 0; k < 3; ++k) {
            const float* src = f.channel[k];
            if (!src) continue;
            float* dst = out.data() + std::size_t(k) * n;
            for (int y = int(y0); y < int(y1); ++y) {
                const float* ra = src + std::size_t(std::min(2 * y, f.height - 1)) * f.width;
                const float* rb = src + std::size_t(std::min(2 * y + 1, f.height - 1)) * f.width;
                for (int x = 0; x < c.width; ++x) {
                    const int xa = std::min(2 * x, f.width - 1), xb = std::min(2 * x + 1, f.width - 1);
                    dst[std::size_t(y) * c.width + x] = 0.25f * (ra[xa] + ra[xb] + rb[xa] + rb[xb]);
                }
            }
        }
    });
    for (int k = 0; k < 3; ++k) c.channel[k] = f.channel[k] ? out.data() + std::size_t(k) * n : nullptr;
    return c;
}

// Bytes of a level, RGB interleaved into `out`: value v of channel k stored as
// round((v / scale + bias) * 255), clamped.
void quantise(const LevelPlanes& img, const float s[3], const float b[3], std::vector<std::uint8_t>& out,
              const Exec& exec) {
    const std::int64_t n = std::int64_t(img.width) * img.height;
    out.resize(std::size_t(n) * 3);
    float mul[3], add[3];
    for (int c = 0; c < 3; ++c) mul[c] = 255.0f / s[c], add[c] = b[c] * 255.0f + 0.5f;
    detail::parallelFor(n, 1 << 16, exec, [&](std::int64_t k0, std::int64_t k1) {
        const std::size_t begin = std::size_t(k0), end = std::size_t(k1);
        std::uint8_t* o = out.data();
        if (img.channel[0] && img.channel[1] && img.channel[2]) {  // the common case, one pass
            const float *r = img.channel[0], *g = img.channel[1], *b = img.channel[2];
            for (std::size_t k = begin; k < end; ++k) {
                o[3 * k] = std::uint8_t(std::clamp(r[k] * mul[0] + add[0], 0.0f, 255.0f));
                o[3 * k + 1] = std::uint8_t(std::clamp(g[k] * mul[1] + add[1], 0.0f, 255.0f));
                o[3 * k + 2] = std::uint8_t(std::clamp(b[k] * mul[2] + add[2], 0.0f, 255.0f));
            }
            return;
        }
        for (int c = 0; c < 3; ++c) {
            const float* v = img.channel[c];
            for (std::size_t k = begin; k < end; ++k)
                o[3 * k + std::size_t(c)] = v ? std::uint8_t(std::clamp(v[k] * mul[c] + add[c], 0.0f, 255.0f)) : 0;
        }
    });
}

// The tiles of one level (row-major), each a JPEG, encoded on exec's threads.
std::vector<std::vector<std::uint8_t>> encodeTiles(const std::vector<std::uint8_t>& bytes,
                                                   const detail::PyramidLevel& L, int tileSize, int quality,
                                                   const Exec& exec) {
    std::vector<std::vector<std::uint8_t>> tiles(std::size_t(L.tilesX) * L.tilesY);
    detail::parallelFor(std::int64_t(tiles.size()), 1, exec, [&](std::int64_t t0, std::int64_t t1) {
        for (std::int64_t t = t0; t < t1; ++t) {
            const int tx = int(t % L.tilesX), ty = int(t / L.tilesX);
            const int x0 = tx * tileSize, y0 = ty * tileSize;
            const int w = std::min(tileSize, L.width - x0), h = std::min(tileSize, L.height - y0);
            tiles[std::size_t(t)] = detail::encodeRgbJpeg(bytes.data() + (std::size_t(y0) * L.width + x0) * 3, w, h,
                                                          std::size_t(L.width) * 3, quality);
        }
    });
    return tiles;
}

// Refuses a destination holding anything but a previous publication.
void checkDestination(const fs::path& dest, const PublishParams& o) {
    std::error_code ec;
    if (!fs::exists(dest, ec)) return;
    if (!fs::is_directory(dest, ec)) throw Error("exists and is not a folder; refusing to replace it", dest.string());
    for (const fs::directory_entry& e : fs::directory_iterator(dest)) {
        const std::string name = e.path().filename().string();
        if (!detail::isWebPublicationName(name, o.extraNames))
            throw Error("holds '" + name + "', which is not part of a web RTI publication; refusing to replace it",
                        dest.string());
    }
}

class Staging {
public:
    explicit Staging(const fs::path& dest) : dest_(dest) {
        std::string tag = ".";  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of +
        tag += dest.filename().string();
        tag += ".publishing.";
        tag += std::to_string(::getpid());
        path_ = (dest.parent_path().empty() ? fs::path(".") : dest.parent_path()) / tag;
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~Staging() {
        std::error_code ec;
        if (!committed_) fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }
    void commit() {
        std::error_code ec;
        fs::path old;
        if (fs::exists(dest_, ec)) {
            old = path_;
            old += ".old";
            fs::remove_all(old, ec);
            fs::rename(dest_, old);
        }
        try {
            fs::rename(path_, dest_);
        } catch (...) {
            if (!old.empty()) fs::rename(old, dest_, ec);  // put the previous publication back
            throw;
        }
        committed_ = true;
        if (!old.empty()) fs::remove_all(old, ec);
    }

private:
    fs::path dest_, path_;
    bool committed_ = false;
};

}  // namespace

namespace {

// The publisher's body: `web`'s facts, its planes at `planes` (web.nplanes of them, full size).
void publish(const WebRti& web, const std::vector<const float*>& planes, const std::string& dir, const PublishParams& o,
             const Exec& exec) {
    if (o.quality < 1 || o.quality > 100) throw Error("JPEG quality must be in 1..100", {}, "quality");
    if (o.tileSize < 16 || o.tileSize > 8192) throw Error("tile size must be in 16..8192", {}, "tileSize");
    if (web.width < 1 || web.height < 1 || web.nplanes < 1 || planes.size() != std::size_t(web.nplanes))
        throw Error("malformed web RTI (sizes disagree)", dir, "planes");
    const bool tiled = o.layout != WebLayout::Image;
    if (tiled && 2 * std::max(web.width, web.height) <= o.tileSize)
        throw Error(
            "the image fits in half a tile: OpenLIME counts no level; use --layout image or a smaller tile size", dir,
            "tileSize");
    const fs::path dest(dir);
    checkDestination(dest, o);

    std::vector<float> scale, bias;
    chooseQuantisation(web, planes, scale, bias, exec);
    const int jpegs = web.jpegCount();
    const int images = jpegs + (o.normals ? 1 : 0);
    std::vector<float> normals;
    if (o.normals) {
        WebRti copy = web;  // computeNormals relights whole planes
        copy.planes.resize(std::size_t(web.nplanes) * web.pixelCount());
        for (int p = 0; p < web.nplanes; ++p) std::copy_n(planes[std::size_t(p)], web.pixelCount(), copy.plane(p));
        normals = computeNormals(copy, exec);
        // Planar, as the levels are: x, y, z planes.
        std::vector<float> planar(normals.size());
        for (std::size_t k = 0; k < web.pixelCount(); ++k)
            for (int c = 0; c < 3; ++c) planar[std::size_t(c) * web.pixelCount() + k] = normals[k * 3 + std::size_t(c)];
        normals.swap(planar);
    }
    const int levels = tiled ? detail::webLevelCount(web.width, web.height, o.tileSize) : 1;
    const std::vector<detail::PyramidLevel> pyramid =
        detail::webPyramid(web.width, web.height, tiled ? o.tileSize : std::max(web.width, web.height), levels);

    Staging staging(dest);
    const fs::path& out = staging.path();
    // Per image, per tile (level-major): the JPEG bytes.
    std::vector<std::vector<std::vector<std::uint8_t>>> tiles(static_cast<std::size_t>(images));
    // Reused by every image: the bytes of a level and the float planes of each coarser level.
    std::vector<std::uint8_t> bytes;
    std::vector<std::vector<float>> coarse(static_cast<std::size_t>(levels));
    // Image j's channels and their ranges (three planes, or the normals' x, y, z).
    struct ImageSource {
        LevelPlanes planes;
        float scale[3] = {1, 1, 1}, bias[3] = {0, 0, 0};
    };
    const auto imageSource = [&](int j) {
        ImageSource src;
        src.planes.width = web.width;
        src.planes.height = web.height;
        for (int c = 0; c < 3; ++c) {
            const int p = 3 * j + c;
            if (j == jpegs) {
                src.scale[c] = 2.0f, src.bias[c] = 0.5f;  // (n + 1) / 2 onto 0..255
                src.planes.channel[c] = normals.data() + std::size_t(c) * web.pixelCount();
            } else if (p < web.nplanes) {
                src.scale[c] = scale[std::size_t(p)], src.bias[c] = bias[std::size_t(p)];
                src.planes.channel[c] = planes[std::size_t(p)];
            }
        }
        return src;
    };
    if (!tiled)  // one JPEG per image, which libjpeg codes on one thread: the images side by side
        detail::parallelFor(images, 1, exec, [&](std::int64_t j0, std::int64_t j1) {
            std::vector<std::uint8_t> own;
            for (std::int64_t j = j0; j < j1; ++j) {
                const ImageSource src = imageSource(int(j));
                quantise(src.planes, src.scale, src.bias, own, Exec{1, {}});
                tiles[std::size_t(j)].push_back(
                    detail::encodeRgbJpeg(own.data(), web.width, web.height, std::size_t(web.width) * 3, o.quality));
            }
        });
    for (int j = 0; j < images; ++j) {
        const std::string name = j == jpegs ? "normals" : "plane_" + std::to_string(j);
        if (tiled) {
            ImageSource src = imageSource(j);
            LevelPlanes& img = src.planes;
            std::vector<std::vector<std::vector<std::uint8_t>>> byLevel(static_cast<std::size_t>(levels));
            for (int l = levels - 1; l >= 0; --l) {
                quantise(img, src.scale, src.bias, bytes, exec);
                byLevel[std::size_t(l)] = encodeTiles(bytes, pyramid[std::size_t(l)], o.tileSize, o.quality, exec);
                if (l > 0) img = halve(img, coarse[std::size_t(l - 1)], exec);
            }
            for (auto& lv : byLevel)
                for (auto& t : lv) tiles[std::size_t(j)].push_back(std::move(t));
        }

        switch (o.layout) {
            case WebLayout::Image: {
                const fs::path p = out / (name + ".jpg");
                std::ofstream f(p, std::ios::binary);
                writeBytes(f, tiles[std::size_t(j)][0], p);
                break;
            }
            case WebLayout::DeepZoom: {
                writeText(out / (name + ".dzi"),
                          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<Image "
                          "xmlns=\"http://schemas.microsoft.com/deepzoom/2008\"\n"
                          "  Format=\"jpg\"\n  Overlap=\"0\"\n  TileSize=\"" +
                              std::to_string(o.tileSize) + "\">\n  <Size Width=\"" + std::to_string(web.width) +
                              "\" Height=\"" + std::to_string(web.height) + "\"/>\n</Image>\n");
                for (int l = 0; l < levels; ++l) {
                    const detail::PyramidLevel& L = pyramid[std::size_t(l)];
                    const fs::path ld = out / (name + "_files") / std::to_string(l);
                    fs::create_directories(ld);
                    for (int y = 0; y < L.tilesY; ++y)
                        for (int x = 0; x < L.tilesX; ++x) {
                            const fs::path p = ld / (std::to_string(x) + "_" + std::to_string(y) + ".jpg");
                            std::ofstream f(p, std::ios::binary);
                            writeBytes(f, tiles[std::size_t(j)][L.firstTile + std::size_t(y) * L.tilesX + x], p);
                        }
                }
                break;
            }
            case WebLayout::TarZoom: {
                const fs::path p = out / (name + ".tzb");
                std::ofstream f(p, std::ios::binary);
                std::string offsets = "0";
                std::uint64_t at = 0;
                for (const auto& t : tiles[std::size_t(j)]) {
                    writeBytes(f, t, p);
                    at += t.size();
                    offsets += ',';
                    offsets += std::to_string(at);
                }
                f.close();
                if (!f) throw Error("cannot write", p.string());
                writeText(out / (name + ".tzi"), "{\"tilesize\": " + std::to_string(o.tileSize) +
                                                     ", \"overlap\": 0, \"format\": \"jpg\", \"offsets\": [" + offsets +
                                                     "], \"width\": " + std::to_string(web.width) +
                                                     ", \"height\": " + std::to_string(web.height) +
                                                     ", \"nlevels\": " + std::to_string(levels) + "}\n");
                break;
            }
            case WebLayout::ITarZoom:
                break;  // written once every image is encoded
        }
        if (o.layout != WebLayout::ITarZoom) tiles[std::size_t(j)].clear();
    }
    if (o.layout == WebLayout::ITarZoom) {
        const fs::path p = out / "planes.tzb";
        std::ofstream f(p, std::ios::binary);
        std::string offsets = "0";
        std::uint64_t at = 0;
        const std::size_t count = detail::webTileCount(pyramid);
        for (std::size_t t = 0; t < count; ++t)
            for (int j = 0; j < images; ++j) {
                writeBytes(f, tiles[std::size_t(j)][t], p);
                at += tiles[std::size_t(j)][t].size();
                offsets += ',';
                offsets += std::to_string(at);
            }
        f.close();
        if (!f) throw Error("cannot write", p.string());
        writeText(out / "planes.tzi",
                  "{\"tilesize\": " + std::to_string(o.tileSize) +
                      ", \"overlap\": 0, \"format\": \"jpg\", \"mode\": \"interleaved\", \"stride\": " +
                      std::to_string(images) + ", \"offsets\": [" + offsets +
                      "], \"width\": " + std::to_string(web.width) + ", \"height\": " + std::to_string(web.height) +
                      ", \"nlevels\": " + std::to_string(levels) + "}\n");
    }
    writeText(out / "info.json", infoJson(web, scale, bias, o.quality, o.normals));
    if (o.addFiles) o.addFiles(out.string());
    staging.commit();
}

}  // namespace

void publishWebRti(const WebRti& web, const std::string& dir, const PublishParams& o, const Exec& exec) {
    if (web.planes.size() != std::size_t(web.nplanes) * web.pixelCount() ||
        web.scale.size() != std::size_t(web.nplanes))
        throw Error("malformed web RTI (sizes disagree)", dir, "planes");
    std::vector<const float*> planes;
    for (int p = 0; p < web.nplanes; ++p) planes.push_back(web.plane(p));
    publish(web, planes, dir, o, exec);
}

void publishWebRti(const Ptm& ptm, const std::string& dir, const PublishParams& o, const Exec& exec) {
    // The facts of webFromPtm, with the PTM's own planes (no copy).
    WebRti meta = webFromPtm(Ptm(1, 1, ptm.kind()));
    meta.width = ptm.width();
    meta.height = ptm.height();
    meta.planes.clear();
    std::vector<const float*> planes(std::size_t(meta.nplanes));
    for (int p = 0; p < meta.nplanes; ++p) planes[std::size_t(p)] = ptm.plane(webPlaneSource(ptm.kind(), p));
    publish(meta, planes, dir, o, exec);
}

}  // namespace ptm
