// SPDX-License-Identifier: Apache-2.0
// ptmkit::photo_io's decoders (used by `fit`, `lights` and samples/fit_ptm): PNM 8/16-bit and
// maxval scaling, TIFF 8/16-bit with the orientation tag, JPEG with an EXIF orientation marker,
// corrupt JPEG/PNG data, PFM, the EXIF parser / orientation transform themselves, the fallback
// opener and the folder listing. Files are written to a temporary folder.
#include <gtest/gtest.h>
#include <png.h>
#ifdef PTMKIT_HAVE_TIFF
#include <tiffio.h>
#endif
#include <malloc.h>
#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/photo_io.hpp"
#include "ptm_test/child_run.hpp"
#include "ptm_test/jpeg.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using ptm::photo_io::loadImage;
using ptm::test::ChildRun;
using ptm::test::encodeJpeg;
using ptm::test::exifApp1;
using ptm::test::runInChild;

namespace {

// A per-process scratch folder, removed at exit.
fs::path tempDir() {
    static const ::ptm::test::TempDir d("photo_io");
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
    const auto e6 = exifApp1(6);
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
    EXPECT_EQ(ptm::photo_io::applyOrientation(positions(), w, h, 1, 3),
              (std::vector<std::uint8_t>{13, 12, 11, 3, 2, 1}));
    w = 3, h = 2;
    EXPECT_EQ(ptm::photo_io::applyOrientation(positions(), w, h, 1, 2),
              (std::vector<std::uint8_t>{3, 2, 1, 13, 12, 11}));
}

namespace {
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
    writeBytes(p, "", encodeJpeg(w, h, 1, samples, {.appPayload = exifApp1(6)}));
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
    writeBytes(padded, "",
               encodeJpeg(w, h, 3, samples, {.appPayload = std::vector<std::uint8_t>(65533, 0x5a), .appMarker = 2}));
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
            if (bits == 8)
                row[std::size_t(x)] = std::uint8_t(v);
            else
                std::memcpy(row.data() + 2 * x, &v, 2);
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
    for (const auto& [name, header, body] : {std::tuple{"le.pfm", std::string("Pf\n2 2\n-1.0\n"), little},
                                             std::tuple{"be.pfm", std::string("Pf\n2 2\n1.0\n"), big}}) {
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

// ---- Bad input: the EXIF offset overflow, leaks on refusal, memory bounded by the file.
namespace {

// A file declaring a huge picture is refused with an error naming it, taking little more memory
// than a child that does nothing (before the fix: gigabytes, zero-filled before the first row).
void expectRefusedCheaply(const fs::path& p, const std::string& expected) {
    const long idlePeakKb = ptm::test::idleChildPeakKb();
    const ChildRun run = runInChild([&] { loadImage(p.string()); });
    ASSERT_FALSE(run.crashed) << p;
    EXPECT_TRUE(run.threw) << p << ": " << run.message;
    EXPECT_NE(run.message.find(p.filename().string()), std::string::npos) << run.message;
    EXPECT_NE(run.message.find(expected), std::string::npos) << run.message;
    EXPECT_LT(run.peakKb - idlePeakKb, 64 * 1024)
        << p << ": peak " << run.peakKb << " KB, idle child " << idlePeakKb << " KB";
}

void putU32(std::vector<std::uint8_t>& v, std::size_t at, std::uint32_t x) {
    for (int i = 0; i < 4; ++i) v[at + std::size_t(i)] = std::uint8_t(x >> (24 - 8 * i));
}
// A PNG chunk (length, type, data, CRC) appended to v.
void pngChunk(std::vector<std::uint8_t>& v, const char* type, const std::vector<std::uint8_t>& data) {
    std::vector<std::uint8_t> c(8 + data.size() + 4);
    putU32(c, 0, std::uint32_t(data.size()));
    std::memcpy(c.data() + 4, type, 4);
    std::copy(data.begin(), data.end(), c.begin() + 8);
    putU32(c, 8 + data.size(), std::uint32_t(crc32(0, c.data() + 4, uInt(4 + data.size()))));
    v.insert(v.end(), c.begin(), c.end());
}
// Signature, IHDR and a one-byte IDAT: a picture of w × h declared, its data missing.
std::vector<std::uint8_t> pngHeaderOnly(std::uint32_t w, std::uint32_t h, int colourType, int interlace) {
    std::vector<std::uint8_t> v = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    std::vector<std::uint8_t> ihdr(13);
    putU32(ihdr, 0, w), putU32(ihdr, 4, h);
    ihdr[8] = 8, ihdr[9] = std::uint8_t(colourType), ihdr[12] = std::uint8_t(interlace);
    pngChunk(v, "IHDR", ihdr);
    pngChunk(v, "IDAT", {0x78});
    return v;
}

// SOF dimensions of an encoded JPEG replaced: its data then ends long before the picture does.
std::vector<std::uint8_t> withJpegSize(std::vector<std::uint8_t> jpeg, std::uint16_t w, std::uint16_t h) {
    for (std::size_t i = 2; i + 9 < jpeg.size(); ++i)
        if (jpeg[i] == 0xFF && (jpeg[i + 1] == 0xC0 || jpeg[i + 1] == 0xC2)) {
            jpeg[i + 5] = std::uint8_t(h >> 8), jpeg[i + 6] = std::uint8_t(h);
            jpeg[i + 7] = std::uint8_t(w >> 8), jpeg[i + 8] = std::uint8_t(w);
            return jpeg;
        }
    ADD_FAILURE() << "no SOF marker";
    return jpeg;
}

// Bytes the allocator holds now (0 where it cannot say, as under ASan).
std::size_t heapInUse() {
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
    return mallinfo2().uordblks;
#else
    return 0;
#endif
}
std::size_t openFileDescriptors() {
    return std::size_t(std::distance(fs::directory_iterator("/proc/self/fd"), fs::directory_iterator()));
}

}  // namespace

TEST(PhotoIoBadInput, ExifIfdOffsetNearTwoToThe32IsIgnored) {
    // The IFD0 offset 0xFFFFFFFE passed the old 32-bit bound check (ifd + 2 wrapped to 0) and
    // read 4 GB past the payload: a 663-byte JPEG crashed `fit` and `lights`.
    for (const std::uint32_t ifd : {0xFFFFFFFEu, 0xFFFFFFFFu, 0xFFFFFFF0u}) {
        std::vector<std::uint8_t> e = exifApp1(6);
        for (int i = 0; i < 4; ++i) e[10 + std::size_t(i)] = std::uint8_t(ifd >> (8 * i));
        EXPECT_EQ(ptm::photo_io::exifOrientation(e.data(), e.size()), 1) << ifd;
        const fs::path p = tempDir() / "exif_overflow.jpg";
        writeBytes(p, "", encodeJpeg(8, 8, 1, std::vector<std::uint8_t>(64, 128), {.appPayload = e}));
        const auto im = loadImage(p.string());
        EXPECT_EQ(im.width, 8);
    }
}

TEST(PhotoIoBadInput, RefusedPhotosLeakNothing) {
    // Each reader's constructor refuses these after the codec library's state exists; the state
    // (and the TIFF's file) used to be left behind: 8.7 MB per refused TIFF.
    const std::vector<std::uint8_t> jpeg = encodeJpeg(8, 8, 1, std::vector<std::uint8_t>(64, 1));
    std::vector<std::uint8_t> badIhdr = pngHeaderOnly(8, 8, 2, 0);
    badIhdr[8 + 8 + 12] ^= 0x01;  // the IHDR CRC
    std::vector<std::pair<fs::path, std::vector<std::uint8_t>>> files = {
        {tempDir() / "refused.png", badIhdr},
        {tempDir() / "refused.jpg", std::vector<std::uint8_t>(jpeg.begin(), jpeg.begin() + 40)},
    };
#ifdef PTMKIT_HAVE_TIFF
    {
        const fs::path p = tempDir() / "refused.tif";
        TIFF* t = TIFFOpen(p.c_str(), "w");
        ASSERT_TRUE(t);
        TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 8);
        TIFFSetField(t, TIFFTAG_IMAGELENGTH, 1);
        TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 1);  // refused: 1-bit samples
        TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        std::uint8_t row = 0x55;
        TIFFWriteScanline(t, &row, 0, 0);
        TIFFClose(t);
        std::ifstream f(p, std::ios::binary);
        files.emplace_back(p, std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), {}));
    }
#endif
    for (const auto& [p, bytes] : files) {
        writeBytes(p, "", bytes);
        ASSERT_NE(loadError(p), "") << p;
        const std::size_t heap = heapInUse(), fds = openFileDescriptors();
        for (int i = 0; i < 200; ++i) {
            EXPECT_NE(loadError(p).find(p.filename().string()), std::string::npos) << p;
            EXPECT_THROW(ptm::photo_io::openImageBytes(bytes, p.filename().string()), ptm::Error);
        }
        EXPECT_EQ(openFileDescriptors(), fds) << p;
        // A few KB of slack for the allocator's own bookkeeping; a leak is 400 library states.
        EXPECT_LT(heapInUse(), heap + 64 * 1024) << p;
    }
}

TEST(PhotoIoBadInput, TinyPngDeclaringAHugePictureIsRefusedCheaply) {
    // 4096 × 527106 interlaced RGB in 58 bytes: the whole picture (6.5 GB) was allocated first.
    const fs::path p = tempDir() / "huge_interlaced.png";
    writeBytes(p, "", pngHeaderOnly(4096, 527106, 2, 1));
    expectRefusedCheaply(p, "cannot be held");
    const fs::path q = tempDir() / "huge_plain.png";
    writeBytes(q, "", pngHeaderOnly(20000, 20000, 0, 0));
    expectRefusedCheaply(q, "cannot be held");
}

TEST(PhotoIoBadInput, TinyJpegDeclaringAHugeRotatedPictureIsRefusedCheaply) {
    // 20000² with an EXIF rotation: the rotated whole was allocated (1.2 GB) before the first row.
    const fs::path p = tempDir() / "huge_rotated.jpg";
    writeBytes(
        p, "",
        withJpegSize(encodeJpeg(16, 16, 3, std::vector<std::uint8_t>(16 * 16 * 3, 7), {.appPayload = exifApp1(6)}),
                     20000, 20000));
    expectRefusedCheaply(p, "corrupt JPEG");
    // Progressive: libjpeg holds every coefficient (2.4 GB here) before the first row.
    const fs::path q = tempDir() / "huge_progressive.jpg";
    writeBytes(q, "",
               withJpegSize(encodeJpeg(16, 16, 3, std::vector<std::uint8_t>(16 * 16 * 3, 90),
                                       {.quality = 75, .progressive = true}),
                            20000, 20000));
    expectRefusedCheaply(q, "corrupt JPEG");
}

#ifdef PTMKIT_HAVE_TIFF
TEST(PhotoIoBadInput, TinyTiffDeclaringAHugeOrientedPictureIsRefusedCheaply) {
    const fs::path p = tempDir() / "huge_oriented.tif";
    TIFF* t = TIFFOpen(p.c_str(), "w");
    ASSERT_TRUE(t);
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 20000);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, 20000);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 8);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 3);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_RGB);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, 20000);
    TIFFSetField(t, TIFFTAG_ORIENTATION, ORIENTATION_RIGHTTOP);
    std::vector<std::uint8_t> row(20000 * 3, 5);
    TIFFWriteScanline(t, row.data(), 0, 0);  // one row of 20000 written
    TIFFClose(t);
    ASSERT_LT(fs::file_size(p), 100000u);
    expectRefusedCheaply(p, "corrupt TIFF");
}
#endif

TEST(PhotoIoBadInput, PnmAndPfmHeadersAreCheckedAgainstTheFile) {
    // `ptmkit lights` allocated a whole 20000² PPM from this 19-byte header.
    const fs::path p = tempDir() / "huge.ppm";
    writeBytes(p, "P6 20000 20000 255\n", {});
    expectRefusedCheaply(p, "truncated PNM data");
    const fs::path q = tempDir() / "huge.pfm";
    writeBytes(q, "PF\n20000 20000\n-1.0\n", {});
    expectRefusedCheaply(q, "truncated PFM data");
}

TEST(PhotoIoBadInput, FromMemoryAsFromAFile) {
    const std::vector<std::uint8_t> rgb = {10, 20, 30, 40, 50, 60};
    const auto r = ptm::photo_io::openImageBytes(encodePng(2, 1, rgb), "mem.png");
    std::vector<std::uint8_t> row(6);
    r->readRows(row.data(), 1);
    EXPECT_EQ(row, rgb);
    const auto j = ptm::photo_io::openImageBytes(encodeJpeg(8, 8, 1, std::vector<std::uint8_t>(64, 128)), "mem.JPG");
    EXPECT_EQ(j->width(), 8);
    EXPECT_THROW(ptm::photo_io::openImageBytes({}, "empty.png"), ptm::Error);
    EXPECT_THROW(ptm::photo_io::openImageBytes({1, 2, 3}, "x.jpg"), ptm::Error);
}

TEST(PhotoIoBadInput, PaletteWithTransparencyIsReadWithoutItsAlpha) {
    const fs::path p = tempDir() / "palette_trns.png";
    std::FILE* f = std::fopen(p.c_str(), "wb");
    ASSERT_TRUE(f);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png_create_info_struct(png);
    png_init_io(png, f);
    png_set_IHDR(png, info, 2, 1, 8, PNG_COLOR_TYPE_PALETTE, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_color palette[2] = {{200, 100, 50}, {1, 2, 3}};
    png_set_PLTE(png, info, palette, 2);
    png_byte alpha[2] = {0, 128};
    png_set_tRNS(png, info, alpha, 2, nullptr);
    png_write_info(png, info);
    png_byte indices[2] = {1, 0};
    png_write_row(png, indices);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    const auto im = loadImage(p.string());
    EXPECT_EQ(im.channels, 3);
    EXPECT_EQ(im.bytes, (std::vector<std::uint8_t>{1, 2, 3, 200, 100, 50}));
}

#if !defined(__SANITIZE_ADDRESS__)
TEST(PhotoIoBadInput, AnHonestPictureTooLargeForMemoryNamesTheFile) {
    // 8000² gray (64 MB decoded, a 64 KB file) read where only 32 MB more can be mapped.
    const fs::path p = tempDir() / "large_honest.png";
    {
        std::FILE* f = std::fopen(p.c_str(), "wb");
        ASSERT_TRUE(f);
        png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
        png_infop info = png_create_info_struct(png);
        png_init_io(png, f);
        png_set_compression_level(png, 1);
        png_set_filter(png, 0, PNG_FILTER_NONE);
        png_set_IHDR(png, info, 8000, 8000, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                     PNG_FILTER_TYPE_DEFAULT);
        png_write_info(png, info);
        std::vector<png_byte> row(8000, 0);
        for (int y = 0; y < 8000; ++y) png_write_row(png, row.data());
        png_write_end(png, info);
        png_destroy_write_struct(&png, &info);
        std::fclose(f);
    }
    const ChildRun run = runInChild([&] { loadImage(p.string()); }, std::size_t(32) << 20);
    ASSERT_FALSE(run.crashed);
    EXPECT_TRUE(run.threw) << run.message;
    EXPECT_NE(run.message.find("large_honest.png"), std::string::npos) << run.message;
    EXPECT_NE(run.message.find("does not fit in memory"), std::string::npos) << run.message;
}
#endif
