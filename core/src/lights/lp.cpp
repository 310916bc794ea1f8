// SPDX-License-Identifier: Apache-2.0
// .lp light files: reading (with the quirks of files in circulation) and writing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"

namespace ptm {
namespace {

namespace fs = std::filesystem;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
    while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
    while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
    return s;
}

// A number, with a decimal comma accepted when the token has no '.'.
bool parseNumber(std::string_view tok, double& out) {
    std::string t(tok);
    if (t.find('.') == std::string::npos) {
        const auto comma = t.find(',');
        if (comma != std::string::npos && t.find(',', comma + 1) == std::string::npos) t[comma] = '.';
    }
    if (t.empty()) return false;
    char* end = nullptr;
    out = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(out);
}

}  // namespace

std::vector<LightEntry> parseLp(std::string_view text, const std::string& source) {
    if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
    std::vector<std::pair<int, std::string_view>> lines;  // (line number, content), blank lines dropped
    int lineNo = 0;
    while (!text.empty()) {
        const auto nl = text.find('\n');
        const std::string_view line = trim(text.substr(0, nl));
        ++lineNo;
        if (!line.empty()) lines.emplace_back(lineNo, line);
        if (nl == std::string_view::npos) break;
        text.remove_prefix(nl + 1);
    }
    if (lines.empty()) throw Error("empty file: expected the number of lights on the first line", source, "count");
    double count = 0;
    if (!parseNumber(lines[0].second, count) || count != std::floor(count) || count < 1 || count > 1e6)
        throw Error(
            "line " + std::to_string(lines[0].first) + ": '" + std::string(lines[0].second) + "' is not a light count",
            source, "count");
    const std::size_t n = std::size_t(count);
    if (lines.size() - 1 != n)
        throw Error(
            "declares " + std::to_string(n) + " lights but has " + std::to_string(lines.size() - 1) + " light lines",
            source, "count");
    std::vector<LightEntry> out;
    for (std::size_t i = 1; i <= n; ++i) {
        const auto [no, line] = lines[i];
        const std::string where = "line " + std::to_string(no);
        // The last three whitespace-separated tokens are the numbers; the rest is the name.
        std::string_view rest = line;
        double v[3];
        for (int k = 2; k >= 0; --k) {
            std::size_t end = rest.size();
            std::size_t start = end;
            while (start > 0 && !isSpace(rest[start - 1])) --start;
            const std::string_view tok = rest.substr(start, end - start);
            if ((start == 0 && k > 0) || tok.empty())
                throw Error(where + ": expected 'name x y z', got '" + std::string(line) + "'", source);
            if (!parseNumber(tok, v[k])) {
                if (start == 0)  // the line's first token: a name followed by fewer than three numbers
                    throw Error(
                        where + ": expected 'name x y z' (a name and three numbers), got '" + std::string(line) + "'",
                        source);
                throw Error(where + ": '" + std::string(tok) + "' is not a number", source, "xyz"[k] + std::string());
            }
            rest = trim(rest.substr(0, start));
        }
        if (rest.empty()) throw Error(where + ": the file name is missing", source);
        if (v[0] == 0 && v[1] == 0 && v[2] == 0) throw Error(where + ": the light direction is zero", source);
        // Scaled by the largest component first: 1e300 must not overflow the length to inf.
        const double scale = std::max({std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])});
        for (double& c : v) c /= scale;
        const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        out.push_back({std::string(rest), {}, {float(v[0] / len), float(v[1] / len), float(v[2] / len)}});
    }
    return out;
}

std::vector<LightEntry> readLp(const std::string& path, bool requireFiles) {
    // A light a line of a few dozen bytes: 64 MB is a million lights many times over.
    constexpr std::uintmax_t kMaxLpBytes = std::uintmax_t(64) << 20;
    std::error_code ec;
    if (const auto size = fs::file_size(path, ec); !ec && size > kMaxLpBytes)
        throw Error(std::to_string(size) + " bytes is too large for an .lp file (at most 64 MB)", path);
    const auto bytes = readFileBytes(path);
    auto entries = parseLp(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
    const fs::path dir = fs::path(path).parent_path();
    for (std::size_t i = 0; i < entries.size(); ++i) {
        auto& e = entries[i];
        std::string name = e.name;
        for (char& c : name)
            if (c == '\\') c = '/';
        const bool windowsAbsolute = name.size() > 2 && name[1] == ':' && name[2] == '/';
        std::vector<fs::path> tries;
        if (!windowsAbsolute) tries.push_back(fs::path(name).is_absolute() ? fs::path(name) : dir / name);
        const fs::path base = fs::path(name).filename();
        if (tries.empty() || base != fs::path(name)) tries.push_back(dir / base);
        e.path = tries.front().string();
        bool found = false;
        for (const auto& t : tries) {
            std::error_code ec;
            if (fs::is_regular_file(t, ec)) {
                e.path = t.string();
                found = true;
                break;
            }
        }
        if (!found && requireFiles) {
            std::string tried;
            for (const auto& t : tries) tried += (tried.empty() ? "" : ", ") + t.string();
            throw Error("light " + std::to_string(i) + ": photo '" + e.name + "' not found (tried " + tried + ")",
                        path);
        }
    }
    return entries;
}

std::string formatLp(std::span<const LightEntry> entries) {
    std::string out = std::to_string(entries.size()) + "\n";
    char buf[96];
    for (const auto& e : entries) {
        if (e.name.find_first_of("\r\n") != std::string::npos || trim(e.name).empty())
            throw Error("light name '" + e.name + "' is empty or has a line break", {}, "name");
        const Vec3 d = normalized(e.direction);
        std::snprintf(buf, sizeof buf, " %.6f %.6f %.6f\n", double(d.x), double(d.y), double(d.z));
        out += e.name + buf;
    }
    return out;
}

void writeLp(const std::string& path, std::span<const LightEntry> entries) {
    const std::string text = formatLp(entries);
    writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace ptm
