// SPDX-License-Identifier: Apache-2.0
#pragma once
// Line-oriented parsing of the ASCII headers of .ptm and .rti files. A header is read line by
// line so the binary payload starts exactly after the '\n' that ends the last header line
// (payload bytes such as 0x0A or 0x20 must never be skipped as whitespace).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ptm/error.hpp"

namespace ptm::detail {

/// Thrown by HeaderLines when a header runs past the bytes it was given but the file has more:
/// the caller reads a longer prefix and parses again.
struct HeaderPrefixTooShort {};

/// Walks header lines of `bytes`, the first bytes of a file of `fileSize` bytes (all of it by
/// default). Tolerates CRLF, trailing blanks, tabs as separators and blank lines between
/// header lines.
class HeaderLines {
public:
    HeaderLines(std::span<const std::uint8_t> bytes, std::string name)
        : HeaderLines(bytes, bytes.size(), std::move(name)) {}
    HeaderLines(std::span<const std::uint8_t> bytes, std::uint64_t fileSize, std::string name)
        : bytes_(bytes), fileSize_(fileSize), name_(std::move(name)) {}

    /// Skips a UTF-8 byte order mark at the current position (start of file).
    void skipBom();
    /// The next non-blank line split into tokens; throws (naming `field`) when the file ends first.
    std::vector<std::string_view> next(const char* field);
    /// True when the next line starts with `prefix` (used for '#' comment lines).
    bool peekStartsWith(char prefix) const;
    /// Position just after the last line returned by next().
    std::size_t position() const { return pos_; }
    /// Bytes of the file left after position().
    std::uint64_t remaining() const { return fileSize_ - pos_; }
    const std::string& name() const { return name_; }

    /// Throws ptm::Error("<name>: <field>: <message>").
    [[noreturn]] void fail(const char* field, const std::string& message) const;

    /// Requires exactly `count` tokens on a line.
    void expectCount(const std::vector<std::string_view>& tokens, std::size_t count, const char* field,
                     const char* what) const;

    /// A decimal integer (optional sign; a '+' is tolerated) within [lo, hi].
    std::int64_t integer(std::string_view token, const char* field, std::int64_t lo, std::int64_t hi) const;
    /// A finite float.
    float finiteFloat(std::string_view token, const char* field) const;

private:
    // Throws HeaderPrefixTooShort if the prefix ends at `end` before the file does.
    void needBytesUpTo(std::size_t end) const;

    std::span<const std::uint8_t> bytes_;
    std::uint64_t fileSize_;
    std::string name_;
    std::size_t pos_ = 0;
};

/// Quotes a token for messages, shortened to a readable length.
std::string quoted(std::string_view token);
/// A number for messages, in %g form (1e+30, not thirty digits).
std::string shortNumber(double v);

}  // namespace ptm::detail
