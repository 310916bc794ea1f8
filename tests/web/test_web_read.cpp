// SPDX-License-Identifier: Apache-2.0
// The core's web RTI reader and relighting on the real relight folders, against the
// independent OpenLIME reference; the JSON parser; bad folders.
#include <gtest/gtest.h>

#include <filesystem>

#include "openlime_reference.hpp"
#include "ptm/error.hpp"
#include "ptm/reflectance.hpp"
#include "ptm/relight.hpp"
#include "ptm/web_rti.hpp"
#include "ptm_test/test_data.hpp"
#include "util/json.hpp"
#include "web_helpers.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace ::ptm::test;

namespace {

void expectOpenLimeImage(const std::string& dir) {
    const ptm::Reflectance r = ptm::Reflectance::read(dir);
    ASSERT_TRUE(r.isWeb());
    const ReferenceFolder ref = loadReference(dir);
    for (auto [x, y] : sixteenLights()) {
        const ptm::Image8 ours = r.relight8(lightOf(x, y));
        const std::vector<std::uint8_t> theirs = referenceRelight(ref, x, y);
        // Float rounding of the sums may move a value across a level boundary, no further.
        EXPECT_LE(maxDifference(ours.pixels, theirs), 1) << dir << " light " << x << "," << y;
    }
}

}  // namespace

TEST(WebRead, RealPtmFolderRelightsAsOpenLime) {
    PTMKIT_REQUIRE_DATA(dir, "web/coin_ptm");
    expectOpenLimeImage(dir);
    const ptm::WebRti w = ptm::readWebRti(dir + "/info.json");
    EXPECT_EQ(w.width, 512);
    EXPECT_EQ(w.nplanes, 18);
    EXPECT_EQ(w.type, ptm::WebType::Ptm);
    EXPECT_EQ(w.layout, ptm::WebLayout::Image);
    EXPECT_TRUE(ptm::webIsPtm(w));
}

TEST(WebRead, RealHshFolderRelightsAsOpenLime) {
    PTMKIT_REQUIRE_DATA(dir, "web/coin_hsh");
    expectOpenLimeImage(dir);
    EXPECT_TRUE(ptm::webIsRti(ptm::readWebRtiInfo(dir)));
}

// The Ptm a ptm folder stores is the same polynomial: our PTM relighting gives OpenLIME's image.
TEST(WebRead, PtmFolderMapsOntoPtmExactly) {
    PTMKIT_REQUIRE_DATA(dir, "web/coin_ptm");
    const ptm::WebRti w = ptm::readWebRti(dir);
    const ptm::Ptm p = ptm::webToPtm(w);
    for (auto [x, y] : sixteenLights())
        EXPECT_LE(maxDifference(ptm::relight8(p, lightOf(x, y)).pixels, ptm::relightWeb8(w, lightOf(x, y)).pixels), 1);
    // And back: the same planes.
    const ptm::WebRti back = ptm::webFromPtm(p);
    EXPECT_EQ(back.planes, w.planes);
}

// The Rti an hsh folder stores relights as RTIViewer does, which equals OpenLIME above 0.15 rad
// of elevation up to its pi of 3.1415 (a relative 3e-5).
TEST(WebRead, HshFolderMapsOntoRti) {
    PTMKIT_REQUIRE_DATA(dir, "web/coin_hsh");
    const ptm::WebRti w = ptm::readWebRti(dir);
    const ptm::Rti r = ptm::webToRti(w);
    for (auto [x, y] : sixteenLights())
        EXPECT_LE(maxDifference(ptm::relight8(r, lightOf(x, y)).pixels, ptm::relightWeb8(w, lightOf(x, y)).pixels), 1);
}

TEST(WebRead, ModesAndNormalsOfRealFolders) {
    PTMKIT_REQUIRE_DATA(dir, "web/coin_hsh");
    const ptm::Reflectance r = ptm::Reflectance::read(dir);
    ptm::RelightParams p;
    p.mode = ptm::RelightMode::Specular;
    EXPECT_EQ(r.relight8({0.2f, 0.1f, 0.97f}, p).pixels.size(), 512u * 512 * 3);
    const std::vector<float> n = r.computeNormals();
    ASSERT_EQ(n.size(), 512u * 512 * 3);
    for (std::size_t i = 0; i < n.size(); i += 3)
        ASSERT_NEAR(n[i] * n[i] + n[i + 1] * n[i + 1] + n[i + 2] * n[i + 2], 1.0f, 1e-3f);
    // sample() is the unclamped function relight8 clamps.
    std::vector<float> s(512 * 3);
    r.sample({0.2f, 0.1f, 0.97f}, 100, 101, s.data());
    const ptm::Image8 img = r.relight8({0.2f, 0.1f, 0.97f});
    for (int x = 0; x < 512 * 3; ++x)
        EXPECT_NEAR(std::clamp(s[x], 0.0f, 1.0f) * 255, img.pixels[std::size_t(100 * 512 * 3 + x)], 0.51);
}

TEST(WebJson, StrictGrammar) {
    using ptm::detail::json::parse;
    const auto v = parse(R"( {"a": [1, -2.5e3, true, null, "x\u00e9\n"], "b": {}} )", "t");
    ASSERT_TRUE(v.isObject());
    EXPECT_EQ(v.find("a")->array.size(), 5u);
    EXPECT_EQ(v.find("a")->array[1].number, -2500);
    EXPECT_EQ(v.find("a")->array[4].string, "x\xc3\xa9\n");
    for (const char* bad : {"", "{", "[1,]", "{\"a\":1,}", "NaN", "[Infinity]", "01", "1.", "\"\\x\"", "[1] 2",
                            "{'a':1}", "\"\x01\"", "1e999", "[\"\\ud800\"]", "tru"})
        EXPECT_THROW(parse(bad, "t"), ptm::Error) << bad;
    std::string deep(100, '[');
    EXPECT_THROW(parse(deep + std::string(100, ']'), "t"), ptm::Error);
    // Numbers alone are held as doubles; a non-number after them turns them back into Values.
    const auto numbers = parse("[1, 2.5, -3]", "t");
    EXPECT_TRUE(numbers.array.empty());
    EXPECT_EQ(numbers.numbers, (std::vector<double>{1, 2.5, -3}));
    EXPECT_EQ(numbers.size(), 3u);
    const auto mixed = parse("[1, 2.5, \"x\", 4]", "t");
    ASSERT_EQ(mixed.array.size(), 4u);
    EXPECT_TRUE(mixed.numbers.empty());
    EXPECT_EQ(mixed.array[1].number, 2.5);
    EXPECT_EQ(mixed.array[3].number, 4);
    // Any count of numbers; at most 131072 other values (empty objects, members, strings).
    std::string lots = "[0";
    for (int i = 0; i < 1000000; ++i) lots += ",0";
    EXPECT_EQ(parse(lots + "]", "t").size(), 1000001u);
    const std::string ones[] = {"{}", "\"\"", "null", "[]"};
    for (const std::string& one : ones) {
        std::string many = "[" + one;
        for (int i = 0; i < 131072; ++i) many += "," + one;
        try {
            parse(many + "]", "t");
            ADD_FAILURE() << one;
        } catch (const ptm::Error& e) {
            EXPECT_NE(std::string(e.what()).find("more than 131072 values outside arrays of numbers"),
                      std::string::npos)
                << e.what();
        }
    }
    std::string members = "{\"k0\": 0";
    for (int i = 1; i < 140000; ++i) members += ", \"k" + std::to_string(i) + "\": 0";
    EXPECT_THROW(parse(members + "}", "t"), ptm::Error);
}

namespace {

// A copy of a real folder whose info.json the test rewrites.
struct BadFolder {
    ptm::test::TempDir dir;
    explicit BadFolder(const std::string& from, const std::string& name) : dir(name) {
        for (const auto& e : fs::directory_iterator(from)) fs::copy_file(e.path(), dir / e.path().filename());
        fs::permissions(dir, fs::perms::owner_all, fs::perm_options::add);
        for (const auto& e : fs::directory_iterator(dir))
            fs::permissions(e.path(), fs::perms::owner_write, fs::perm_options::add);
    }
    void edit(const std::string& from, const std::string& to) {
        std::string s = readFile(dir / "info.json");
        const std::size_t at = s.find(from);
        ASSERT_NE(at, std::string::npos) << from;
        s.replace(at, from.size(), to);
        writeFile(dir / "info.json", s);
    }
};

void expectError(const fs::path& dir, const std::string& field, const std::string& fileHint) {
    try {
        ptm::readWebRti(dir.string());
        ADD_FAILURE() << "no error for field " << field;
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find(fileHint), std::string::npos) << e.what();
        if (!field.empty()) {
            EXPECT_EQ(e.field(), field) << e.what();
        }
    }
}

}  // namespace

TEST(WebRead, BadInfoJson) {
    PTMKIT_REQUIRE_DATA(src, "web/coin_ptm");
    struct Case {
        const char* from;
        const char* to;
        const char* field;
    };
    const Case cases[] = {
        {"\"width\": 512", "\"width\": 1000000000", "width"},
        {"\"width\": 512", "\"widht\": 512", "width"},
        {"\"width\": 512", "\"width\": 512.5", "width"},
        {"\"height\": 512", "\"height\": -1", "height"},
        {"\"type\":\"ptm\"", "\"type\":\"xyz\"", "type"},
        {"\"colorspace\":\"rgb\"", "\"colorspace\":\"mrgb\"", "colorspace"},
        {"\"nplanes\": 18", "\"nplanes\": 17", "nplanes"},
        {"\"nplanes\": 18", "\"nplanes\": 1e9", "nplanes"},
        {"\"scale\": [1.3297,", "\"scale\": [", "materials[0].scale"},
        {"\"bias\": [0.00282143,", "\"bias\": [\"x\",", "materials[0].bias"},
        {"\"materials\"", "\"materiel\"", "materials"},
        {"\"format\": \"jpg\"", "\"format\": \"png\"", "format"},
    };
    for (const Case& c : cases) {
        BadFolder f(src, "bad-info");
        f.edit(c.from, c.to);
        expectError(f.dir, c.field, "info.json");
    }
    BadFolder nan(src, "bad-nan");
    nan.edit("1.3297,", "NaN,");
    expectError(nan.dir, "", "JSON syntax error");
}

TEST(WebRead, PlanesAgainstFiles) {
    PTMKIT_REQUIRE_DATA(src, "web/coin_hsh");
    {
        BadFolder f(src, "bad-missing");  // nplanes 27 needs 9 JPEGs
        fs::remove(f.dir / "plane_8.jpg");
        expectError(f.dir, "", "plane_8.jpg");
    }
    {
        BadFolder f(src, "bad-size");  // the JPEGs are 512x512
        f.edit("\"width\": 512", "\"width\": 256");
        expectError(f.dir, "width", "plane_0.jpg");
    }
    {
        BadFolder f(src, "bad-trunc");
        const std::string s = readFile(f.dir / "plane_3.jpg");
        writeFile(f.dir / "plane_3.jpg", s.substr(0, s.size() / 2));
        expectError(f.dir, "", "plane_3.jpg");
    }
    {
        BadFolder f(src, "bad-none");
        for (int j = 0; j < 9; ++j) fs::remove(f.dir / ("plane_" + std::to_string(j) + ".jpg"));
        expectError(f.dir, "", "holds no planes");
    }
}
