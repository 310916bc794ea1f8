// SPDX-License-Identifier: Apache-2.0
// The core readers' memory bound, measured: each reader (.ptm, .rti, .lp, .dome, web folders) is
// handed tiny files whose headers declare huge images, lists or indexes, and runs in a forked
// child whose address space is capped 256 MB above its start (so even an allocation never touched
// fails) and whose peak resident memory is compared with an idle child's. A refusal must name the
// file and cost under 64 MB. Honest files too large for memory (sparse files, no disk used) must be
// refused with an error naming the file, not a bare std::bad_alloc.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <tuple>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/rti.hpp"
#include "ptm/web_rti.hpp"
#include "ptm_test/child_run.hpp"
#include "ptm_test/synthetic.hpp"
#include "ptm_test/temp_dir.hpp"

namespace fs = std::filesystem;
using ptm::test::ChildRun;
using ptm::test::runInChild;

namespace {

constexpr std::size_t kHeadroom = std::size_t(256) << 20;
constexpr long kCheapKb = 64 * 1024;

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// `read` refuses `file` with an error naming it (and holding `expected`), cheaply.
void expectRefusedCheaply(const std::string& file, const std::function<void()>& read, const std::string& expected) {
    SCOPED_TRACE(file);
    const long idleKb = ptm::test::idleChildPeakKb();
    const ChildRun run = runInChild(read, kHeadroom);
    ASSERT_FALSE(run.crashed);
    ASSERT_TRUE(run.threw) << run.message;
    EXPECT_NE(run.message.find(fs::path(file).filename().string()), std::string::npos) << run.message;
    EXPECT_NE(run.message.find(expected), std::string::npos) << run.message;
    EXPECT_LT(run.peakKb - idleKb, kCheapKb) << "peak " << run.peakKb << " KB, idle child " << idleKb << " KB";
}

std::string replaced(std::string text, const std::string& pattern, const std::string& with) {
    const std::string out = std::regex_replace(text, std::regex(pattern), with);
    EXPECT_NE(out, text) << "pattern " << pattern << " not found";
    return out;
}

// A sparse file of `bytes` that starts with `head`: an honest size without using the disk.
bool sparseFile(const fs::path& p, const std::string& head, std::uint64_t bytes) {
    writeText(p, head);
    std::error_code ec;
    fs::resize_file(p, bytes, ec);
    return !ec;
}

}  // namespace

// The JPEG_LRGB header after the size line: quality, transforms, motion vectors, order,
// reference planes, then each plane's compressed size and overflow bytes.
std::string jpegLrgbTail(const std::string& sizes) {
    return "1 1 1 1 1 1\n0 0 0 0 0 0\n95\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n"
           "0 1 2 3 4 5 6 7 8\n-1 -1 -1 -1 -1 -1 -1 -1 -1\n" +
           sizes + "\n0 0 0 0 0 0 0 0 0\n";
}

TEST(ReaderMemory, PtmHeadersDeclaringHugeImages) {
    const ptm::test::TempDir dir("ptm-memory");
    const std::string scales = "1 1 1 1 1 1\n0 0 0 0 0 0\n";
    const std::vector<std::pair<std::string, std::string>> files = {
        {"lrgb.ptm", "PTM_1.2\nPTM_FORMAT_LRGB\n65536\n65536\n" + scales + std::string(64, 'x')},
        {"rgb.ptm", "PTM_1.2\nPTM_FORMAT_RGB\n65536 65536\n" + scales + std::string(64, 'x')},
        // Nine 10-byte JPEG streams for 65536² planes.
        {"jpeg_planes.ptm", "PTM_1.2\nPTM_FORMAT_JPEG_LRGB\n65536 65536\n" +
                                jpegLrgbTail("10 10 10 10 10 10 10 10 10") + std::string(90, 'x')},
        // A 64² image whose streams declare 36 GB.
        {"jpeg_sizes.ptm", "PTM_1.2\nPTM_FORMAT_JPEG_LRGB\n64 64\n" +
                               jpegLrgbTail("4000000000 4000000000 4000000000 4000000000 4000000000 4000000000 "
                                            "4000000000 4000000000 4000000000") +
                               std::string(90, 'x')},
    };
    for (const auto& [name, text] : files) {
        const std::string path = dir.file(name);
        writeText(path, text);
        expectRefusedCheaply(
            path, [&] { ptm::readPtm(path); }, "");
        expectRefusedCheaply(
            path, [&] { ptm::readPtmHeader(path); }, "");
    }
}

TEST(ReaderMemory, RtiHeadersDeclaringHugeImages) {
    const ptm::test::TempDir dir("rti-memory");
    const std::string table(2 * 4 * 9, '\0');
    const std::vector<std::pair<std::string, std::string>> files = {
        {"huge.rti", "#HSH1.2\n3\n65536 65536 3\n9 2 1\n" + table + std::string(64, 'x')},
        {"wide.rti", "3\n65536 1 3\n9 2 1\n" + table + std::string(64, 'x')},
    };
    for (const auto& [name, text] : files) {
        const std::string path = dir.file(name);
        writeText(path, text);
        expectRefusedCheaply(
            path, [&] { ptm::readRti(path); }, "truncated");
    }
}

TEST(ReaderMemory, LpDeclaringHugeLightCounts) {
    const ptm::test::TempDir dir("lp-memory");
    for (const std::string count : {"2000000000", "18446744073709551615", "99999999999999999999999"}) {
        const std::string path = dir.file("count_" + std::to_string(count.size()) + ".lp");
        writeText(path, count + "\na.jpg 0 0 1\nb.jpg 0.5 0 0.8\n");
        expectRefusedCheaply(
            path, [&] { ptm::readLp(path, false); }, "");
    }
}

TEST(ReaderMemory, DomeAtTheSizeLimitOrNestedDeep) {
    // A .dome declares no count: its cost is the JSON tree of at most 1 MB of text. The cheapest
    // values to write are empty objects, three bytes each (over 100 bytes each as a tree, had the
    // values not been bounded); a file over 1 MB is refused unread.
    const ptm::test::TempDir dir("dome-memory");
    std::string objects = "{\"directions\": [{}";
    while (objects.size() < (1 << 20) - 8) objects += ",{}";
    objects += "]}";
    std::string numbers = "{\"directions\": [0";
    while (numbers.size() < (1 << 20) - 8) numbers += ",0";
    numbers += "]}";
    const std::vector<std::tuple<std::string, std::string, std::string>> files = {
        {"nested.dome", std::string(100000, '[') + std::string(100000, ']'), "nested deeper than"},
        {"objects.dome", objects, "more than 131072 values"},
        {"numbers.dome", numbers, "directions[0]: expected an object"},
        {"large.dome", objects + std::string(1 << 20, ' '), "too large for a .dome"},
    };
    for (const auto& [name, text, expected] : files) {
        const std::string path = dir.file(name);
        writeText(path, text);
        expectRefusedCheaply(
            path, [&] { ptm::readDome(path); }, expected);
    }
}

// info.json of 4 MB: numbers cost 8 bytes each (a few times the text), anything else is bounded.
TEST(ReaderMemory, WebInfoJsonOfManyValues) {
    const ptm::test::TempDir dir("web-json-memory");
    const ptm::Ptm ptm = ptm::test::smoothPtm(16, 16, ptm::PtmFormat::Lrgb);
    const fs::path folder = dir / "web";
    ptm::publishWebRti(ptm, folder.string());
    const std::string info = readText(folder / "info.json");
    for (const std::string one : {"0", "{}"}) {
        std::string values = "\"padding\": [" + one;
        while (values.size() < (4 << 20)) values += "," + one;
        writeText(folder / "info.json", replaced(info, R"(^\s*\{)", "{" + values + "],"));
        SCOPED_TRACE(one);
        const long idleKb = ptm::test::idleChildPeakKb();
        const ChildRun run = runInChild([&] { ptm::readWebRti(folder.string()); }, kHeadroom);
        ASSERT_FALSE(run.crashed);
        if (one == "0")
            EXPECT_EQ(run.message, "no error") << "an unknown field of numbers is read (and ignored)";
        else
            EXPECT_NE(run.message.find("more than 131072 values"), std::string::npos) << run.message;
        EXPECT_LT(run.peakKb - idleKb, kCheapKb) << "4 MB of text: peak " << run.peakKb << " KB, idle child " << idleKb;
    }
}

// A publication of each layout whose info.json (and tile index) is edited to declare 200000²
// pixels, or a 1 << 30 tile size: the tiles and planes on disk hold 64².
TEST(ReaderMemory, WebFoldersDeclaringHugeImages) {
    const ptm::test::TempDir dir("web-memory");
    const ptm::Ptm ptm = ptm::test::smoothPtm(64, 64, ptm::PtmFormat::Lrgb);
    for (const ptm::WebLayout layout :
         {ptm::WebLayout::Image, ptm::WebLayout::DeepZoom, ptm::WebLayout::TarZoom, ptm::WebLayout::ITarZoom}) {
        const fs::path folder = dir / ptm::webLayoutName(layout);
        ptm::PublishParams params;
        params.layout = layout;
        params.tileSize = 32;
        ptm::publishWebRti(ptm, folder.string(), params);
        const std::string info = readText(folder / "info.json");
        writeText(folder / "info.json", replaced(replaced(info, R"("width"\s*:\s*64)", R"("width": 200000)"),
                                                 R"("height"\s*:\s*64)", R"("height": 200000)"));
        expectRefusedCheaply((folder / "info.json").string(), [&] { ptm::readWebRti(folder.string()); }, "");
        // The tile index declaring the same (info.json as published).
        writeText(folder / "info.json", info);
        for (const auto& entry : fs::directory_iterator(folder)) {
            const std::string ext = entry.path().extension().string();
            if (ext != ".dzi" && ext != ".tzi") continue;
            const std::string index = readText(entry.path());
            writeText(entry.path(), ext == ".dzi"
                                        ? replaced(replaced(index, R"(Width="64")", R"(Width="200000")"),
                                                   R"(Height="64")", R"(Height="200000")")
                                        : replaced(replaced(index, R"("width"\s*:\s*64)", R"("width": 200000)"),
                                                   R"("height"\s*:\s*64)", R"("height": 200000)"));
            expectRefusedCheaply(
                entry.path().string(), [&] { ptm::readWebRti(folder.string()); }, "");
            writeText(entry.path(), index);
        }
        EXPECT_NO_THROW(ptm::readWebRti(folder.string())) << "the restored publication reads";
    }
}

// Honest files (sparse: no disk used) in a child that can map only 256 MB more: an error naming
// the file, never a bare std::bad_alloc (the CLI printed "out of memory" alone). The first of each
// pair is too large to read at all, the second fits but its float coefficients do not.
TEST(ReaderMemory, HonestFilesTooLargeForMemoryNameTheFile) {
    if (!ptm::test::addressLimitAvailable())
        GTEST_SKIP() << "AddressSanitizer: the address space cannot be capped, so memory cannot run out here";
    const ptm::test::TempDir dir("honest-memory");
    struct Case {
        std::string name, head;
        std::uint64_t payload;
        std::string expected;
        std::function<void(const std::string&)> read;
    };
    const std::uint64_t pixels = std::uint64_t(8192) * 8192;
    const std::vector<Case> cases = {
        {"honest.ptm", "PTM_1.2\nPTM_FORMAT_LRGB\n8192\n8192\n1 1 1 1 1 1\n0 0 0 0 0 0\n", pixels * 9,
         "does not fit in memory", [](const std::string& p) { ptm::readPtm(p); }},
        {"floats.ptm", "PTM_1.2\nPTM_FORMAT_LRGB\n4096\n2048\n1 1 1 1 1 1\n0 0 0 0 0 0\n", pixels / 8 * 9,
         "a 4096x2048 PTM (288 MB) does not fit in memory", [](const std::string& p) { ptm::readPtm(p); }},
        {"honest.rti", "3\n8192 8192 3\n9 2 1\n", 72 + pixels * 27, "does not fit in memory",
         [](const std::string& p) { ptm::readRti(p); }},
        {"floats.rti", "3\n2048 2048 3\n9 2 1\n", 72 + pixels / 16 * 27,
         "a 2048x2048 HSH image (432 MB) does not fit in memory", [](const std::string& p) { ptm::readRti(p); }},
        {"honest.lp", "3\n", std::uint64_t(2) << 30, "too large", [](const std::string& p) { ptm::readLp(p, false); }},
    };
    for (const Case& c : cases) {
        const std::string path = dir.file(c.name);
        if (!sparseFile(path, c.head, c.head.size() + c.payload))
            GTEST_SKIP() << "the file system cannot hold sparse files";
        const ChildRun run = runInChild([&] { c.read(path); }, kHeadroom);
        ASSERT_FALSE(run.crashed) << c.name;
        EXPECT_TRUE(run.threw) << c.name << ": " << run.message;
        EXPECT_NE(run.message.find(path), std::string::npos) << run.message;
        EXPECT_NE(run.message.find(c.expected), std::string::npos) << run.message;
    }
}

// A published 2048² LRGB folder (156 MB of float planes and decoded pixels) read where only 64 MB
// more can be mapped.
TEST(ReaderMemory, WebFolderTooLargeForMemoryNamesTheFolder) {
    if (!ptm::test::addressLimitAvailable())
        GTEST_SKIP() << "AddressSanitizer: the address space cannot be capped, so memory cannot run out here";
    const ptm::test::TempDir dir("honest-web-memory");
    const fs::path folder = dir / "web";
    ptm::publishWebRti(ptm::test::smoothPtm(2048, 2048, ptm::PtmFormat::Lrgb), folder.string());
    const ChildRun run = runInChild([&] { ptm::readWebRti(folder.string()); }, kHeadroom / 4);
    ASSERT_FALSE(run.crashed);
    EXPECT_TRUE(run.threw) << run.message;
    EXPECT_NE(run.message.find(folder.string()), std::string::npos) << run.message;
    EXPECT_NE(run.message.find("a 2048x2048 web RTI of 9 planes (156 MB) does not fit in memory"), std::string::npos)
        << run.message;
    EXPECT_NO_THROW(ptm::readWebRti(folder.string())) << "with the memory it needs, it reads";
}
