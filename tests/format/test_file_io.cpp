// SPDX-License-Identifier: Apache-2.0
// Files on disk: readPtm/writePtm, atomic replacement, nothing left behind on failure.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "fixtures.hpp"
#include "ptm/error.hpp"
#include "ptm_test/test_data.hpp"
#include "ptm/file_io.hpp"
#include "ptm_test/temp_dir.hpp"

using namespace ptm;
using namespace ptm::test;
namespace fs = std::filesystem;

namespace {
std::size_t entriesIn(const fs::path& dir) {
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST(FileIo, WriteThenReadMatchesTheEncodedBytes) {
    const ::ptm::test::TempDir dir("write-read");
    const Ptm p = smoothPtm(12, 5, PtmFormat::Rgb);
    const std::string path = (dir / "a.ptm").string();
    writePtm(path, p);
    EXPECT_EQ(readFileBytes(path), encodePtm(p));
    EXPECT_EQ(readPtm(path).data(), decodePtm(encodePtm(p)).data());
    EXPECT_EQ(entriesIn(dir), 1u);  // no temporary file left
    fs::remove_all(dir);
}

TEST(FileIo, ReplacesAnExistingFile) {
    const ::ptm::test::TempDir dir("replace");
    const std::string path = (dir / "a.ptm").string();
    writeFileAtomically(path, bytesOf("old contents that are longer"));
    writeFileAtomically(path, bytesOf("new"));
    EXPECT_EQ(readFileBytes(path), bytesOf("new"));
    EXPECT_EQ(entriesIn(dir), 1u);
    fs::remove_all(dir);
}

TEST(FileIo, AFailedEncodeLeavesTheOldFileAndNoTemporary) {
    const ::ptm::test::TempDir dir("encode-fails");
    const std::string path = (dir / "a.ptm").string();
    writeFileAtomically(path, bytesOf("keep me"));
    WriteParams o;
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = 500;
    try {
        writePtm(path, smoothPtm(8, 4, PtmFormat::Lrgb), o);
        ADD_FAILURE() << "quality 500 accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.field(), "JPEG quality");
    }
    EXPECT_EQ(readFileBytes(path), bytesOf("keep me"));
    EXPECT_EQ(entriesIn(dir), 1u);
    fs::remove_all(dir);
}

TEST(FileIo, WritingIntoAMissingFolderFailsCleanly) {
    const ::ptm::test::TempDir dir("missing-folder");
    const std::string path = (dir / "no" / "such" / "a.ptm").string();
    try {
        writePtm(path, smoothPtm(8, 4, PtmFormat::Lrgb));
        ADD_FAILURE() << "wrote into a missing folder";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find("cannot create a file in folder"), std::string::npos) << e.what();
    }
    EXPECT_EQ(entriesIn(dir), 0u);
    fs::remove_all(dir);
}

TEST(FileIo, ReadErrorsNameTheFile) {
    const ::ptm::test::TempDir dir("read-errors");
    const std::string missing = (dir / "missing.ptm").string();
    try {
        readPtm(missing);
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), missing);
        EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
    }
    EXPECT_THROW(readPtm(dir.string()), Error);  // a folder
    const std::string text = (dir / "notes.ptm").string();
    writeFileAtomically(text, bytesOf("hello\n"));
    try {
        readPtmHeader(text);
        ADD_FAILURE();
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), text + ": not a PTM file (it does not start with a PTM_1.x version line)");
    }
    fs::remove_all(dir);
}

TEST(FileIo, ReadPtmHeaderReadsOnlyTheHeader) {
    // A 65536² LRGB file declares 38.6 GB of payload: created sparse, so only a reader that
    // stops after the header (and checks the payload against the file size) can answer.
    const ::ptm::test::TempDir dir("header-only");
    const std::string path = (dir / "huge.ptm").string();
    const std::string header = "PTM_1.2\nPTM_FORMAT_LRGB\n65536\n65536\n1 1 1 1 1 1\n0 0 0 0 0 0\n";
    const std::uint64_t total = header.size() + std::uint64_t(65536) * 65536 * 9;
    writeFileAtomically(path, bytesOf(header));
    std::error_code ec;
    fs::resize_file(path, total, ec);
    if (ec) {
        fs::remove_all(dir);
        GTEST_SKIP() << "the file system cannot hold a sparse file of " << total << " bytes: " << ec.message();
    }
    const PtmHeader h = readPtmHeader(path);
    EXPECT_EQ(h.width, 65536);
    EXPECT_EQ(h.height, 65536);
    EXPECT_EQ(h.info.fileBytes, total);
    EXPECT_EQ(h.info.headerBytes, header.size());
    fs::resize_file(path, total - 1);
    try {
        readPtmHeader(path);
        ADD_FAILURE() << "a payload one byte short was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    fs::remove_all(dir);
}

TEST(FileIo, ReadPtmHeaderFollowsAHeaderLongerThanItsFirstRead) {
    // Blank lines between header lines are allowed; 300000 of them put the header's end far
    // past the first bytes read, so the reader has to read further.
    const ::ptm::test::TempDir dir("long-header");
    const std::string path = (dir / "blank-lines.ptm").string();
    const std::string header =
        "PTM_1.2\n" + std::string(300000, '\n') + "PTM_FORMAT_LRGB\n1\n1\n1 1 1 1 1 1\n0 0 0 0 0 0\n";
    writeFileAtomically(path, bytesOf(header + std::string(9, '\x7f')));
    const PtmHeader h = readPtmHeader(path);
    EXPECT_EQ(h.width, 1);
    EXPECT_EQ(h.info.headerBytes, header.size());
    EXPECT_EQ(readPtm(path).file.headerBytes, header.size());  // the whole-file reader agrees
    fs::remove_all(dir);
}

// What a signal handler does (ptmkit's SIGINT/SIGTERM): removePendingTemporaryFiles() from another
// thread at arbitrary moments of writes. Whatever moment it hits, no temporary file stays and the
// target holds either its earlier bytes or the complete new ones.
TEST(FileIo, PendingTemporaryFilesRemovedAtAnyMomentLeaveNothing) {
    const ::ptm::test::TempDir dir("pending");
    const std::string path = (dir / "a.bin").string();
    const std::vector<std::uint8_t> earlier = bytesOf("earlier"), next(std::size_t(1) << 20, 7);
    // The target exists before the remover starts: with the remover spinning on the other core,
    // every rewrite below may be interrupted, and the target must still be there, whole.
    writeFileAtomically(path, earlier);
    std::atomic<bool> stop{false};
    std::thread remover([&] {
        while (!stop.load()) removePendingTemporaryFiles();
    });
    int interrupted = 0;
    for (int i = 0; i < 50; ++i) {
        try {
            writeFileAtomically(path, earlier);  // may itself be interrupted: then the try is skipped
        } catch (const Error&) {
            continue;
        }
        try {
            writeFileAtomically(path, next);
        } catch (const Error& e) {
            ++interrupted;
            EXPECT_EQ(e.file(), path);
        }
        const auto now = readFileBytes(path);
        EXPECT_TRUE(now == earlier || now == next) << "try " << i << ": " << now.size() << " bytes";
    }
    stop = true;
    remover.join();
    EXPECT_EQ(entriesIn(dir), 1u);  // the target only
    std::printf("writes interrupted: %d of 50\n", interrupted);
    fs::remove_all(dir);
}
