// SPDX-License-Identifier: Apache-2.0
// Coefficient EXR/TIFF writers and readers agree: random and extreme coefficient arrays through
// savePtm either are refused (naming plane, channel and pixel, leaving no file) or read back
// exactly (float channels), and `ptmkit info` on the file succeeds with finite statistics.
// The core's writers are held to the same rule in tests/format/test_writers_agree.cpp.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "inputs.hpp"
#include "oiio_module.hpp"
#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm_test/child_run.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;

namespace {

// Runs the built tool; returns its exit status and its output.
// `shell` is put before the tool's name in the shell command (a `ulimit` for the tool alone).
int runTool(const std::string& arguments, std::string& output, const std::string& shell = {}) {
    std::string command = shell + PTMKIT_TOOL;
    command.append(" ").append(arguments).append(" 2>&1");
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return -1;
    char buffer[4096];
    output.clear();
    while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
    return ::pclose(pipe);
}

bool bridgeMissing(std::string& why) {
    try {
        ptmkit::oiio::readImage("/nonexistent.exr");
    } catch (const std::exception& e) {
        why = e.what();
        return why.find("bridge") != std::string::npos;
    }
    return false;
}

using Bytes = std::vector<unsigned char>;

void putLe(Bytes& b, std::uint64_t value, int size) {
    for (int i = 0; i < size; ++i) b.push_back(static_cast<unsigned char>(value >> (8 * i)));
}

// A little-endian TIFF of one float channel, width x height pixels in a single tile of tile x
// tile pixels (tile 0: a single strip), with `payload` zero bytes of pixel data.
Bytes floatTiff(std::uint32_t width, std::uint32_t height, std::uint32_t tile, int compression, std::uint32_t payload) {
    struct Entry {
        std::uint16_t tag, type;
        std::uint32_t value;
    };
    const std::uint16_t kShort = 3, kLong = 4;
    std::vector<Entry> entries = {
        {256, kLong, width}, {257, kLong, height}, {258, kShort, 32}, {259, kShort, std::uint32_t(compression)},
        {262, kShort, 1},    {277, kShort, 1},     {284, kShort, 1},  {339, kShort, 3}};
    const std::uint16_t offsetsTag = tile ? 324 : 273;
    if (tile)
        entries.insert(entries.end(), {{322, kLong, tile}, {323, kLong, tile}, {324, kLong, 0}, {325, kLong, payload}});
    else
        entries.insert(entries.end(), {{273, kLong, 0}, {278, kLong, height}, {279, kLong, payload}});
    std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) { return x.tag < y.tag; });
    for (Entry& e : entries)  // the pixel data follows the header and the one directory
        if (e.tag == offsetsTag) e.value = 8 + 2 + 12 * std::uint32_t(entries.size()) + 4;
    Bytes b = {'I', 'I', 42, 0};
    putLe(b, 8, 4);
    putLe(b, entries.size(), 2);
    for (const Entry& e : entries) {
        putLe(b, e.tag, 2), putLe(b, e.type, 2), putLe(b, 1, 4);
        putLe(b, e.value, e.type == kShort ? 2 : 4);
        if (e.type == kShort) putLe(b, 0, 2);
    }
    putLe(b, 0, 4);
    b.resize(b.size() + payload);
    return b;
}

// An OpenEXR file of width x height B, G, R pixels (FLOAT, or HALF), in tiles of tile x tile
// pixels or (tile 0) in scanlines, `compression` (OpenEXR's code: 0 NONE, 3 ZIP): header, an offset
// table of one chunk, that chunk of a few bytes. Its pixels are missing beyond the first chunk.
Bytes exrFile(std::uint32_t width, std::uint32_t height, std::uint32_t tile, bool half = false,
              std::uint8_t compression = 3) {
    Bytes b = {0x76, 0x2f, 0x31, 0x01};
    putLe(b, 2 | (tile ? 0x200 : 0), 4);  // version 2, single part, tiled or scanlines
    const auto attribute = [&b](const std::string& name, const std::string& type, const Bytes& value) {
        b.insert(b.end(), name.begin(), name.end()), b.push_back(0);
        b.insert(b.end(), type.begin(), type.end()), b.push_back(0);
        putLe(b, value.size(), 4);
        b.insert(b.end(), value.begin(), value.end());
    };
    const auto le = [](std::initializer_list<std::pair<std::uint64_t, int>> fields) {
        Bytes v;
        for (const auto& [value, size] : fields) putLe(v, value, size);
        return v;
    };
    Bytes channels;
    for (const char* name : {"B", "G", "R"}) {
        channels.insert(channels.end(), name, name + 2);
        const Bytes fields = le({{half ? 1u : 2u, 4}, {0, 4}, {1, 4}, {1, 4}});  // type, pLinear + reserved, 1 x 1
        channels.insert(channels.end(), fields.begin(), fields.end());
    }
    channels.push_back(0);
    const Bytes window = le({{0, 4}, {0, 4}, {width - 1, 4}, {height - 1, 4}});
    attribute("channels", "chlist", channels);
    attribute("compression", "compression", {compression});
    attribute("dataWindow", "box2i", window);
    attribute("displayWindow", "box2i", window);
    attribute("lineOrder", "lineOrder", {0});
    attribute("pixelAspectRatio", "float", le({{0x3f800000, 4}}));
    attribute("screenWindowCenter", "v2f", le({{0, 8}}));
    attribute("screenWindowWidth", "float", le({{0x3f800000, 4}}));
    if (tile) attribute("tiles", "tiledesc", le({{tile, 4}, {tile, 4}, {0, 1}}));
    b.push_back(0);
    // One tile, or every chunk of scanlines (NONE codes 1 line a chunk, ZIP 16), each of 8 bytes.
    const std::uint32_t lines = compression == 3 ? 16 : 1;
    const std::uint32_t chunks = tile ? 1 : (height + lines - 1) / lines;
    const std::size_t chunkBytes = tile ? 16 + 4 + 8 : 4 + 4 + 8;
    const std::size_t first = b.size() + 8 * std::size_t(chunks);
    for (std::uint32_t k = 0; k < chunks; ++k) putLe(b, first + k * chunkBytes, 8);
    for (std::uint32_t k = 0; k < chunks; ++k) {
        // A tile: its coordinates and level (4 × 4 bytes); a scanline chunk: its first row.
        const Bytes chunk =
            tile ? le({{0, 4}, {0, 4}, {0, 4}, {0, 4}, {8, 4}, {0, 8}}) : le({{k * lines, 4}, {8, 4}, {0, 8}});
        b.insert(b.end(), chunk.begin(), chunk.end());
    }
    return b;
}

// `exr` with the length of its lineOrder attribute replaced (OpenEXR allocates it before reading).
Bytes withLineOrderLength(Bytes exr, std::uint32_t length) {
    const std::string key = std::string("lineOrder") + '\0' + "lineOrder" + '\0';
    const auto at = std::search(exr.begin(), exr.end(), key.begin(), key.end()) + std::ptrdiff_t(key.size());
    for (int i = 0; i < 4; ++i) at[i] = static_cast<unsigned char>(length >> (8 * i));
    return exr;
}

// `exr` (exrFile's B, G, R channels) with its channel list declared 18 bytes short, followed by a
// string attribute of 1.8 GB. OpenEXR reads a channel list to its end whatever its length says,
// then the string, which it allocates: a parse by the declared lengths never sees it (a 467-byte
// mutation the fuzz campaign found made OpenEXR take 2.1 GB and 8 s).
Bytes withShortChannelList(Bytes exr) {
    const std::string key = std::string("channels") + '\0' + "chlist" + '\0';
    const auto at = std::search(exr.begin(), exr.end(), key.begin(), key.end()) + std::ptrdiff_t(key.size());
    const std::size_t length = std::size_t(at[0]) | std::size_t(at[1]) << 8;
    at[0] = static_cast<unsigned char>(length - 18);
    const std::string notes = std::string("notes") + '\0' + "string" + '\0' + std::string("\x00\x00\x00\x70", 4);
    exr.insert(at + 4 + std::ptrdiff_t(length), notes.begin(), notes.end());
    return exr;
}

void writeBytes(const fs::path& path, const Bytes& bytes) {
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// This process's resident memory in KB, now ("VmRSS") or at its peak ("VmHWM").
long residentKb(const char* field) {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind(field, 0) == 0) return std::stol(line.substr(std::strlen(field) + 1));
    return -1;
}
// Restarts the peak ("VmHWM") from the current resident size (Linux 4.0's clear_refs "5").
bool resetPeakResident() { return bool(std::ofstream("/proc/self/clear_refs") << "5"); }

}  // namespace

TEST(CoefficientFiles, RefuseOrReadBackExactlyAndInfoHasFiniteStatistics) {
    if (std::string why; bridgeMissing(why)) GTEST_SKIP() << why;
    const ::ptm::test::TempDir dir("ptmkit_coefficient_files_");
    const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                         -std::numeric_limits<float>::infinity()};
    int cases = 0, refused = 0, written = 0, infoRuns = 0;
    for (const unsigned seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<float> u(-1.0f, 1.0f);
        for (const float magnitude : {1e-6f, 1.0f, 1e8f, 1e25f, 1e30f})
            for (const ptm::PtmFormat kind : {ptm::PtmFormat::Rgb, ptm::PtmFormat::Lrgb})
                for (const char* ext : {"exr", "tif"}) {
                    ptm::Ptm p(5, 3, kind);
                    for (float& v : p.data()) v = magnitude * u(rng);
                    int plane = -1;
                    std::size_t pixel = 0;
                    if (rng() % 3 == 0) {
                        plane = int(rng() % unsigned(p.planes())), pixel = rng() % p.pixelCount();
                        p.plane(plane)[pixel] = bad[rng() % 3];
                    }
                    const fs::path path = (dir.path / std::to_string(cases++)).replace_extension(ext);
                    SCOPED_TRACE(path.string() + " magnitude " + std::to_string(magnitude));
                    try {
                        ptmkit::savePtm(path.string(), p);
                    } catch (const ptm::Error& e) {
                        const std::string what = e.what();
                        ASSERT_GE(plane, 0) << what;
                        EXPECT_NE(what.find("plane " + std::to_string(plane) + " (channel " +
                                            ptm::coeffChannelNames(kind)[std::size_t(plane)] + ")"),
                                  std::string::npos)
                            << what;
                        EXPECT_NE(
                            what.find("pixel (" + std::to_string(pixel % 5) + ", " + std::to_string(pixel / 5) + ")"),
                            std::string::npos)
                            << what;
                        EXPECT_FALSE(fs::exists(path));
                        ++refused;
                        continue;
                    }
                    ASSERT_LT(plane, 0) << "a non-finite value was written";
                    ++written;
                    const ptm::Ptm back =
                        ptmkit::fromCoefficientImage(ptmkit::oiio::readImage(path.string()), path.string());
                    ASSERT_EQ(back.kind(), kind);
                    ASSERT_EQ(back.data().size(), p.data().size());
                    for (std::size_t k = 0; k < p.data().size(); ++k) EXPECT_EQ(back.data()[k], p.data()[k]) << k;
                    // The tool starts slowly (it loads OpenImageIO): `info` on the largest values of the first seed.
                    if (seed != 1 || magnitude != 1e30f) continue;
                    std::string output;
                    ++infoRuns;
                    EXPECT_EQ(runTool("info --json " + path.string(), output), 0) << output;
                    EXPECT_NE(output.find("\"planes\""), std::string::npos) << output;
                    EXPECT_EQ(output.find("null"), std::string::npos) << output;
                    EXPECT_EQ(output.find("inf"), std::string::npos) << output;
                }
    }
    // Both outcomes were exercised.
    EXPECT_GT(refused, 0);
    EXPECT_GT(written, 0);
    EXPECT_GT(infoRuns, 0);
}

// Tiny files whose headers declare gigabytes (in tiles, in one strip, uncompressed, an EXR
// attribute's length) are refused
// with an error naming the file, before OpenImageIO allocates: reading one raises this process's
// resident memory by under 64 MB (OpenImageIO 2.4 zero-filled a 16384 x 16384 tile of a 1.6 KB
// TIFF: 6 GB). An honest image over the size always tried still loads.
TEST(CoefficientFiles, HugeDeclaredSizesRefusedBeforeAllocating) {
    if (std::string why; bridgeMissing(why)) GTEST_SKIP() << why;
    const ::ptm::test::TempDir dir("ptmkit_coefficient_sizes_");
    struct Case {
        std::string name;
        Bytes bytes;
        std::string expected;
    };
    const std::vector<Case> cases = {
        {"tiles.tif", floatTiff(8, 8, 16384, 8, 16), "tiles: a corrupt header"},
        {"tiles.exr", exrFile(8, 8, 8192), "tiles: a corrupt header"},
        // 3 rows of 400000 pixels: OpenEXR allocates a ZIP chunk of 16 rows (77 MB) when it opens it.
        {"chunks.exr", exrFile(400000, 3, 0), "scanline chunks: a corrupt header"},
        {"drift.exr", withShortChannelList(exrFile(8, 8, 64)), "attribute notes declares 1879048192 bytes"},
        {"attribute.exr", withLineOrderLength(exrFile(8, 8, 64), 0x60000000),
         "attribute lineOrder declares 1610612736 bytes"},
        {"uncompressed.tif", floatTiff(20000, 20000, 0, 1, 64), "of uncompressed pixels, the file holds"},
        {"deflate.tif", floatTiff(16000, 16000, 0, 8, 64), "times the file's"},
    };
    for (const Case& c : cases) {
        const fs::path path = dir.path / c.name;
        writeBytes(path, c.bytes);
        ASSERT_LT(fs::file_size(path), 1024u) << c.name;
        const bool measured = resetPeakResident();
        const long before = residentKb("VmRSS:");
        std::string message = "no error";
        try {
            ptmkit::oiio::readImage(path.string());
        } catch (const ptm::Error& e) {
            message = e.what();
        }
        EXPECT_NE(message.find(path.string()), std::string::npos) << message;
        EXPECT_NE(message.find(c.expected), std::string::npos) << message;
        if (measured)
            EXPECT_LT(residentKb("VmHWM:") - before, 64 * 1024) << c.name << ": resident " << before << " KB before";
        else
            ADD_FAILURE() << "cannot reset the peak resident memory (/proc/self/clear_refs): memory not measured";
    }

    // 2000 x 1000 x 9 floats (72 MB) of smooth coefficients: over the size always tried, compressed
    // far less than the ratio refused. Read back exactly.
    ptm::Ptm large(2000, 1000, ptm::PtmFormat::Lrgb);
    for (std::size_t i = 0; i < large.data().size(); ++i) large.data()[i] = float(i % 1999) * 0.001f;
    const fs::path largePath = dir.path / "large.exr";
    ptmkit::savePtm(largePath.string(), large);
    const ptm::Ptm back = ptmkit::fromCoefficientImage(ptmkit::oiio::readImage(largePath.string()), largePath.string());
    ASSERT_EQ(back.data().size(), large.data().size());
    EXPECT_TRUE(std::equal(back.data().begin(), back.data().end(), large.data().begin()));
}

// Rows so wide that OpenImageIO's conversion buffer (at least 256 rows, whatever is asked for)
// would take gigabytes: 3 HALF rows of a million pixels, 18 MB of image, made read_scanlines
// allocate 1.5 GB (a 631-byte EXR found by the fuzz campaign: 2.4 GB). `ptmkit info` under a
// 1200 MB address-space limit (`ulimit -v`; a process, since a forked child of this one would wait
// on OpenImageIO's threads) refuses the file with an error naming it, not std::bad_alloc.
TEST(CoefficientFiles, WideRowsAreReadWithoutAWholeChunkBuffer) {
    if (std::string why; bridgeMissing(why)) GTEST_SKIP() << why;
    if (!::ptm::test::addressLimitAvailable())
        GTEST_SKIP() << "AddressSanitizer: the address space cannot be capped, so memory cannot run out here";
    const ::ptm::test::TempDir dir("ptmkit_coefficient_wide_rows_");
    const std::string limited = "ulimit -v 1228800 && exec ";
    const fs::path small = dir.path / "small.exr", wide = dir.path / "wide_rows.exr";
    ptmkit::savePtm(small.string(), ptm::Ptm(64, 64, ptm::PtmFormat::Lrgb));
    writeBytes(wide, exrFile(1000000, 3, 0, true, 0));
    std::string output;
    if (runTool("info " + small.string(), output, limited) != 0)
        GTEST_SKIP() << "the tool needs more than 1200 MB of address space here: " << output;
    EXPECT_NE(runTool("info " + wide.string(), output, limited), 0) << output;
    EXPECT_NE(output.find(wide.string()), std::string::npos) << output;
    EXPECT_EQ(output.find("bad_alloc"), std::string::npos) << output;
    EXPECT_EQ(output.find("out of memory"), std::string::npos) << output;
}
