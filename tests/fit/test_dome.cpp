// SPDX-License-Identifier: Apache-2.0
// relight's .dome files: reading what relight writes, writing and reading back, strict JSON,
// bad input naming the member and the light, and the lamps they give the fit.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "ptm/error.hpp"
#include "ptm/lights.hpp"
#include "ptm_test/temp_dir.hpp"

using namespace ptm;

namespace {

// The layout relight's Dome::toJson writes (Qt's indented JSON), three lights.
const char* kRelightDome = R"({
    "directions": [
        { "x": 0.5, "y": 0, "z": 0.8660254 },
        { "x": 0, "y": -0.5, "z": 0.8660254 },
        { "x": -0.2, "y": 0.1, "z": 0.97 }
    ],
    "domeDiameter": 600,
    "imageWidth": 150,
    "label": "test dome",
    "ledAdjust": [
        { "b": 1, "g": 1, "r": 1.1 },
        { "b": 0.9, "g": 1, "r": 1 },
        { "b": 1, "g": 1.05, "r": 1 }
    ],
    "lightConfiguration": "spherical",
    "notes": "",
    "positions3d": [
    ],
    "positionsSphere": [
        { "x": 150, "y": 0, "z": 259.8 }
    ],
    "verticalOffset": 20
}
)";

std::string errorOf(const std::string& text) {
    try {
        parseDome(text, "d.dome");
    } catch (const Error& e) {
        return e.what();
    }
    return "accepted";
}

TEST(Dome, ReadsRelightsLayout) {
    const Dome d = parseDome(kRelightDome, "d.dome");
    EXPECT_EQ(d.label, "test dome");
    EXPECT_EQ(d.imageWidth, 150);
    EXPECT_EQ(d.domeDiameter, 600);
    EXPECT_EQ(d.verticalOffset, 20);
    EXPECT_EQ(d.lightConfiguration, DomeLights::Spherical);
    ASSERT_EQ(d.directions.size(), 3u);
    EXPECT_NEAR(d.directions[2].x, -0.2 / std::sqrt(0.04 + 0.01 + 0.97 * 0.97), 1e-6);  // normalised
    ASSERT_EQ(d.ledAdjust.size(), 3u);
    EXPECT_FLOAT_EQ(d.ledAdjust[0][0], 1.1f);
    EXPECT_FLOAT_EQ(d.ledAdjust[1][2], 0.9f);
    const auto lamps = domeNearLights(d, 3, "d.dome");
    ASSERT_TRUE(lamps);
    EXPECT_EQ(lamps->imageWidth, 150);
    // Spherical: direction · diameter/2 + (0, 0, verticalOffset).
    EXPECT_NEAR(lamps->positions[0].x, 150, 1e-3);
    EXPECT_NEAR(lamps->positions[0].z, 300 * 0.8660254 + 20, 1e-3);
}

TEST(Dome, WritesWhatItReads) {
    Dome d;
    d.label = "a \"quoted\" label\n";
    d.imageWidth = 123.25;
    d.domeDiameter = 0;
    d.lightConfiguration = DomeLights::Lights3d;
    d.positions3d = {{1.5f, -2, 300}, {0.1f, 0.2f, 0.3f}};
    d.directions = {normalized({1, 2, 3}), normalized({-1, 0, 2})};
    d.ledAdjust = {{1, 1, 1}, {0.5f, 2, 1.25f}};
    const Dome back = parseDome(formatDome(d), "w.dome");
    EXPECT_EQ(back.label, d.label);
    EXPECT_EQ(back.imageWidth, d.imageWidth);
    EXPECT_EQ(back.lightConfiguration, DomeLights::Lights3d);
    ASSERT_EQ(back.positions3d.size(), 2u);
    EXPECT_EQ(back.positions3d[0].x, 1.5f);
    EXPECT_EQ(back.positions3d[1].y, 0.2f);  // shortest round-trip decimals: exact
    EXPECT_EQ(back.ledAdjust[1][2], 1.25f);
    EXPECT_NEAR(back.directions[0].z, d.directions[0].z, 1e-7);
    // Written atomically, read from the file.
    ::ptm::test::TempDir dir("dome");
    const std::string path = (dir.path / "w.dome").string();
    writeDome(path, d);
    EXPECT_EQ(readDome(path).positions3d[1].z, 0.3f);
}

TEST(Dome, SphericalDomeIsRelightCliThreeOption) {
    const std::vector<Vec3> dirs = {{0, 0, 1}, {1, 0, 1}};
    const Dome d = sphericalDome(dirs, 1.5, 0.1);
    const auto lamps = domeNearLights(d, 2);
    ASSERT_TRUE(lamps);
    EXPECT_EQ(lamps->imageWidth, 1);
    EXPECT_NEAR(lamps->positions[0].z, 1.6, 1e-6);
    EXPECT_NEAR(lamps->positions[1].x, 1.5 / std::sqrt(2.0), 1e-6);
}

TEST(Dome, StrictJson) {
    EXPECT_NE(errorOf("{\"imageWidth\": 1,}").find("JSON syntax error at line 1"),
              std::string::npos);  // trailing comma
    EXPECT_NE(errorOf("{\"a\": 1, \"a\": 2}").find("duplicate"), std::string::npos);
    EXPECT_NE(errorOf("{\"imageWidth\": 01}").find("JSON"), std::string::npos);
    EXPECT_NE(errorOf("{} x").find("after the JSON value"), std::string::npos);
    EXPECT_NE(errorOf("[1, 2]").find("one JSON object"), std::string::npos);
    EXPECT_NE(errorOf("{\"label\": \"\\ud800\"}").find("surrogate"), std::string::npos);
    EXPECT_NE(errorOf(std::string(100, '[') + std::string(100, ']')).find("deeper"), std::string::npos);
    EXPECT_NE(errorOf("{\"imageWidth\": 1e999}").find("out of range"), std::string::npos);
    EXPECT_NE(errorOf("{\"label\": \"a\nb\"}").find("control character"), std::string::npos);
    EXPECT_NE(errorOf("").find("end of the text"), std::string::npos);
    EXPECT_EQ(errorOf("\xEF\xBB\xBF{\"label\": \"\\u00e9\\ud83d\\ude00\", \"unknown\": [null, true, {}]}"), "accepted");
}

TEST(Dome, BadFieldsNameTheMemberAndTheLight) {
    EXPECT_NE(errorOf("{\"imageWidth\": \"150\"}").find("imageWidth: expected a number"), std::string::npos);
    EXPECT_NE(errorOf("{\"imageWidth\": -1}").find("imageWidth: must not be negative"), std::string::npos);
    EXPECT_NE(errorOf("{\"lightConfiguration\": \"conical\"}").find("lightConfiguration"), std::string::npos);
    EXPECT_NE(errorOf("{\"positions3d\": [{\"x\": 1, \"y\": 2, \"z\": 3}, {\"x\": 1, \"y\": 2}]}")
                  .find("positions3d[1].z: missing"),
              std::string::npos);
    EXPECT_NE(errorOf("{\"directions\": [{\"x\": 0, \"y\": 0, \"z\": 0}]}").find("light 0"), std::string::npos);
    EXPECT_NE(errorOf("{\"ledAdjust\": [{\"r\": 1, \"g\": 0, \"b\": 1}]}").find("ledAdjust[0]"), std::string::npos);
    EXPECT_NE(errorOf("{\"directions\": 3}").find("directions: expected an array"), std::string::npos);
}

TEST(Dome, LampsForTheFitAreChecked) {
    auto errorFor = [](const Dome& d, std::size_t count) -> std::string {
        try {
            domeNearLights(d, count, "x.dome");
        } catch (const Error& e) {
            return e.what();
        }
        return "accepted";
    };
    Dome d;
    d.lightConfiguration = DomeLights::Lights3d;
    d.imageWidth = 100;
    d.positions3d = {{0, 0, 300}, {100, 0, 200}, {0, 50, -1}};
    EXPECT_NE(errorFor(d, 3).find("light 2"), std::string::npos);
    EXPECT_NE(errorFor(d, 3).find("x.dome"), std::string::npos);
    EXPECT_NE(errorFor(d, 4).find("the dome has 3 lights but there are 4 photos"), std::string::npos);
    d.positions3d[2].z = 250;
    EXPECT_EQ(errorFor(d, 3), "accepted");
    d.imageWidth = 0;
    EXPECT_NE(errorFor(d, 3).find("image width"), std::string::npos);
    Dome s = sphericalDome(std::vector<Vec3>{{0, 0, 1}, {1, 0, 0.1f}}, 1.0, -0.2);
    EXPECT_NE(errorFor(s, 2).find("light 1"), std::string::npos);  // 0.1·r − 0.2 < 0
    s.domeDiameter = 0;
    EXPECT_NE(errorFor(s, 2).find("domeDiameter"), std::string::npos);
    Dome directional;
    directional.directions = {{0, 0, 1}};
    EXPECT_NE(errorFor(directional, 2).find("directions"), std::string::npos);
    directional.directions.clear();
    EXPECT_FALSE(domeNearLights(directional, 2));
}

}  // namespace
