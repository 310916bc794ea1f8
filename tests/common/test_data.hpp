#pragma once
// Access to the shared real test data (../shared/data). Tests that need it call
// PTMKIT_REQUIRE_DATA(path) and are skipped with a visible message when it is absent.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace ptm::test {

/// The data folder: $PTMKIT_TEST_DATA when the test runs, else the configured folder (the cache value,
/// or ../shared/data beside the source tree). dataPath checks that it exists at run time.
inline std::string dataRoot() {
    if (const char* env = std::getenv("PTMKIT_TEST_DATA"); env && *env) return env;
    return PTMKIT_TEST_DATA_DEFAULT;
}

/// Full path of a data file, or "" when the data (or that file) is absent.
inline std::string dataPath(const std::string& relative) {
    const std::string root = dataRoot();
    if (root.empty()) return {};
    std::filesystem::path p = std::filesystem::path(root) / relative;
    return std::filesystem::exists(p) ? p.string() : std::string{};
}

/// A fresh temporary folder for one test.
inline std::filesystem::path tempDir(const std::string& name) {
    auto p = std::filesystem::temp_directory_path() /
             ("ptmkit-test-" + name + "-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
              "-" + std::to_string(reinterpret_cast<std::uintptr_t>(&name) & 0xffff));
    std::filesystem::remove_all(p);
    std::filesystem::create_directories(p);
    return p;
}

}  // namespace ptm::test

/// Declares `const std::string var` = path of the data file, or skips the test visibly.
#define PTMKIT_REQUIRE_DATA(var, relative)                                                          \
    const std::string var = ::ptm::test::dataPath(relative);                                        \
    if (var.empty())                                                                                \
    GTEST_SKIP() << "real test data '" << (relative)                                                \
                 << "' not found: set PTMKIT_TEST_DATA to the shared data folder (e.g. ../shared/data)"
