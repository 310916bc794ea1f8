// SPDX-License-Identifier: Apache-2.0
// Header quirks the reader accepts or tolerates, and every rejection rule of docs/format.md.
#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "ptm/error.hpp"

using namespace ptm;
using namespace ptm::test;

namespace {

// The error thrown for `bytes`, checked to name the file, the field and the problem.
void expectRejected(const Bytes& bytes, const std::string& field, const std::string& problem) {
    try {
        decodePtm(bytes, "bad.ptm");
        ADD_FAILURE() << "accepted a file that should fail with '" << problem << "'";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "bad.ptm") << e.what();
        EXPECT_EQ(e.field(), field) << e.what();
        EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
    }
}

void expectRejected(const std::string& text, const std::string& field, const std::string& problem) {
    expectRejected(bytesOf(text), field, problem);
}

// A 2x1 LRGB 1.2 file with the given header text and a 18-byte payload.
Bytes lrgb2x1(const std::string& header) {
    Bytes payload(18);
    for (int k = 0; k < 18; ++k) payload[k] = std::uint8_t(10 + k);
    return concat(bytesOf(header), payload);
}

const std::string kPlain = "PTM_1.2\nPTM_FORMAT_LRGB\n2\n1\n1 1 1 1 1 1\n0 0 0 0 0 0\n";

}  // namespace

TEST(Header, ParsesFieldsAndRecordsWhatTheFileSaid) {
    const Bytes file = concat(
        bytesOf("PTM_1.2\nPTM_FORMAT_LRGB\n3\n2\n2.000000 2.0 1.5 0.5 -1 0\n160 160 160 127 127 0\n"), Bytes(54, 0));
    const PtmHeader h = parsePtmHeader(file, "a.ptm");
    EXPECT_EQ(h.width, 3);
    EXPECT_EQ(h.height, 2);
    EXPECT_EQ(h.kind, PtmFormat::Lrgb);
    EXPECT_EQ(h.info.version, "PTM_1.2");
    EXPECT_EQ(h.info.format, FileFormat::Lrgb);
    EXPECT_EQ(h.info.scale, (std::array<float, 6>{2, 2, 1.5f, 0.5f, -1, 0}));
    EXPECT_EQ(h.info.bias, (std::array<int, 6>{160, 160, 160, 127, 127, 0}));
    EXPECT_EQ(h.info.headerBytes, file.size() - 54);
    EXPECT_EQ(h.info.fileBytes, file.size());
}

TEST(Header, AcceptsCrlfOneLineSizeTrailingBlanksTabsBlankLinesBomAndPlusSigns) {
    const Ptm reference = decodePtm(lrgb2x1(kPlain));
    const std::string variants[] = {
        "PTM_1.2\r\nPTM_FORMAT_LRGB\r\n2\r\n1\r\n1 1 1 1 1 1\r\n0 0 0 0 0 0\r\n",
        "PTM_1.2\nPTM_FORMAT_LRGB\n2 1\n1 1 1 1 1 1\n0 0 0 0 0 0\n",
        "PTM_1.2  \nPTM_FORMAT_LRGB \n2 \n1\t\n1 1 1 1 1 1   \n0 0 0 0 0 0 \n",
        "PTM_1.2\nPTM_FORMAT_LRGB\n2\t1\n1\t1\t1 1 1 1\n0 0\t0 0 0 0\n",
        "PTM_1.2\n\nPTM_FORMAT_LRGB\n\n2\n1\n\r\n1 1 1 1 1 1\n0 0 0 0 0 0\n",
        "\xEF\xBB\xBFPTM_1.2\nPTM_FORMAT_LRGB\n2\n1\n1 1 1 1 1 1\n0 0 0 0 0 0\n",
        "PTM_1.2\nPTM_FORMAT_LRGB\n+2\n+1\n+1 1 1 1 1 1\n+0 0 0 0 0 0\n",
    };
    for (const std::string& header : variants) {
        SCOPED_TRACE(header);
        const Ptm p = decodePtm(lrgb2x1(header));
        EXPECT_EQ(p.width(), 2);
        EXPECT_EQ(p.height(), 1);
        EXPECT_EQ(p.data(), reference.data());
    }
}

TEST(Header, PayloadStartsRightAfterTheLastNewlineEvenWhenItLooksLikeWhitespace) {
    // Payload bytes 0x0A 0x20 0x09 0x0D ... must be data, not skipped separators.
    Bytes payload = {0x0A, 0x20, 0x09, 0x0D, 0x0B, 0x0C, 0x20, 0x0A, 0x0A, 1, 2, 3, 4, 5, 6, 7, 8, 9};
    const Ptm p = decodePtm(concat(bytesOf(kPlain), payload));
    EXPECT_EQ(p.at(0, 0, 0), unit(0x0A));
    EXPECT_EQ(p.at(1, 0, 0), unit(0x20));
    EXPECT_EQ(p.at(2, 0, 0), unit(0x09));
    EXPECT_EQ(p.at(1, 1, 0), unit(0x0A));  // payload byte 7: pixel 1, a1
    EXPECT_EQ(p.at(8, 1, 0), unit(9));     // the colour block starts at byte 12
}

TEST(Header, ToleratesBytesAfterThePayloadAndUnusualScalesAndBiases) {
    EXPECT_NO_THROW(decodePtm(concat(lrgb2x1(kPlain), Bytes(100, 0xEE))));
    const Ptm p = decodePtm(lrgb2x1("PTM_1.2\nPTM_FORMAT_LRGB\n2\n1\n0 -2 1 1 1 1\n300 -20 0 0 0 0\n"));
    EXPECT_EQ(p.at(0, 0, 0), units::coeffFromByte(10, 0.0f, 300));
    EXPECT_EQ(p.at(1, 0, 0), units::coeffFromByte(11, -2.0f, -20));
    EXPECT_FLOAT_EQ(p.at(1, 0, 0), (11.0f + 20.0f) * -2.0f / 255.0f);
}

TEST(Header, AcceptsAllThreeVersions) {
    for (const char* v : {"PTM_1.0", "PTM_1.1", "PTM_1.2"}) {
        const Ptm p = decodePtm(lrgb2x1(std::string(v) + kPlain.substr(7)));
        EXPECT_EQ(p.file.version, v);
    }
}

TEST(HeaderRejects, EmptyAndNonPtmFiles) {
    expectRejected(Bytes{}, "", "empty file");
    expectRejected("GIF89a\x01\x02", "", "not a PTM file");
    expectRejected("ptm_1.2\nPTM_FORMAT_LRGB\n", "", "not a PTM file");
    expectRejected("PTM", "", "not a PTM file");
}

TEST(HeaderRejects, OtherVersionLines) {
    expectRejected("PTM_1.3\n", "version", "unsupported version line 'PTM_1.3'");
    expectRejected("PTM_1.2x\n", "version", "'PTM_1.2x'");
    expectRejected("PTM_1.2 extra\n", "version", "followed by other text");
    expectRejected("PTM_1.2", "version", "ends without a newline");
}

TEST(HeaderRejects, UnknownAndUnsupportedFormats) {
    expectRejected("PTM_1.2\nPTM_FORMAT_FOO\n", "format", "unknown format 'PTM_FORMAT_FOO'");
    expectRejected("PTM_1.2\nPTM_FORMAT_LRGB x\n", "format", "expected 1 word, found 2");
    expectRejected("PTM_1.2\nPTM_FORMAT_PTM_LUT\n", "format", "PTM_FORMAT_PTM_LUT) are not supported");
    expectRejected("PTM_1.2\nPTM_FORMAT_PTM_C_LUT\n", "format", "PTM_FORMAT_PTM_C_LUT) are not supported");
    expectRejected("PTM_1.2\nPTM_FORMAT_JPEGLS_RGB\n", "format", "JPEG-LS");
    expectRejected("PTM_1.2\nPTM_FORMAT_JPEGLS_LRGB\n", "format", "JPEG-LS");
    expectRejected("PTM_1.2\nPTM_FORMAT_LUM\n", "format", "PTM_FORMAT_LUM) are not supported");
}

TEST(HeaderRejects, BadWidthOrHeight) {
    const std::string head = "PTM_1.2\nPTM_FORMAT_LRGB\n";
    expectRejected(head + "abc\n1\n", "width", "'abc' is not an integer");
    expectRejected(head + "0\n1\n", "width", "'0' is outside 1..65536");
    expectRejected(head + "-4\n1\n", "width", "outside 1..65536");
    expectRejected(head + "4.0\n1\n", "width", "'4.0' is not an integer");
    expectRejected(head + "70000\n1\n", "width", "outside 1..65536");
    expectRejected(head + "99999999999999999999999\n1\n", "width", "outside 1..65536");
    expectRejected(head + "4\nx\n", "height", "'x' is not an integer");
    expectRejected(head + "4 0\n", "height", "outside 1..65536");
    expectRejected(head + "4 4 4\n", "width", "expected 1 number (or width and height), found 3");
    expectRejected(head + "4\n", "height", "missing");
}

TEST(HeaderRejects, ScaleAndBiasLines) {
    const std::string head = "PTM_1.2\nPTM_FORMAT_LRGB\n2\n1\n";
    expectRejected(head + "1 1 1 1 1\n0 0 0 0 0 0\n", "scale", "expected 6 scales, found 5");
    expectRejected(head + "1 1 1 1 1 1 1\n0 0 0 0 0 0\n", "scale", "expected 6 scales, found 7");
    expectRejected(head + "1 1 nan 1 1 1\n0 0 0 0 0 0\n", "scale", "'nan' is not finite");
    expectRejected(head + "1 1 inf 1 1 1\n0 0 0 0 0 0\n", "scale", "'inf' is not finite");
    expectRejected(head + "1 1 1e39 1 1 1\n0 0 0 0 0 0\n", "scale", "outside the float range");
    expectRejected(head + "1 1 x 1 1 1\n0 0 0 0 0 0\n", "scale", "'x' is not a number");
    expectRejected(head + "1 1 1 1 1 1\n0 0 0 0 0\n", "bias", "expected 6 biases, found 5");
    expectRejected(head + "1 1 1 1 1 1\n0 0 1.5 0 0 0\n", "bias", "'1.5' is not an integer");
    expectRejected(head + "1 1 1 1 1 1\n", "bias", "missing");
}

TEST(HeaderRejects, TruncatedRawPayloads) {
    const Bytes full = lrgb2x1(kPlain);
    expectRejected(Bytes(full.begin(), full.end() - 1), "payload", "truncated");
    expectRejected(bytesOf(kPlain), "payload", "needs 18 bytes after the header, the file has 0");
    // A huge declared size with a tiny file fails before anything is allocated.
    expectRejected("PTM_1.2\nPTM_FORMAT_RGB\n65536\n65536\n1 1 1 1 1 1\n0 0 0 0 0 0\nxx", "payload", "truncated");
}
