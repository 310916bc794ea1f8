// SPDX-License-Identifier: Apache-2.0
// Listing a capture folder's photos in natural order.
#include "ptm/photo_io/folder.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iterator>

#include "ptm/error.hpp"

namespace ptm::photo_io {
namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Natural order: digit runs compare as numbers, so x.2 comes before x.10.
bool naturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
            const std::string da = a.substr(i, ie - i), db = b.substr(j, je - j);
            const std::size_t za = da.find_first_not_of('0'), zb = db.find_first_not_of('0');
            const std::string na = za == std::string::npos ? "" : da.substr(za),
                              nb = zb == std::string::npos ? "" : db.substr(zb);
            if (na.size() != nb.size()) return na.size() < nb.size();
            if (na != nb) return na < nb;
            i = ie, j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i, ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

}  // namespace

bool isPhotoFile(const std::string& path) {
    static const char* exts[] = {".jpg", ".jpeg", ".png", ".tif", ".tiff", ".pgm", ".ppm", ".pnm", ".exr", ".hdr"};
    const std::string e = lower(std::filesystem::path(path).extension().string());
    return std::any_of(std::begin(exts), std::end(exts), [&](const char* x) { return e == x; });
}

std::vector<std::string> listPhotos(const std::string& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) throw ptm::Error("not a folder", dir);
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_regular_file(ec) && isPhotoFile(name) && lower(name).find("mask") == std::string::npos)
            names.push_back(name);
    }
    if (ec) throw ptm::Error("cannot list: " + ec.message(), dir);
    std::sort(names.begin(), names.end(), naturalLess);
    std::vector<std::string> out;
    for (const auto& n : names) out.push_back((std::filesystem::path(dir) / n).string());
    return out;
}

}  // namespace ptm::photo_io
