#pragma once
// A small strict JSON reader (RFC 8259) for the web format's info.json and .tzi indexes:
// no comments, no trailing commas, no NaN/Infinity, bounded nesting. Values keep their
// source order; objects are searched linearly (the files hold a few dozen keys).

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ptm::detail::webjson {

struct Value {
    enum class Type { Null, Bool, Number, String, Array, Object };
    Type type = Type::Null;
    bool boolean = false;
    double number = 0;
    std::string string;
    std::vector<Value> items;      ///< Array elements, or an Object's member values
    std::vector<std::string> keys; ///< Object: the member names, in source order (items[i] is keys[i]'s)

    /// The member named `key` of an object, or nullptr (also for non-objects).
    const Value* find(std::string_view key) const;
    bool isNumber() const { return type == Type::Number; }
    bool isArray() const { return type == Type::Array; }
    bool isObject() const { return type == Type::Object; }
    bool isString() const { return type == Type::String; }
};

/// Parses one JSON document (surrounding whitespace allowed). Throws ptm::Error naming `file`
/// and the byte offset of the first problem.
Value parse(std::string_view text, const std::string& file);

}  // namespace ptm::detail::webjson
