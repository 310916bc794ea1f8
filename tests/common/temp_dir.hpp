// SPDX-License-Identifier: Apache-2.0
#pragma once
// A per-process scratch folder for the tool's tests, removed when the object goes.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace ptmkit::test {

struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& prefix)
        : path(std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()))) {
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
};

}  // namespace ptmkit::test
