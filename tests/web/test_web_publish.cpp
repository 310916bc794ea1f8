// SPDX-License-Identifier: Apache-2.0
// Publishing: round trips through every layout, every colourspace against the independent
// OpenLIME reference, the fidelity target on a real PTM, safe replacement, bad tiled folders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include "openlime_reference.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/reflectance.hpp"
#include "ptm/relight.hpp"
#include "ptm/web_rti.hpp"
#include "ptm_test/synthetic.hpp"
#include "ptm_test/test_data.hpp"
#include "web_helpers.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace ::ptm::test;

namespace {

struct Folder {
    ptm::test::TempDir root{"web-publish"};
};

ptm::PublishParams layout(ptm::WebLayout l, int tile = 64) {
    ptm::PublishParams o;
    o.layout = l;
    o.tileSize = tile;
    return o;
}

const ptm::WebLayout kTiled[] = {ptm::WebLayout::DeepZoom, ptm::WebLayout::TarZoom, ptm::WebLayout::ITarZoom};

}  // namespace

// Tiles of a multiple of 8 pixels hold the same 8x8 blocks as the whole image: every layout
// reads back the same planes, and they relight like the source.
TEST(WebPublish, EveryLayoutReadsBackTheSamePlanes) {
    Folder f;
    const ptm::Ptm src = ::ptm::test::smoothPtm(300, 200, ptm::PtmFormat::Lrgb);
    const ptm::WebRti web = ptm::webFromPtm(src);
    ptm::publishWebRti(web, (f.root / "image").string(), layout(ptm::WebLayout::Image));
    const ptm::WebRti image = ptm::readWebRti((f.root / "image").string());
    EXPECT_EQ(image.layout, ptm::WebLayout::Image);
    for (auto [x, y] : sixteenLights())
        EXPECT_GE(psnr(ptm::relight8(src, lightOf(x, y)).pixels, ptm::relightWeb8(image, lightOf(x, y)).pixels), 40.0);
    for (ptm::WebLayout l : kTiled) {
        const fs::path dir = f.root / ptm::webLayoutName(l);
        ptm::publishWebRti(src, dir.string(), layout(l));  // from the PTM's own planes: the same folder
        const ptm::WebRti tiled = ptm::readWebRti(dir.string());
        EXPECT_EQ(tiled.layout, l);
        EXPECT_EQ(tiled.planes, image.planes) << ptm::webLayoutName(l);
    }
    // 300 pixels in tiles of 64: OpenLIME counts 4 levels (64 * 2^3 >= 300), the coarsest one tile.
    EXPECT_TRUE(fs::exists(f.root / "deepzoom/plane_0_files/3/4_3.jpg"));
    EXPECT_TRUE(fs::exists(f.root / "deepzoom/plane_0_files/0/0_0.jpg"));
    EXPECT_FALSE(fs::exists(f.root / "deepzoom/plane_0_files/4"));
    const std::string tzi = readFile(f.root / "tarzoom/plane_0.tzi");
    EXPECT_NE(tzi.find("\"nlevels\": 4"), std::string::npos) << tzi;
    EXPECT_NE(readFile(f.root / "itarzoom/planes.tzi").find("\"stride\": 3"), std::string::npos);
}

// A coarse level is the box-filtered image of the finer one (the models are linear).
TEST(WebPublish, CoarseLevelsAreDownsampledCoefficients) {
    Folder f;
    const ptm::WebRti web = ptm::webFromPtm(::ptm::test::smoothPtm(256, 128, ptm::PtmFormat::Rgb));
    ptm::publishWebRti(web, (f.root / "dz").string(), layout(ptm::WebLayout::DeepZoom, 128));
    int w = 0, h = 0;
    const auto coarse = decodeJpeg(f.root / "dz/plane_0_files/0/0_0.jpg", w, h);
    ASSERT_EQ(w, 128);  // 256 in tiles of 128: two levels, the coarse one half the size
    ASSERT_EQ(h, 64);
    const ReferenceFolder info = [&] {
        ReferenceFolder r;
        const std::string s = readFile(f.root / "dz/info.json");
        r.scale = arrayOf(s, "scale");
        r.bias = arrayOf(s, "bias");
        return r;
    }();
    double worst = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double mean = 0;
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) mean += web.plane(0)[std::size_t(2 * y + dy) * 256 + 2 * x + dx] / 4;
            const double stored = (coarse[(std::size_t(y) * w + x) * 3] / 255.0 - info.bias[0]) * info.scale[0];
            worst = std::max(worst, std::abs(stored - mean));
        }
    EXPECT_LT(worst, 4 * info.scale[0] / 255) << "JPEG and rounding error only";
}

namespace {

// A web RTI of `type` / `cs` with smooth random planes and, for the PCA types, a random byte basis.
ptm::WebRti syntheticWeb(ptm::WebType type, ptm::WebColourspace cs, int nplanes, unsigned seed) {
    ptm::WebRti w;
    w.width = 96;
    w.height = 64;
    w.type = type;
    w.colourspace = cs;
    w.nplanes = nplanes;
    w.scale.assign(std::size_t(nplanes), 1.0f);
    w.bias.assign(std::size_t(nplanes), 0.0f);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    w.planes.resize(std::size_t(nplanes) * w.pixelCount());
    for (int p = 0; p < nplanes; ++p) {
        const float a = u(rng) * 0.1f, b = u(rng) * 0.1f, c = u(rng) * 6, mid = p < 3 ? 0.6f : (u(rng) - 0.5f) * 0.4f;
        for (int y = 0; y < w.height; ++y)
            for (int x = 0; x < w.width; ++x)
                w.plane(p)[std::size_t(y) * w.width + x] = mid + 0.2f * std::sin(a * x + b * y + c);
    }
    for (int i = 0; i < 12; ++i) {  // lights for rbf
        const float phi = float(i) * 0.52f, r = 0.2f + 0.06f * float(i % 5);
        w.lights.insert(w.lights.end(), {r * std::cos(phi), r * std::sin(phi), std::sqrt(1 - r * r)});
    }
    if (cs == ptm::WebColourspace::Mrgb || cs == ptm::WebColourspace::Mycc) {
        w.range.assign(std::size_t(nplanes), 300.0f);
        if (type == ptm::WebType::Bilinear) w.resolution = 5;
        const std::size_t dims = std::size_t(w.dimensions());
        std::uniform_int_distribution<int> byte(0, 255), meanByte(100, 160);
        for (std::size_t o = 0; o < (std::size_t(nplanes) + 1) * dims * 3; ++o) {
            const bool mean = o < dims * 3;
            const int b = mean ? meanByte(rng) : byte(rng);
            w.basis.push_back(mean ? float(b) / 255.0f : (float(b) - 127.0f) / w.range[o / (dims * 3) - 1]);
        }
    }
    if (cs == ptm::WebColourspace::Mycc) w.yccPlanes = {1, 1, nplanes - 2};
    return w;
}

}  // namespace

TEST(WebPublish, EveryTypeAndColourspaceRelightsAsOpenLime) {
    struct Case {
        ptm::WebType type;
        ptm::WebColourspace cs;
        int nplanes;
    };
    const Case cases[] = {
        {ptm::WebType::Ptm, ptm::WebColourspace::Lrgb, 9},      {ptm::WebType::Ptm, ptm::WebColourspace::Rgb, 18},
        {ptm::WebType::Hsh, ptm::WebColourspace::Rgb, 27},      {ptm::WebType::Hsh, ptm::WebColourspace::Lrgb, 12},
        {ptm::WebType::Sh, ptm::WebColourspace::Rgb, 27},       {ptm::WebType::Rbf, ptm::WebColourspace::Mrgb, 9},
        {ptm::WebType::Bilinear, ptm::WebColourspace::Mrgb, 8}, {ptm::WebType::Rbf, ptm::WebColourspace::Mycc, 6},
        {ptm::WebType::Bilinear, ptm::WebColourspace::Mycc, 9},
    };
    Folder f;
    unsigned seed = 1;
    for (const Case& c : cases) {
        const ptm::WebRti w = syntheticWeb(c.type, c.cs, c.nplanes, seed++);
        const fs::path dir = f.root / (std::string(ptm::webTypeName(c.type)) + "_" + ptm::webColourspaceName(c.cs));
        ptm::publishWebRti(w, dir.string(), layout(ptm::WebLayout::Image));
        const ptm::WebRti back = ptm::readWebRti(dir.string());
        const ReferenceFolder ref = loadReference(dir);
        for (auto [x, y] : sixteenLights())
            EXPECT_LE(maxDifference(ptm::relightWeb8(back, lightOf(x, y)).pixels, referenceRelight(ref, x, y)), 1)
                << dir << " light " << x << "," << y;
        // Re-laid out as tarzoom, the folder reads back to the same planes.
        ptm::publishWebRti(back, (dir.string() + "_tz"), layout(ptm::WebLayout::TarZoom, 32));
        const ptm::WebRti relaid = ptm::readWebRti(dir.string() + "_tz");
        EXPECT_EQ(relaid.basis.size(), back.basis.size());
        for (auto [x, y] : sixteenLights())
            EXPECT_GE(
                psnr(ptm::relightWeb8(relaid, lightOf(x, y)).pixels, ptm::relightWeb8(back, lightOf(x, y)).pixels),
                40.0)
                << dir;
    }
}

// The fidelity target, on the real tablet: the published folder relit with OpenLIME's
// formulas within 40 dB of ptmkit's relighting of the source, over 16 lights, at the default quality.
TEST(WebPublish, FidelityOnRealPtm) {
    PTMKIT_REQUIRE_DATA(path, "ptm/tablet1.ptm");
    Folder f;
    const ptm::Ptm src = ptm::readPtm(path);
    ptm::publishWebRti(src, (f.root / "tablet").string());
    const ReferenceFolder ref = loadReference(f.root / "tablet");
    double worst = 99;
    for (auto [x, y] : sixteenLights())
        worst = std::min(worst, psnr(ptm::relight8(src, lightOf(x, y)).pixels, referenceRelight(ref, x, y)));
    EXPECT_GE(worst, 40.0);
    std::uintmax_t bytes = 0;
    for (const auto& e : fs::directory_iterator(f.root / "tablet")) bytes += e.file_size();
    ptm::WriteParams o;
    o.format = ptm::FileFormat::JpegLrgb;
    o.jpegQuality = 95;
    const std::size_t ptmBytes = ptm::encodePtm(src, o).size();
    std::printf(
        "tablet1 published (image, q95): worst PSNR %.2f dB over 16 lights, %ju bytes; JPEG_LRGB .ptm q95: %zu bytes\n",
        worst, bytes, ptmBytes);
    RecordProperty("worst_psnr_db", std::to_string(worst));
    RecordProperty("web_bytes", std::to_string(bytes));
    RecordProperty("ptm_jpeg_lrgb_bytes", std::to_string(ptmBytes));
}

TEST(WebPublish, RefusesForeignFoldersAndReplacesPublications) {
    Folder f;
    const ptm::WebRti web = ptm::webFromPtm(::ptm::test::smoothPtm(64, 48, ptm::PtmFormat::Lrgb));
    const fs::path foreign = f.root / "photos";
    fs::create_directories(foreign);
    writeFile(foreign / "holiday.jpg", "precious");
    EXPECT_THROW(ptm::publishWebRti(web, foreign.string()), ptm::Error);
    EXPECT_EQ(readFile(foreign / "holiday.jpg"), "precious");

    const fs::path dest = f.root / "pub";
    ptm::publishWebRti(web, dest.string(), layout(ptm::WebLayout::TarZoom, 32));
    ASSERT_TRUE(fs::exists(dest / "plane_0.tzb"));
    ptm::publishWebRti(web, dest.string());  // a previous publication is replaced whole
    EXPECT_TRUE(fs::exists(dest / "plane_0.jpg"));
    EXPECT_FALSE(fs::exists(dest / "plane_0.tzb"));

    // A failure while publishing leaves the previous publication and nothing else.
    ptm::PublishParams failing;
    failing.layout = ptm::WebLayout::DeepZoom;
    failing.tileSize = 32;
    failing.addFiles = [](const std::string& staging) {
        writeFile(fs::path(staging) / "index.html", "<html>");
        throw ptm::Error("disk full", staging);
    };
    failing.extraNames = {"index.html"};
    EXPECT_THROW(ptm::publishWebRti(web, dest.string(), failing), ptm::Error);
    EXPECT_TRUE(fs::exists(dest / "plane_0.jpg"));
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(f.root)) ++entries;
    EXPECT_EQ(entries, 2u) << "photos and pub only";
    // The hook's files are part of the publication, and replaceable next time.
    failing.addFiles = [](const std::string& staging) { writeFile(fs::path(staging) / "index.html", "<html>"); };
    ptm::publishWebRti(web, dest.string(), failing);
    EXPECT_TRUE(fs::exists(dest / "index.html"));
    ptm::publishWebRti(web, dest.string(), failing);
    // Without naming it, index.html is foreign.
    EXPECT_THROW(ptm::publishWebRti(web, dest.string()), ptm::Error);
}

namespace {
void expectReadError(const fs::path& dir, const std::string& hint) {
    try {
        ptm::readWebRti(dir.string());
        ADD_FAILURE() << "no error, expected one mentioning " << hint;
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find(hint), std::string::npos) << e.what();
    }
}
void replaceIn(const fs::path& p, const std::string& from, const std::string& to) {
    std::string s = readFile(p);
    const std::size_t at = s.find(from);
    ASSERT_NE(at, std::string::npos) << from << " in " << p;
    s.replace(at, from.size(), to);
    writeFile(p, s);
}
}  // namespace

TEST(WebPublish, BadTiledFolders) {
    Folder f;
    const ptm::WebRti web = ptm::webFromPtm(::ptm::test::smoothPtm(100, 70, ptm::PtmFormat::Lrgb));
    auto fresh = [&](ptm::WebLayout l) {
        const fs::path dir = f.root / ptm::webLayoutName(l);
        fs::remove_all(dir);
        ptm::publishWebRti(web, dir.string(), layout(l, 32));
        return dir;
    };
    {  // offsets beyond the .tzb
        const fs::path d = fresh(ptm::WebLayout::TarZoom);
        const std::string size = std::to_string(fs::file_size(d / "plane_1.tzb"));
        replaceIn(d / "plane_1.tzi", size + "]", std::to_string(fs::file_size(d / "plane_1.tzb") + 999) + "]");
        expectReadError(d, "beyond the end");
    }
    {  // truncated .tzb
        const fs::path d = fresh(ptm::WebLayout::TarZoom);
        fs::resize_file(d / "plane_2.tzb", fs::file_size(d / "plane_2.tzb") - 100);
        expectReadError(d, "beyond the end");
    }
    {  // unordered offsets
        const fs::path d = fresh(ptm::WebLayout::TarZoom);
        replaceIn(d / "plane_0.tzi", "\"offsets\": [0,", "\"offsets\": [0,99999999,0,");
        expectReadError(d, "offsets");
    }
    {  // too few offsets for the pyramid
        const fs::path d = fresh(ptm::WebLayout::TarZoom);
        replaceIn(d / "plane_0.tzi", "\"offsets\": [0,", "\"offsets\": [");
        expectReadError(d, "offsets");
    }
    {  // an index and info.json that agree on a width the tiles do not have
        const fs::path d = fresh(ptm::WebLayout::ITarZoom);
        replaceIn(d / "planes.tzi", "\"width\": 100", "\"width\": 120");
        replaceIn(d / "info.json", "\"width\": 100", "\"width\": 120");
        expectReadError(d, "expected 24x32");  // the last tile column is 4 pixels wide, not 24
    }
    {  // itarzoom stride below the JPEG count
        const fs::path d = fresh(ptm::WebLayout::ITarZoom);
        replaceIn(d / "planes.tzi", "\"stride\": 3", "\"stride\": 2");
        expectReadError(d, "stride");
    }
    {  // deepzoom: a missing tile
        const fs::path d = fresh(ptm::WebLayout::DeepZoom);
        fs::remove(d / "plane_1_files/2/3_1.jpg");
        expectReadError(d, "3_1.jpg");
    }
    {  // deepzoom: a .dzi that disagrees with info.json
        const fs::path d = fresh(ptm::WebLayout::DeepZoom);
        replaceIn(d / "plane_2.dzi", "Width=\"100\"", "Width=\"1000000\"");
        expectReadError(d, "plane_2.dzi");
    }
    {  // deepzoom: .dzi and info.json agree on a size the tiles do not have
        const fs::path d = fresh(ptm::WebLayout::DeepZoom);
        for (int j = 0; j < 3; ++j)
            replaceIn(d / ("plane_" + std::to_string(j) + ".dzi"), "Width=\"100\"", "Width=\"90\"");
        replaceIn(d / "info.json", "\"width\": 100", "\"width\": 90");
        expectReadError(d, "expected 26x32");
    }
    {  // a truncated tile
        const fs::path d = fresh(ptm::WebLayout::DeepZoom);
        const fs::path t = d / "plane_0_files/2/1_1.jpg";
        fs::resize_file(t, fs::file_size(t) / 2);
        expectReadError(d, "1_1.jpg");
    }
}

// A PCA web RTI through Reflectance: the default mode and normals; the PTM/HSH modes are refused.
TEST(WebPublish, PcaReflectanceModes) {
    const ptm::WebRti w = syntheticWeb(ptm::WebType::Rbf, ptm::WebColourspace::Mrgb, 9, 7);
    const ptm::Reflectance r(w, "pca");
    EXPECT_TRUE(r.isWeb());
    EXPECT_FALSE(r.isPtm() || r.isRti());
    EXPECT_EQ(r.coefficientChannels(), 9);
    EXPECT_EQ(r.relight8({0.2f, 0.1f, 0.97f}).pixels, ptm::relightWeb8(w, {0.2f, 0.1f, 0.97f}).pixels);
    ptm::RelightParams p;
    p.mode = ptm::RelightMode::Normals;
    const ptm::Image8 n = r.relight8({0, 0, 1}, p);
    const std::vector<float> normals = ptm::computeNormals(w);
    for (std::size_t k = 0; k < normals.size(); ++k) ASSERT_NEAR(n.pixels[k], (normals[k] + 1) * 0.5f * 255, 0.51);
    p.mode = ptm::RelightMode::Specular;
    try {
        r.relight8({0, 0, 1}, p);
        ADD_FAILURE() << "specular on a PCA web RTI";
    } catch (const ptm::Error& e) {
        EXPECT_EQ(e.field(), "mode");
    }
    std::vector<float> row(std::size_t(w.width) * 3), direct(row.size());
    r.sample({0.3f, 0.3f, 0.9f}, 5, 6, row.data());
    ptm::relightWebRows(w, {0.3f, 0.3f, 0.9f}, 5, 6, direct.data());
    EXPECT_EQ(row, direct);
    EXPECT_THROW(ptm::relightWebRows(w, {0, 0, 0}, 0, 1, direct.data()), ptm::Error);
}

namespace {

// The range the publisher must choose for a plane of weights 1, found the obvious way: the whole
// sample sorted, every candidate's cost summed over every sampled value.
std::pair<float, float> referenceRange(const float* v, std::size_t n) {
    const std::size_t stride = std::max<std::size_t>(1, n / (1 << 16));
    std::vector<float> sample;
    for (std::size_t k = 0; k < n; k += stride) sample.push_back(v[k]);
    std::sort(sample.begin(), sample.end());
    const float lo = *std::min_element(v, v + n), hi = *std::max_element(v, v + n);
    const std::size_t m = sample.size();
    auto cost = [&](float a, float b) {
        const double step = double(b - a) / 255;
        double e = step * step * (1.0 / 12 + 1) * double(m);
        for (const float x : sample) {
            const double d = x < a ? double(a - x) : x > b ? double(x - b) : 0.0;
            e += d * d;
        }
        return e;
    };
    std::pair<float, float> best{lo, hi};
    double bestCost = cost(lo, hi);
    for (const double q : {1e-5, 1e-4, 1e-3, 3e-3, 1e-2}) {
        const std::size_t t = std::size_t(q * double(m));
        if (t == 0 || 2 * t >= m || !(sample[m - 1 - t] > sample[t])) continue;
        if (const double e = cost(sample[t], sample[m - 1 - t]); e < bestCost)
            bestCost = e, best = {sample[t], sample[m - 1 - t]};
    }
    return best;
}

}  // namespace

// The publisher sorts only the tails of each plane's sample (a histogram finds them): on planes
// whose values are uniform, skewed, tied, narrow with outliers or nearly constant it chooses the
// ranges the whole sorted sample gives.
TEST(WebPublish, RangesAreThoseOfTheWholeSortedSample) {
    Folder f;
    for (const int side : {300, 700}) {  // every pixel sampled; every 7th
        ptm::Ptm p(side, side, ptm::PtmFormat::Rgb);
        const std::size_t n = p.pixelCount();
        std::mt19937 rng{static_cast<unsigned>(side)};
        std::uniform_real_distribution<float> uniform(-1, 1);
        std::exponential_distribution<float> exponential(3);
        for (int plane = 0; plane < p.planes(); ++plane) {
            float* v = p.plane(plane);
            for (std::size_t k = 0; k < n; ++k) {
                switch (plane % 6) {
                    case 0:
                        v[k] = uniform(rng);
                        break;
                    case 1:
                        v[k] = k % 20000 == 7 ? 40.0f * uniform(rng) : 0.25f;
                        break;  // constant, outliers
                    case 2:
                        v[k] = exponential(rng);
                        break;
                    case 3:
                        v[k] = -exponential(rng) * exponential(rng);
                        break;
                    case 4:
                        v[k] = float(int(4 * uniform(rng))) / 3;
                        break;  // seven values, tied
                    default:
                        v[k] = k % 200 == 0 ? 50 * uniform(rng) : 0.01f * uniform(rng);
                        break;
                }
            }
        }
        const fs::path dir = f.root / ("ranges" + std::to_string(side));
        ptm::publishWebRti(p, dir.string());
        const ptm::WebRti web = ptm::webFromPtm(p);
        const ptm::WebRti back = ptm::readWebRtiInfo(dir.string());
        ASSERT_EQ(back.scale.size(), std::size_t(web.nplanes));
        for (int q = 0; q < web.nplanes; ++q) {
            const auto [lo, hi] = referenceRange(web.plane(q), n);
            const float scale = hi > lo ? hi - lo : 1.0f;
            EXPECT_FLOAT_EQ(back.scale[std::size_t(q)], scale) << "plane " << q << ", " << side << "²";
            EXPECT_NEAR(back.bias[std::size_t(q)], -lo / scale, 1e-6) << "plane " << q << ", " << side << "²";
        }
    }
}
