// ptmkit::photo_io's decoders (used by `fit`, `lights` and samples/fit_ptm): PNM 8/16-bit and
// maxval scaling, TIFF 8/16-bit with the orientation tag, JPEG with an EXIF orientation marker,
// corrupt JPEG/PNG data, PFM, the EXIF parser / orientation transform themselves, the fallback
// opener and the folder listing. Files are written to a temporary folder.
#include <gtest/gtest.h>
#include <jpeglib.h>
#include <png.h>
#ifdef PTMKIT_HAVE_TIFF
#include <tiffio.h>
#endif
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/photo_io.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using ptm::photo_io::loadImage;

namespace {

// A per-process scratch folder, removed at exit.
fs::path tempDir() {
    static const ptmkit::test::TempDir d("ptmkit_photo_io_");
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

TEST(PhotoIo, PnmEightAndSixteenBitAndMaxvalScaling) {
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

TEST(PhotoIo, ExifOrientationParserAndTransform) {
    const auto e6 = exifPayload(6);
    EXPECT_EQ(ptm::photo_io::exifOrientation(e6.data(), e6.size()), 6);
    EXPECT_EQ(ptm::photo_io::exifOrientation(e6.data(), 10), 1) << "truncated payload: no orientation";
    const std::uint8_t notExif[] = {'J', 'F', 'I', 'F', 0, 0};
    EXPECT_EQ(ptm::photo_io::exifOrientation(notExif, sizeof notExif), 1);

    // Orientation 6: the stored picture must be turned 90° clockwise to display.
    int w = 3, h = 2;
    const auto r6 = ptm::photo_io::applyOrientation(positions(), w, h, 1, 6);
    EXPECT_EQ(w, 2);
    EXPECT_EQ(h, 3);
    EXPECT_EQ(r6, (std::vector<std::uint8_t>{11, 1, 12, 2, 13, 3}));
    w = 3, h = 2;
    EXPECT_EQ(ptm::photo_io::applyOrientation(positions(), w, h, 1, 3), (std::vector<std::uint8_t>{13, 12, 11, 3, 2, 1}));
    w = 3, h = 2;
    EXPECT_EQ(ptm::photo_io::applyOrientation(positions(), w, h, 1, 2), (std::vector<std::uint8_t>{3, 2, 1, 13, 12, 11}));
}

namespace {
// A baseline JPEG of gray (components 1) or RGB samples, with an optional APP1 payload.
std::vector<std::uint8_t> encodeJpeg(int w, int h, int components, const std::vector<std::uint8_t>& samples,
                                     const std::vector<std::uint8_t>& app1 = {}, int marker = JPEG_APP0 + 1) {
    unsigned char* buffer = nullptr;
    unsigned long size = 0;
    jpeg_compress_struct c{};
    jpeg_error_mgr err{};
    c.err = jpeg_std_error(&err);
    jpeg_create_compress(&c);
    jpeg_mem_dest(&c, &buffer, &size);
    c.image_width = JDIMENSION(w), c.image_height = JDIMENSION(h), c.input_components = components;
    c.in_color_space = components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_set_defaults(&c);
    jpeg_set_quality(&c, 100, TRUE);
    jpeg_start_compress(&c, TRUE);
    if (!app1.empty()) jpeg_write_marker(&c, marker, app1.data(), unsigned(app1.size()));
    for (int y = 0; y < h; ++y) {
        JSAMPROW r = const_cast<JSAMPLE*>(samples.data() + std::size_t(y) * w * components);
        jpeg_write_scanlines(&c, &r, 1);
    }
    jpeg_finish_compress(&c);
    jpeg_destroy_compress(&c);
    std::vector<std::uint8_t> out(buffer, buffer + size);
    std::free(buffer);
    return out;
}

// An 8-bit RGB PNG (libpng's simplified writer).
std::vector<std::uint8_t> encodePng(int w, int h, const std::vector<std::uint8_t>& rgb) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    img.width = png_uint_32(w), img.height = png_uint_32(h), img.format = PNG_FORMAT_RGB;
    png_alloc_size_t size = 0;
    EXPECT_TRUE(png_image_write_to_memory(&img, nullptr, &size, 0, rgb.data(), 0, nullptr));
    std::vector<std::uint8_t> out(size);
    EXPECT_TRUE(png_image_write_to_memory(&img, out.data(), &size, 0, rgb.data(), 0, nullptr));
    out.resize(size);
    return out;
}

// The message of the ptm::Error loading `p` throws ("" when it loads).
std::string loadError(const fs::path& p) {
    try {
        loadImage(p.string());
    } catch (const ptm::Error& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(PhotoIo, JpegExifOrientationIsApplied) {
    // A 16×8 gray JPEG, left half black and right half white, stored with orientation 6.
    const fs::path p = tempDir() / "rot.jpg";
    const int w = 16, h = 8;
    std::vector<std::uint8_t> samples(std::size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) samples[std::size_t(y) * w + x] = x < w / 2 ? 0 : 255;
    writeBytes(p, "", encodeJpeg(w, h, 1, samples, exifPayload(6)));
    const auto im = loadImage(p.string());
    ASSERT_EQ(im.width, h);
    ASSERT_EQ(im.height, w);
    // Turned clockwise, the stored left (black) half becomes the top.
    EXPECT_LT(im.bytes[std::size_t(1) * h + 4], 20);
    EXPECT_GT(im.bytes[std::size_t(w - 2) * h + 4], 235);
}

TEST(PhotoIo, CorruptJpegFailsNamingTheFile) {
    // libjpeg only warns about these and grey-fills the rest: a photo must fail instead.
    const int w = 64, h = 48;
    std::vector<std::uint8_t> samples(std::size_t(w) * h * 3);
    for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = std::uint8_t((i * 2654435761u) >> 13);
    const std::vector<std::uint8_t> good = encodeJpeg(w, h, 3, samples);
    const fs::path p = tempDir() / "photo.jpg";
    writeBytes(p, "", good);
    EXPECT_EQ(loadError(p), "");

    writeBytes(p, "", std::vector<std::uint8_t>(good.begin(), good.begin() + long(good.size() / 2)));
    std::string e = loadError(p);
    EXPECT_NE(e.find("photo.jpg"), std::string::npos) << e;
    EXPECT_NE(e.find("Premature end of JPEG file"), std::string::npos) << e;

    std::vector<std::uint8_t> garbled = good;
    for (std::size_t i = good.size() / 2; i < good.size() / 2 + 64; ++i) garbled[i] = 0xff;  // marker-like bytes
    writeBytes(p, "", garbled);
    e = loadError(p);
    EXPECT_NE(e.find("photo.jpg"), std::string::npos) << e;
    EXPECT_NE(e.find("corrupt JPEG"), std::string::npos) << e;
}

TEST(PhotoIo, JpegReadAcrossInputBufferBoundaries) {
    // The reader's 64 KB input buffer: a 65533-byte APP2 marker (skipped, not saved) runs across its
    // first boundary, and the image data follows; an empty file is an error.
    const int w = 96, h = 64;
    std::vector<std::uint8_t> samples(std::size_t(w) * h * 3);
    for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = std::uint8_t((i * 2654435761u) >> 11);
    const fs::path plain = tempDir() / "plain.jpg", padded = tempDir() / "padded.jpg";
    writeBytes(plain, "", encodeJpeg(w, h, 3, samples));
    writeBytes(padded, "", encodeJpeg(w, h, 3, samples, std::vector<std::uint8_t>(65533, 0x5a), JPEG_APP0 + 2));
    ASSERT_GT(fs::file_size(padded), 64u * 1024u);
    const auto a = loadImage(plain.string()), b = loadImage(padded.string());
    EXPECT_EQ(b.width, w);
    EXPECT_EQ(a.bytes, b.bytes);
    const fs::path empty = tempDir() / "empty.jpg";
    writeBytes(empty, "", {});
    const std::string e = loadError(empty);
    EXPECT_NE(e.find("empty.jpg"), std::string::npos) << e;
}

TEST(PhotoIo, PngWithBadCrcOrMissingDataFails) {
    // A PNG's last IDAT CRC is only checked at the end of the image: read to the end.
    const int w = 8, h = 4;
    std::vector<std::uint8_t> samples(std::size_t(w) * h * 3, 100);
    const fs::path p = tempDir() / "photo.png";
    std::vector<std::uint8_t> good = encodePng(w, h, samples);
    writeBytes(p, "", good);
    EXPECT_EQ(loadError(p), "");
    std::vector<std::uint8_t> bad = good;
    const std::string bytes(bad.begin(), bad.end());
    const std::size_t idat = bytes.find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    const std::size_t length = std::size_t(bad[idat - 4]) << 24 | std::size_t(bad[idat - 3]) << 16 |
                               std::size_t(bad[idat - 2]) << 8 | bad[idat - 1];
    bad[idat + 4 + length] ^= 0x55;  // the CRC
    writeBytes(p, "", bad);
    EXPECT_NE(loadError(p).find("CRC error"), std::string::npos) << loadError(p);
    writeBytes(p, "", std::vector<std::uint8_t>(good.begin(), good.begin() + long(idat + 8)));
    EXPECT_NE(loadError(p).find("photo.png"), std::string::npos) << loadError(p);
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

TEST(PhotoIo, TiffSixteenBitAndOrientationTag) {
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
    auto r = ptm::photo_io::openImage(p8.string());
    std::vector<std::uint8_t> row(3);
    r->readRows(row.data(), 1);
    EXPECT_EQ(row, (std::vector<std::uint8_t>{11, 12, 13}));
}
#endif

TEST(PhotoIo, MissingAndUnsupportedFilesNameTheFile) {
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

TEST(PhotoIo, PfmBothEndiannessesRowsBottomUp) {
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
        const ptm::photo_io::Image img = loadImage(p.string());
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

namespace {
std::unique_ptr<ptm::photo_io::ImageReader> twoByOneFallback(const std::string& path) {
    if (fs::path(path).extension() != ".raw2x1") return nullptr;
    return ptm::photo_io::memoryReader(path, 2, 1, 1, ptm::SampleType::U8, {7, 9});
}
}  // namespace

TEST(PhotoIo, OtherFormatsGoToTheFallbackOpener) {
    const fs::path p = tempDir() / "a.raw2x1";
    writeBytes(p, "anything", {});
    const std::string none = loadError(p);
    EXPECT_NE(none.find("unsupported photo format"), std::string::npos) << none;
    EXPECT_NE(none.find("a.raw2x1"), std::string::npos) << none;
    ptm::photo_io::setFallbackOpener(twoByOneFallback);
    const auto img = loadImage(p.string());
    ptm::photo_io::setFallbackOpener(nullptr);
    EXPECT_EQ(img.width, 2);
    EXPECT_EQ(img.bytes, (std::vector<std::uint8_t>{7, 9}));
}

TEST(PhotoIo, FolderListsPhotosInNaturalOrderWithoutMasks) {
    const fs::path dir = tempDir() / "capture";
    fs::create_directories(dir);
    for (const char* name : {"s.10.png", "s.2.JPG", "s.1.tif", "s.mask.png", "lights.lp", "notes.txt"})
        writeBytes(dir / name, "", {});
    const auto photos = ptm::photo_io::listPhotos(dir.string());
    std::vector<std::string> names;
    for (const auto& p : photos) names.push_back(fs::path(p).filename().string());
    EXPECT_EQ(names, (std::vector<std::string>{"s.1.tif", "s.2.JPG", "s.10.png"}));
    EXPECT_THROW(ptm::photo_io::listPhotos((dir / "none").string()), ptm::Error);
}
