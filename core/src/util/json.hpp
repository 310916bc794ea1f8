// SPDX-License-Identifier: Apache-2.0
#pragma once
// A small strict JSON reader and writer (RFC 8259) for the small JSON files the core reads and
// writes (relight's .dome, the web format's info.json and .tzi indexes): no comments, no trailing
// commas, no NaN/Infinity, no duplicate keys, depth and size bounded, numbers as doubles.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ptm::detail::json {

struct Value {
    enum class Type : std::uint8_t { Null, Bool, Number, String, Array, Object };
    Type type = Type::Null;
    bool boolean = false;
    double number = 0;
    std::string string;
    /// An array's elements, or an object's member values (keys[i] names array[i], keys unique, in
    /// the file's order). An array of numbers alone holds them in `numbers` instead, 8 bytes each
    /// rather than a Value each: the long arrays (tile offsets, bases) are numbers.
    std::vector<Value> array;
    std::vector<double> numbers;
    std::vector<std::string> keys;

    /// The member named `key` of an object, or nullptr (also for non-objects).
    const Value* find(std::string_view key) const;
    /// An array's length, whichever vector holds it.
    std::size_t size() const { return array.size() + numbers.size(); }
    bool isNumber() const { return type == Type::Number; }
    bool isArray() const { return type == Type::Array; }
    bool isObject() const { return type == Type::Object; }
    bool isString() const { return type == Type::String; }
};

/// Parses one JSON text. Throws ptm::Error naming `source`, the line and column and the problem.
Value parse(std::string_view text, const std::string& source);

/// A JSON string literal (quotes and escapes) of UTF-8 text.
std::string quote(std::string_view text);
/// A number as JSON: the shortest decimal that reads back as the same double (finite only).
std::string number(double v);

}  // namespace ptm::detail::json
