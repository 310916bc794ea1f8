// SPDX-License-Identifier: Apache-2.0
// ptm::Reflectance: one interface over PTMs and HSH RTIs that gives exactly what the
// type-specific functions give, and tells the files apart by their bytes.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../format/fixtures.hpp"
#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/reflectance.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"
#include "ptm_test/synthetic.hpp"

namespace ptm {
namespace {

std::string text(const test::Bytes& b, std::size_t n) { return std::string(b.begin(), b.begin() + std::ptrdiff_t(n)); }

TEST(Reflectance, SniffsPtmAndRtiFromTheirFirstBytes) {
    const test::Bytes ptmBytes = encodePtm(test::randomPtm(6, 4, PtmFormat::Lrgb, 1));
    EXPECT_EQ(sniffReflectance(text(ptmBytes, 40)), ReflectanceFormat::Ptm);
    EXPECT_EQ(sniffReflectance("\xEF\xBB\xBFPTM_1.2\n"), ReflectanceFormat::Ptm);
    EXPECT_EQ(sniffReflectance(text(test::rtiFile(2, 2, 4), 30)), ReflectanceFormat::Rti);
    EXPECT_EQ(sniffReflectance("#a\n#b\r\n3 \r\n2 2 3\n"), ReflectanceFormat::Rti);
    EXPECT_EQ(sniffReflectance("#comment without end"), ReflectanceFormat::Unknown);
    EXPECT_EQ(sniffReflectance("3"), ReflectanceFormat::Unknown);  // no line end: not a type line yet
    EXPECT_EQ(sniffReflectance("not an image\n"), ReflectanceFormat::Unknown);
    EXPECT_EQ(sniffReflectance(""), ReflectanceFormat::Unknown);
}

TEST(Reflectance, APtmRelightsSamplesAndListsCoefficientsAsThePtmFunctionsDo) {
    for (PtmFormat kind : {PtmFormat::Lrgb, PtmFormat::Rgb}) {
        const Ptm p = decodePtm(encodePtm(test::randomPtm(7, 5, kind, 3)));
        const Reflectance r = Reflectance::decode(encodePtm(p), "x.ptm");
        ASSERT_TRUE(r.isPtm());
        EXPECT_FALSE(r.isRti());
        EXPECT_EQ(r.width(), 7);
        EXPECT_EQ(r.height(), 5);
        RelightParams spec;
        spec.mode = RelightMode::Specular;
        const Vec3 light{0.3f, -0.2f, 0.9f};
        EXPECT_EQ(r.relight8(light, spec), relight8(p, light, spec));
        EXPECT_EQ(r.relightFloat(light), relightFloat(p, light));
        EXPECT_EQ(r.computeNormals(), computeNormals(p));
        EXPECT_EQ(r.coefficientChannels(), p.planes());
        EXPECT_EQ(r.coefficientChannelNames(), coeffChannelNames(kind));
        std::vector<float> rows(std::size_t(7) * 2 * p.planes());
        r.coefficientRows(1, 3, rows.data(), std::ptrdiff_t(7) * p.planes());
        EXPECT_EQ(rows[std::size_t(3 * p.planes() + 2)], p.at(2, 3, 1));
        // Samples are the unclamped function: where relightFloat is inside (0, 1) they agree.
        std::vector<float> s(std::size_t(7) * 5 * 3);
        r.sample(light, 0, 5, s.data());
        const std::vector<float> lit = relightFloat(p, light);
        int inside = 0;
        for (std::size_t k = 0; k < s.size(); ++k)
            if (lit[k] > 0.0f && lit[k] < 1.0f) {
                EXPECT_NEAR(s[k], lit[k], 1e-5f) << k;
                ++inside;
            }
        EXPECT_GT(inside, 10);
        bool beyond = false;  // randomPtm clamps some pixels: the samples must not
        for (std::size_t k = 0; k < s.size(); ++k) beyond = beyond || s[k] < 0.0f || s[k] > 1.0f;
        EXPECT_TRUE(beyond);
    }
}

TEST(Reflectance, AnRtiRelightsSamplesAndListsCoefficientsAsTheRtiFunctionsDo) {
    const test::Bytes bytes = test::rtiFile(4, 3, 9);
    const Rti rti = decodeRti(bytes);
    const Reflectance r = Reflectance::decode(bytes, "y.bin");  // sniffed, not by name
    ASSERT_TRUE(r.isRti());
    EXPECT_EQ(r.width(), 4);
    EXPECT_EQ(r.height(), 3);
    RelightParams gain;
    gain.mode = RelightMode::DiffuseGain;
    const Vec3 light{-0.4f, 0.1f, 0.8f};
    EXPECT_EQ(r.relight8(light, gain), relight8(rti, light, gain));
    EXPECT_EQ(r.relightFloat(light), relightFloat(rti, light, RelightParams{}));
    EXPECT_EQ(r.computeNormals(), computeNormals(rti));
    EXPECT_EQ(r.coefficientChannels(), 27);
    EXPECT_EQ(r.coefficientChannelNames(), rtiChannelNames(3, 9));
    std::vector<float> s(std::size_t(4) * 3 * 3);
    r.sample(light, 0, 3, s.data());
    const auto h = hshBasis(light);
    float want = 0;  // pixel (1, 2), band G
    for (int t = 0; t < 9; ++t) want += rti.at(1, t, 1, 2) * h[std::size_t(t)];
    EXPECT_FLOAT_EQ(s[std::size_t((2 * 4 + 1) * 3 + 1)], want);
}

TEST(Reflectance, BadInputGivesErrorsNamingTheFile) {
    auto fileOf = [](auto&& f) {
        try {
            f();
        } catch (const Error& e) {
            return e.file();
        }
        return std::string("no error");
    };
    EXPECT_EQ(fileOf([] { Reflectance(Ptm{}, "empty.ptm"); }), "empty.ptm");
    Rti twoBands;
    twoBands.width = twoBands.height = 1, twoBands.bands = 2, twoBands.terms = 4;
    twoBands.coeffs.assign(8, 0.0f);
    EXPECT_EQ(fileOf([&] { Reflectance(twoBands, "two.rti"); }), "two.rti");
    Rti shortCoeffs = decodeRti(test::rtiFile(2, 2, 4));
    shortCoeffs.coeffs.pop_back();
    EXPECT_EQ(fileOf([&] { Reflectance(shortCoeffs, "short.rti"); }), "short.rti");
    // Neither format's first bytes: the name's extension picks the reader, which says what is wrong.
    EXPECT_EQ(fileOf([] { Reflectance::decode(test::bytesOf("junk\n"), "junk.rti"); }), "junk.rti");
    EXPECT_EQ(fileOf([] { Reflectance::decode(test::bytesOf("junk\n"), "junk.ptm"); }), "junk.ptm");
    const Reflectance r(test::randomPtm(3, 3, PtmFormat::Lrgb, 2));
    std::vector<float> s(27);
    EXPECT_THROW(r.sample({0, 0, 1}, 2, 4, s.data()), Error);
    EXPECT_THROW(r.sample({0, 0, 1}, 1, 1, s.data()), Error);
}

TEST(Reflectance, CopiesShareTheTexture) {
    const Reflectance a(test::randomPtm(3, 2, PtmFormat::Rgb, 4));
    const Reflectance b = a;
    EXPECT_EQ(a.ptm(), b.ptm());
    EXPECT_EQ(b.rti(), nullptr);
}

}  // namespace
}  // namespace ptm
