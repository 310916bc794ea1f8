// SPDX-License-Identifier: Apache-2.0
#include "format/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace ptm::detail {
namespace {
// No real header line comes close; a cap keeps messages short and rejects binary junk early.
constexpr std::size_t kMaxLineLength = 4096;

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
}  // namespace

std::string quoted(std::string_view token) {
    constexpr std::size_t kShown = 40;
    std::string s = "'";
    for (char c : token.substr(0, kShown)) s += (c >= 0x20 && c < 0x7f) ? c : '?';
    if (token.size() > kShown) s += "...";
    return s + "'";
}

std::string shortNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", v);
    return text;
}

void HeaderLines::skipBom() {
    static constexpr std::uint8_t bom[3] = {0xEF, 0xBB, 0xBF};
    if (bytes_.size() - pos_ >= 3 && std::equal(bom, bom + 3, bytes_.begin() + std::ptrdiff_t(pos_))) pos_ += 3;
}

void HeaderLines::needBytesUpTo(std::size_t end) const {
    if (end >= bytes_.size() && bytes_.size() < fileSize_) throw HeaderPrefixTooShort{};
}

bool HeaderLines::peekStartsWith(char prefix) const {
    needBytesUpTo(pos_);
    return pos_ < bytes_.size() && char(bytes_[pos_]) == prefix;
}

std::vector<std::string_view> HeaderLines::next(const char* field) {
    const char* data = reinterpret_cast<const char*>(bytes_.data());
    for (;;) {
        needBytesUpTo(pos_);
        if (pos_ >= bytes_.size()) fail(field, "missing: the header ends early");
        const std::size_t limit = std::min(bytes_.size(), pos_ + kMaxLineLength + 1);
        const char* begin = data + pos_;
        const char* nl = std::find(begin, data + limit, '\n');
        if (nl == data + limit) {
            needBytesUpTo(limit);
            if (limit == bytes_.size()) fail(field, "missing: the header ends without a newline");
            fail(field, "header line longer than " + std::to_string(kMaxLineLength) + " characters");
        }
        pos_ = std::size_t(nl - data) + 1;
        std::vector<std::string_view> tokens;
        const char* p = begin;
        while (p < nl) {
            while (p < nl && isBlank(*p)) ++p;
            const char* q = p;
            while (q < nl && !isBlank(*q)) ++q;
            if (q > p) tokens.emplace_back(p, std::size_t(q - p));
            p = q;
        }
        if (!tokens.empty()) return tokens;  // blank lines between header lines are tolerated
    }
}

void HeaderLines::fail(const char* field, const std::string& message) const { throw Error(message, name_, field); }

void HeaderLines::expectCount(const std::vector<std::string_view>& tokens, std::size_t count, const char* field,
                              const char* what) const {
    if (tokens.size() != count)
        fail(field, "expected " + std::to_string(count) + " " + what + ", found " + std::to_string(tokens.size()));
}

std::int64_t HeaderLines::integer(std::string_view token, const char* field, std::int64_t lo, std::int64_t hi) const {
    std::string_view digits = token;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // "+512" is tolerated
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (digits.empty() || digits.front() == '+' || ec == std::errc::invalid_argument ||
        end != digits.data() + digits.size())
        fail(field, quoted(token) + " is not an integer");
    if (ec == std::errc::result_out_of_range || value < lo || value > hi)
        fail(field, quoted(token) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
    return value;
}

float HeaderLines::finiteFloat(std::string_view token, const char* field) const {
    std::string_view text = token;
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    float value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || text.front() == '+' || ec == std::errc::invalid_argument || end != text.data() + text.size())
        fail(field, quoted(token) + " is not a number");
    if (ec == std::errc::result_out_of_range) fail(field, quoted(token) + " is outside the float range");
    if (!std::isfinite(value)) fail(field, quoted(token) + " is not finite");
    return value;
}

}  // namespace ptm::detail
