// Files on disk: readPtm/writePtm, atomic replacement, nothing left behind on failure.
#include <gtest/gtest.h>

#include <filesystem>

#include "fixtures.hpp"
#include "ptm/error.hpp"
#include "test_data.hpp"

using namespace ptm;
using namespace ptm::test;
namespace fs = std::filesystem;

namespace {
std::size_t entriesIn(const fs::path& dir) {
    return std::size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST(FileIo, WriteThenReadMatchesTheEncodedBytes) {
    const fs::path dir = tempDir("write-read");
    const Ptm p = smoothPtm(12, 5, Kind::Rgb);
    const std::string path = (dir / "a.ptm").string();
    writePtm(path, p);
    EXPECT_EQ(readFileBytes(path), encodePtm(p));
    EXPECT_EQ(readPtm(path).data(), decodePtm(encodePtm(p)).data());
    EXPECT_EQ(entriesIn(dir), 1u);  // no temporary file left
    fs::remove_all(dir);
}

TEST(FileIo, ReplacesAnExistingFile) {
    const fs::path dir = tempDir("replace");
    const std::string path = (dir / "a.ptm").string();
    writeFileAtomically(path, bytesOf("old contents that are longer"));
    writeFileAtomically(path, bytesOf("new"));
    EXPECT_EQ(readFileBytes(path), bytesOf("new"));
    EXPECT_EQ(entriesIn(dir), 1u);
    fs::remove_all(dir);
}

TEST(FileIo, AFailedEncodeLeavesTheOldFileAndNoTemporary) {
    const fs::path dir = tempDir("encode-fails");
    const std::string path = (dir / "a.ptm").string();
    writeFileAtomically(path, bytesOf("keep me"));
    WriteOptions o;
    o.format = FileFormat::JpegLrgb;
    o.jpegQuality = 500;
    try {
        writePtm(path, smoothPtm(8, 4, Kind::Lrgb), o);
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
    const fs::path dir = tempDir("missing-folder");
    const std::string path = (dir / "no" / "such" / "a.ptm").string();
    try {
        writePtm(path, smoothPtm(8, 4, Kind::Lrgb));
        ADD_FAILURE() << "wrote into a missing folder";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find("cannot create a file in folder"), std::string::npos) << e.what();
    }
    EXPECT_EQ(entriesIn(dir), 0u);
    fs::remove_all(dir);
}

TEST(FileIo, ReadErrorsNameTheFile) {
    const fs::path dir = tempDir("read-errors");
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
