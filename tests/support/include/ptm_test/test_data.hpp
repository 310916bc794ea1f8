// SPDX-License-Identifier: Apache-2.0
#pragma once
// Access to the shared real test data (../shared/data). Tests that need it call
// PTMKIT_REQUIRE_DATA(path) and are skipped with a visible message when it is absent, or fail when
// the environment sets PTMKIT_REQUIRE_DATA=1 (CI: a run where every data test skips must not pass).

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

/// True when PTMKIT_REQUIRE_DATA=1: a missing data file is a failure, not a skip.
inline bool dataRequired() {
    const char* env = std::getenv("PTMKIT_REQUIRE_DATA");
    return env && std::string(env) == "1";
}

/// Full path of a data file, or "" when the data (or that file) is absent.
inline std::string dataPath(const std::string& relative) {
    const std::string root = dataRoot();
    if (root.empty()) return {};
    std::filesystem::path p = std::filesystem::path(root) / relative;
    return std::filesystem::exists(p) ? p.string() : std::string{};
}

}  // namespace ptm::test

/// Declares `const std::string var` = path of the data file, or skips the test visibly (fails it
/// under PTMKIT_REQUIRE_DATA=1).
#define PTMKIT_REQUIRE_DATA(var, relative)                                             \
    const std::string var = ::ptm::test::dataPath(relative);                           \
    if (!var.empty()) {                                                                \
    } else if (::ptm::test::dataRequired())                                            \
        FAIL() << PTMKIT_MISSING_DATA_MESSAGE(relative) << " (PTMKIT_REQUIRE_DATA=1)"; \
    else                                                                               \
        GTEST_SKIP() << PTMKIT_MISSING_DATA_MESSAGE(relative)

#define PTMKIT_MISSING_DATA_MESSAGE(relative) \
    "real test data '" << (relative)          \
                       << "' not found: set PTMKIT_TEST_DATA to the shared data folder (e.g. ../shared/data)"
