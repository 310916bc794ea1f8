// SPDX-License-Identifier: Apache-2.0
#pragma once
// The tests' one temporary folder: a fresh, unique folder (mkdtemp, so parallel CTest runs and
// repeated runs never share one) under the system's temporary directory, removed with everything in
// it when the object goes. It converts to its path, so `dir / "a.ptm"` and `fs::exists(dir)` read
// like a path.

#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace ptm::test {

class TempDir {
public:
    /// `name` says which test the folder belongs to (it shows in the folder's name).
    explicit TempDir(const std::string& name) {
        const std::string pattern =
            (std::filesystem::temp_directory_path() / ("ptmkit-test-" + name + "-XXXXXX")).string();
        std::vector<char> buffer(pattern.begin(), pattern.end());
        buffer.push_back('\0');
        if (!::mkdtemp(buffer.data())) throw std::runtime_error("cannot create a temporary folder " + pattern);
        // Canonical, so tests that compare paths (the viewer's server) see no symbolic links.
        path = std::filesystem::canonical(buffer.data());
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    operator const std::filesystem::path&() const noexcept { return path; }
    std::filesystem::path operator/(const std::filesystem::path& name) const { return path / name; }
    /// The full name of `name` in the folder, as a string.
    std::string file(const std::string& name) const { return (path / name).string(); }
    std::string string() const { return path.string(); }
    /// Writes a text file `name` in the folder.
    void write(const std::string& name, const std::string& text) const { std::ofstream(path / name) << text; }

    std::filesystem::path path;
};

}  // namespace ptm::test
