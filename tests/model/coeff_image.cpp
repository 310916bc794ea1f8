// SPDX-License-Identifier: Apache-2.0
// Coefficient images: channel names, channel matching, interleaving (ptm/coeff_image.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"

using namespace ptm;

TEST(CoeffImage, ChannelNamesFollowPlaneOrder) {
    const auto lrgb = coeffChannelNames(PtmFormat::Lrgb);
    ASSERT_EQ(lrgb.size(), 9u);
    EXPECT_EQ(lrgb[0], "a0");
    EXPECT_EQ(lrgb[5], "a5");
    EXPECT_EQ(lrgb[lrgbColourPlane(0)], "R");
    EXPECT_EQ(lrgb[lrgbColourPlane(2)], "B");
    const auto rgb = coeffChannelNames(PtmFormat::Rgb);
    ASSERT_EQ(rgb.size(), 18u);
    EXPECT_EQ(rgb[rgbCoeffPlane(0, 0)], "R.a0");
    EXPECT_EQ(rgb[rgbCoeffPlane(1, 3)], "G.a3");
    EXPECT_EQ(rgb[rgbCoeffPlane(2, 5)], "B.a5");
}

TEST(CoeffImage, FindsNamedChannelsInAnyOrder) {
    const std::vector<std::string> names = {"B", "G", "R", "a5", "a4", "a3", "a2", "a1", "a0", "A"};
    const CoeffChannels c = findCoeffChannels(names);
    EXPECT_EQ(c.kind, PtmFormat::Lrgb);
    ASSERT_EQ(c.order.size(), 9u);
    for (std::size_t p = 0; p < 9; ++p)
        EXPECT_EQ(names[std::size_t(c.order[p])], coeffChannelNames(PtmFormat::Lrgb)[p]);

    std::vector<std::string> rgbNames = coeffChannelNames(PtmFormat::Rgb);
    std::reverse(rgbNames.begin(), rgbNames.end());
    rgbNames.push_back("A");
    const CoeffChannels r = findCoeffChannels(rgbNames);
    EXPECT_EQ(r.kind, PtmFormat::Rgb);
    for (std::size_t p = 0; p < 18; ++p) EXPECT_EQ(r.order[p], 17 - int(p));
}

TEST(CoeffImage, FallsBackToPositionWithoutNames) {
    const CoeffChannels c = findCoeffChannels({"c0", "c1", "c2", "c3", "c4", "c5", "c6", "c7", "c8"});
    EXPECT_EQ(c.kind, PtmFormat::Lrgb);
    for (int p = 0; p < 9; ++p) EXPECT_EQ(c.order[std::size_t(p)], p);
    const CoeffChannels r = findCoeffChannels(std::vector<std::string>(18, "x"));
    EXPECT_EQ(r.kind, PtmFormat::Rgb);
    EXPECT_EQ(r.order.size(), 18u);
}

TEST(CoeffImage, RejectsWhatIsNotACoefficientImage) {
    EXPECT_THROW(findCoeffChannels({"R", "G", "B"}), Error);  // an ordinary image
    EXPECT_THROW(findCoeffChannels({"R", "G", "B", "A"}), Error);
    EXPECT_THROW(findCoeffChannels(std::vector<std::string>(10, "x")), Error);  // wrong count
}

TEST(CoeffImage, PartialNamesAreRejectedNamingTheMissingChannel) {
    auto expectMissing = [](std::vector<std::string> names, const std::string& missing) {
        try {
            findCoeffChannels(names);
            ADD_FAILURE() << "expected an error for missing " << missing;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("'" + missing + "'"), std::string::npos) << e.what();
            EXPECT_EQ(e.field(), "channels");
        }
    };
    std::vector<std::string> lrgb = coeffChannelNames(PtmFormat::Lrgb);
    lrgb[4] = "L4";
    expectMissing(lrgb, "a4");
    std::vector<std::string> rgb = coeffChannelNames(PtmFormat::Rgb);
    rgb[rgbCoeffPlane(1, 2)] = "G.x";
    expectMissing(rgb, "G.a2");
}

TEST(CoeffImage, SliceRowsOffsetsEveryPlane) {
    Ptm p(2, 5, PtmFormat::Lrgb);
    for (std::size_t i = 0; i < p.data().size(); ++i) p.data()[i] = float(i);
    const CoeffView s = sliceRows(CoeffView::of(p), 2, 4);
    EXPECT_EQ(s.height, 2);
    for (int k = 0; k < 9; ++k) EXPECT_EQ(s.at(k, 1, 1), p.at(k, 1, 3));
    EXPECT_THROW(sliceRows(CoeffView::of(p), 3, 3), Error);
    EXPECT_THROW(sliceRows(CoeffView::of(p), 4, 6), Error);
}

TEST(CoeffImage, InterleaveRowsCopiesEveryPlane) {
    Ptm p(3, 4, PtmFormat::Rgb);
    for (int k = 0; k < p.planes(); ++k)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 3; ++x) p.at(k, x, y) = float(k * 100 + y * 10 + x);
    const std::ptrdiff_t stride = 3 * 18 + 5;  // padded rows
    std::vector<float> out(std::size_t(stride) * 2, -1.0f);
    interleaveRows(p, 1, 3, out.data(), stride);
    for (int r = 0; r < 2; ++r)
        for (int x = 0; x < 3; ++x)
            for (int k = 0; k < 18; ++k) EXPECT_EQ(out[std::size_t(r * stride + x * 18 + k)], p.at(k, x, r + 1));
    EXPECT_EQ(out[std::size_t(stride - 1)], -1.0f);  // padding untouched
    EXPECT_THROW(interleaveRows(p, 2, 5, out.data(), stride), Error);
    EXPECT_THROW(interleaveRows(p, 0, 1, out.data(), 10), Error);
    EXPECT_THROW(interleaveRows(Ptm(), 0, 0, out.data(), stride), Error);
}

TEST(CoeffImage, InterleaveThenCopyRowsRoundTrips) {
    // The plugin's read (interleaveRows) and write (interleaved view + copyRows) paths are inverse.
    Ptm p(4, 3, PtmFormat::Lrgb);
    for (std::size_t i = 0; i < p.data().size(); ++i) p.data()[i] = float(i) * 0.25f;
    std::vector<float> buf(4 * 3 * 9);
    interleaveRows(p, 0, 3, buf.data(), 4 * 9);
    const CoeffChannels c = findCoeffChannels(coeffChannelNames(PtmFormat::Lrgb));
    Ptm back(4, 3, PtmFormat::Lrgb);
    for (int y = 0; y < 3; ++y)  // row by row, as scanlines arrive
        copyRows(CoeffView::interleaved(buf.data() + y * 4 * 9, 4, 1, PtmFormat::Lrgb, 9, 4 * 9, c.order.data()), back,
                 y);
    EXPECT_EQ(back.data(), p.data());
    EXPECT_THROW(copyRows(CoeffView::of(p), back, 1), Error);                          // rows do not fit
    EXPECT_THROW(copyRows(CoeffView::of(Ptm(4, 1, PtmFormat::Rgb)), back, 0), Error);  // other kind
}

TEST(CoeffImage, InterleavesAnyPlanarData) {
    // 4 planes of 2x2: plane p, pixel k holds 10 p + k.
    std::vector<float> planar(16);
    for (int p = 0; p < 4; ++p)
        for (int k = 0; k < 4; ++k) planar[std::size_t(p * 4 + k)] = float(10 * p + k);
    std::vector<float> out(2 * 4);
    interleavePlanarRows(planar.data(), 4, 2, 2, 1, 2, out.data(), 8);  // the bottom row only
    EXPECT_EQ(out, (std::vector<float>{2, 12, 22, 32, 3, 13, 23, 33}));
    EXPECT_THROW(interleavePlanarRows(planar.data(), 0, 2, 2, 0, 1, out.data(), 8), Error);
}

TEST(CoeffImage, RtiChannelNamesAreBandMajor) {
    const auto names = rtiChannelNames(3, 4);
    ASSERT_EQ(names.size(), 12u);
    EXPECT_EQ(names[0], "R.h0");
    EXPECT_EQ(names[3], "R.h3");
    EXPECT_EQ(names[4], "G.h0");
    EXPECT_EQ(names[11], "B.h3");
    EXPECT_THROW(rtiChannelNames(1, 9), Error);
}

TEST(CoeffImage, FindRtiChannelsMatchesNamesOrPositions) {
    std::vector<std::string> names = rtiChannelNames(3, 9);
    std::reverse(names.begin(), names.end());
    RtiChannels c = findRtiChannels(names);
    EXPECT_EQ(c.terms, 9);
    ASSERT_EQ(c.order.size(), 27u);
    for (int p = 0; p < 27; ++p) EXPECT_EQ(c.order[std::size_t(p)], 26 - p);
    c = findRtiChannels(std::vector<std::string>(12, "Y"));  // no HSH names: by position
    EXPECT_EQ(c.terms, 4);
    for (int p = 0; p < 12; ++p) EXPECT_EQ(c.order[std::size_t(p)], p);
    names = rtiChannelNames(3, 4);
    names[5] = "alpha";
    try {
        findRtiChannels(names);
        ADD_FAILURE() << "a partial match was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'G.h1' is missing"), std::string::npos) << e.what();
    }
    EXPECT_THROW(findRtiChannels(std::vector<std::string>(18, "x")), Error);  // a PTM's count
    EXPECT_THROW(findRtiChannels({"R", "G", "B"}), Error);
}
