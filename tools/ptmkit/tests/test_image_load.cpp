// The photo decoders of image_load (used by `fit` and `lights`): PNM 8/16-bit and maxval scaling,
// TIFF 8/16-bit with the orientation tag, JPEG with an EXIF orientation marker, and the EXIF
// parser / orientation transform themselves. Files are written to a temporary folder.
#include <gtest/gtest.h>
#include <jpeglib.h>
#ifdef PTMKIT_HAVE_TIFF
#include <tiffio.h>
#endif
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "image_load.hpp"
#include "ptm/error.hpp"

namespace fs = std::filesystem;
using ptmkit::loadImage;

namespace {

// A per-process scratch folder, removed at exit.
struct TempDir {
    fs::path path = fs::temp_directory_path() / ("ptmkit_image_load_" + std::to_string(::getpid()));
    TempDir() { fs::create_directories(path); }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

fs::path tempDir() {
    static const TempDir d;
    return d.path;
}

void writeBytes(const fs::path& p, const std::string& header, const std::vector<std::uint8_t>& body) {
    std::ofstream f(p, std::ios::binary);
    f << header;
    f.write(reinterpret_cast<const char*>(body.data()), std::streamsize(body.size()));
}

// A 3×2 gray picture whose values name their position: v(x, y) = 10·y + x + 1.
std::vector<std::uint8_t> positions() { return {1, 2, 3, 11, 12, 13}; }

// The EXIF APP1 payload "Exif\0\0" + a little-endian TIFF header with one Orientation entry.
std::vector<std::uint8_t> exifPayload(int orientation) {
    std::vector<std::uint8_t> e = {'E', 'x', 'i', 'f', 0, 0, 'I', 'I', 42, 0, 8, 0, 0, 0,  // IFD0 at offset 8
                                   1, 0,                                                 // one entry
                                   0x12, 0x01, 3, 0, 1, 0, 0, 0,                         // 0x0112 SHORT ×1
                                   std::uint8_t(orientation), 0, 0, 0,                   // value
                                   0, 0, 0, 0};                                          // no next IFD
    return e;
}

}  // namespace

TEST(ImageLoad, PnmEightAndSixteenBitAndMaxvalScaling) {
    const fs::path p8 = tempDir() / "a.pgm";
    writeBytes(p8, "P5\n# comment\n3 2\n255\n", positions());
    const auto a = loadImage(p8.string());
    EXPECT_EQ(a.width, 3);
    EXPECT_EQ(a.height, 2);
    EXPECT_EQ(a.channels, 1);
    EXPECT_EQ(a.type, ptm::SampleType::U8);
    EXPECT_EQ(a.bytes, positions());

    // 16-bit samples are big-endian in the file; maxval 1000 is rescaled to the full 0..65535.
    const fs::path p16 = tempDir() / "b.ppm";
    writeBytes(p16, "P6 1 1 1000\n", {0x03, 0xE8, 0x01, 0xF4, 0x00, 0x00});  // 1000, 500, 0
    const auto b = loadImage(p16.string());
    ASSERT_EQ(b.type, ptm::SampleType::U16);
    ASSERT_EQ(b.channels, 3);
    std::uint16_t v[3];
    std::memcpy(v, b.bytes.data(), sizeof v);
    EXPECT_EQ(v[0], 65535);
    EXPECT_EQ(v[1], 32767);
    EXPECT_EQ(v[2], 0);

    const fs::path bad = tempDir() / "c.pgm";
    writeBytes(bad, "P5 3 2 255\n", {1, 2, 3});  // truncated pixel data
    EXPECT_THROW(loadImage(bad.string()), ptm::Error);
}

TEST(ImageLoad, ExifOrientationParserAndTransform) {
    const auto e6 = exifPayload(6);
    EXPECT_EQ(ptmkit::exifOrientation(e6.data(), e6.size()), 6);
    EXPECT_EQ(ptmkit::exifOrientation(e6.data(), 10), 1) << "truncated payload: no orientation";
    const std::uint8_t notExif[] = {'J', 'F', 'I', 'F', 0, 0};
    EXPECT_EQ(ptmkit::exifOrientation(notExif, sizeof notExif), 1);

    // Orientation 6: the stored picture must be turned 90° clockwise to display.
    int w = 3, h = 2;
    const auto r6 = ptmkit::applyOrientation(positions(), w, h, 1, 6);
    EXPECT_EQ(w, 2);
    EXPECT_EQ(h, 3);
    EXPECT_EQ(r6, (std::vector<std::uint8_t>{11, 1, 12, 2, 13, 3}));
    w = 3, h = 2;
    EXPECT_EQ(ptmkit::applyOrientation(positions(), w, h, 1, 3), (std::vector<std::uint8_t>{13, 12, 11, 3, 2, 1}));
    w = 3, h = 2;
    EXPECT_EQ(ptmkit::applyOrientation(positions(), w, h, 1, 2), (std::vector<std::uint8_t>{3, 2, 1, 13, 12, 11}));
}

TEST(ImageLoad, JpegExifOrientationIsApplied) {
    // A 16×8 gray JPEG, left half black and right half white, stored with orientation 6.
    const fs::path p = tempDir() / "rot.jpg";
    const int w = 16, h = 8;
    {
        FILE* f = std::fopen(p.c_str(), "wb");
        ASSERT_TRUE(f);
        jpeg_compress_struct c{};
        jpeg_error_mgr err{};
        c.err = jpeg_std_error(&err);
        jpeg_create_compress(&c);
        jpeg_stdio_dest(&c, f);
        c.image_width = w, c.image_height = h, c.input_components = 1, c.in_color_space = JCS_GRAYSCALE;
        jpeg_set_defaults(&c);
        jpeg_set_quality(&c, 100, TRUE);
        jpeg_start_compress(&c, TRUE);
        const auto exif = exifPayload(6);
        jpeg_write_marker(&c, JPEG_APP0 + 1, exif.data(), unsigned(exif.size()));
        std::vector<std::uint8_t> row(w);
        for (int x = 0; x < w; ++x) row[std::size_t(x)] = x < w / 2 ? 0 : 255;
        for (int y = 0; y < h; ++y) {
            JSAMPROW r = row.data();
            jpeg_write_scanlines(&c, &r, 1);
        }
        jpeg_finish_compress(&c);
        jpeg_destroy_compress(&c);
        std::fclose(f);
    }
    const auto im = loadImage(p.string());
    ASSERT_EQ(im.width, h);
    ASSERT_EQ(im.height, w);
    // Turned clockwise, the stored left (black) half becomes the top.
    EXPECT_LT(im.bytes[std::size_t(1) * h + 4], 20);
    EXPECT_GT(im.bytes[std::size_t(w - 2) * h + 4], 235);
}

#ifdef PTMKIT_HAVE_TIFF
namespace {
void writeTiff(const fs::path& p, int bits, int orientation, const std::vector<std::uint16_t>& values) {
    TIFF* t = TIFFOpen(p.c_str(), "w");
    ASSERT_TRUE(t);
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 3);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, 2);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, bits);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_ORIENTATION, orientation);
    for (int y = 0; y < 2; ++y) {
        std::vector<std::uint8_t> row(std::size_t(3) * (bits / 8));
        for (int x = 0; x < 3; ++x) {
            const std::uint16_t v = values[std::size_t(y) * 3 + x];
            if (bits == 8) row[std::size_t(x)] = std::uint8_t(v);
            else std::memcpy(row.data() + 2 * x, &v, 2);
        }
        TIFFWriteScanline(t, row.data(), std::uint32_t(y), 0);
    }
    TIFFClose(t);
}
}  // namespace

TEST(ImageLoad, TiffSixteenBitAndOrientationTag) {
    const fs::path p16 = tempDir() / "a.tif";
    writeTiff(p16, 16, ORIENTATION_TOPLEFT, {100, 200, 300, 40000, 50000, 65535});
    const auto a = loadImage(p16.string());
    ASSERT_EQ(a.type, ptm::SampleType::U16);
    std::vector<std::uint16_t> got(6);
    std::memcpy(got.data(), a.bytes.data(), 12);
    EXPECT_EQ(got, (std::vector<std::uint16_t>{100, 200, 300, 40000, 50000, 65535}));

    // Rows stored bottom first (orientation 4, BOTLEFT): read back top first.
    const auto pos = positions();
    const fs::path p8 = tempDir() / "b.tiff";
    writeTiff(p8, 8, ORIENTATION_BOTLEFT, std::vector<std::uint16_t>(pos.begin(), pos.end()));
    const auto b = loadImage(p8.string());
    ASSERT_EQ(b.width, 3);
    EXPECT_EQ(b.bytes, (std::vector<std::uint8_t>{11, 12, 13, 1, 2, 3}));
    // And streamed row by row the same way (what `fit` does).
    auto r = ptmkit::openImage(p8.string());
    std::vector<std::uint8_t> row(3);
    r->readRows(row.data(), 1);
    EXPECT_EQ(row, (std::vector<std::uint8_t>{11, 12, 13}));
}
#endif

TEST(ImageLoad, MissingAndUnsupportedFilesNameTheFile) {
    const std::string missing = (tempDir() / "none.png").string();
    try {
        loadImage(missing);
        FAIL() << "no error";
    } catch (const ptm::Error& e) {
        EXPECT_NE(std::string(e.what()).find("none.png"), std::string::npos) << e.what();
    }
    const fs::path notJpeg = tempDir() / "text.jpg";
    writeBytes(notJpeg, "this is not a JPEG", {});
    EXPECT_THROW(loadImage(notJpeg.string()), ptm::Error);
}

TEST(ImageLoad, PfmBothEndiannessesRowsBottomUp) {
    // 2x2 gray floats, stored bottom row first: the picture's top row is {3, 4}.
    const float stored[4] = {1.0f, 2.0f, 3.0f, 4.0f};
    std::vector<std::uint8_t> little(16), big(16);
    std::memcpy(little.data(), stored, 16);  // the host is little-endian (x86-64, arm64)
    for (int i = 0; i < 4; ++i)
        for (int b = 0; b < 4; ++b) big[std::size_t(4 * i + b)] = little[std::size_t(4 * i + 3 - b)];
    for (const auto& [name, header, body] :
         {std::tuple{"le.pfm", std::string("Pf\n2 2\n-1.0\n"), little}, std::tuple{"be.pfm", std::string("Pf\n2 2\n1.0\n"), big}}) {
        const fs::path p = tempDir() / name;
        writeBytes(p, header, body);
        const ptmkit::Image img = loadImage(p.string());
        ASSERT_EQ(img.type, ptm::SampleType::F32) << name;
        ASSERT_EQ(img.channels, 1);
        std::vector<float> v(4);
        std::memcpy(v.data(), img.bytes.data(), 16);
        EXPECT_EQ(v, (std::vector<float>{3, 4, 1, 2})) << name;
    }
    const fs::path truncated = tempDir() / "short.pfm";
    writeBytes(truncated, "PF\n100 100\n-1.0\n", little);
    EXPECT_THROW(loadImage(truncated.string()), ptm::Error);
    const fs::path bad = tempDir() / "bad.pfm";
    writeBytes(bad, "PF\n-3 2\n-1.0\n", little);
    EXPECT_THROW(loadImage(bad.string()), ptm::Error);
}
