// SPDX-License-Identifier: Apache-2.0
// The strict JSON reader (json.hpp): recursive descent with a depth limit, so hostile input can
// neither recurse without bound nor allocate more than a small multiple of its own size.
#include "util/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "ptm/error.hpp"

namespace ptm::detail::json {
namespace {

constexpr int kMaxDepth = 64;
// Values other than the numbers of number arrays cost a Value each (over 100 bytes): three bytes
// of "{}," would cost 40 times the text. The files read hold a few thousand at most (a .dome's
// lights), so a bound keeps any text's tree small; number arrays cost 8 bytes a number.
constexpr std::size_t kMaxValues = std::size_t(1) << 17;

Value numberValue(double x) {
    Value v;
    v.type = Value::Type::Number, v.number = x;
    return v;
}

class Parser {
public:
    Parser(std::string_view text, const std::string& source) : t_(text), source_(source) {}

    Value document() {
        skipBom();
        skipSpace();
        Value v = value(0);
        skipSpace();
        if (pos_ != t_.size()) fail("unexpected text after the JSON value");
        return v;
    }

private:
    std::string_view t_;
    const std::string& source_;
    std::size_t pos_ = 0;
    std::size_t values_ = 0;  // Values made, but numbers of number arrays

    void countValues(std::size_t n) {
        values_ += n;
        if (values_ > kMaxValues) fail("more than " + std::to_string(kMaxValues) + " values outside arrays of numbers");
    }

    [[noreturn]] void fail(const std::string& what) const {
        int line = 1, column = 1;
        for (std::size_t i = 0; i < pos_ && i < t_.size(); ++i) {
            if (t_[i] == '\n')
                ++line, column = 1;
            else
                ++column;
        }
        throw Error(
            "JSON syntax error at line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + what,
            source_);
    }
    void skipBom() {
        if (t_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
    }
    void skipSpace() {
        while (pos_ < t_.size() && (t_[pos_] == ' ' || t_[pos_] == '\t' || t_[pos_] == '\n' || t_[pos_] == '\r'))
            ++pos_;
    }
    char peek() const { return pos_ < t_.size() ? t_[pos_] : '\0'; }
    void expect(char c) {
        if (peek() != c) fail(std::string("expected '") + c + "'");
        ++pos_;
    }
    void literal(std::string_view word) {
        if (t_.substr(pos_, word.size()) != word) fail("unexpected character");
        pos_ += word.size();
    }

    Value value(int depth) {
        if (depth > kMaxDepth) fail("nested deeper than " + std::to_string(kMaxDepth) + " levels");
        Value v;
        if (const char c = peek(); c != '-' && (c < '0' || c > '9')) countValues(1);  // not a number
        switch (peek()) {
            case '{':
                object(v, depth);
                break;
            case '[':
                array(v, depth);
                break;
            case '"':
                v.type = Value::Type::String, v.string = string();
                break;
            case 't':
                literal("true"), v.type = Value::Type::Bool, v.boolean = true;
                break;
            case 'f':
                literal("false"), v.type = Value::Type::Bool;
                break;
            case 'n':
                literal("null");
                break;
            case '\0':
                if (pos_ >= t_.size()) fail("unexpected end of the text");
                fail("unexpected character");
            default:
                v.type = Value::Type::Number, v.number = numberToken();
                break;
        }
        return v;
    }

    void object(Value& v, int depth) {
        v.type = Value::Type::Object;
        std::set<std::string> seen;
        expect('{');
        skipSpace();
        if (peek() == '}') {
            ++pos_;
            return;
        }
        for (;;) {
            skipSpace();
            if (peek() != '"') fail("expected a member name in quotes");
            countValues(1);  // a member's key and place, whatever its value
            std::string key = string();
            if (!seen.insert(key).second) fail("duplicate member \"" + key + "\"");
            skipSpace();
            expect(':');
            skipSpace();
            Value member = value(depth + 1);
            v.keys.push_back(std::move(key));
            v.array.push_back(std::move(member));
            skipSpace();
            if (peek() == ',') {
                ++pos_;
                continue;
            }
            expect('}');
            return;
        }
    }

    void array(Value& v, int depth) {
        v.type = Value::Type::Array;
        expect('[');
        skipSpace();
        if (peek() == ']') {
            ++pos_;
            return;
        }
        for (;;) {
            skipSpace();
            Value element = value(depth + 1);
            if (element.isNumber() && v.array.empty()) {
                v.numbers.push_back(element.number);
            } else {
                if (!v.numbers.empty()) {  // not numbers alone after all: numbers become Values
                    countValues(v.numbers.size());
                    v.array.reserve(v.numbers.size() + 1);
                    for (const double x : v.numbers) v.array.push_back(numberValue(x));
                    v.numbers = {};
                }
                v.array.push_back(std::move(element));
            }
            skipSpace();
            if (peek() == ',') {
                ++pos_;
                continue;
            }
            expect(']');
            return;
        }
    }

    unsigned hex4() {
        if (pos_ + 4 > t_.size()) fail("truncated \\u escape");
        unsigned u = 0;
        for (int k = 0; k < 4; ++k) {
            const char c = t_[pos_++];
            u <<= 4;
            if (c >= '0' && c <= '9')
                u |= unsigned(c - '0');
            else if (c >= 'a' && c <= 'f')
                u |= unsigned(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F')
                u |= unsigned(c - 'A' + 10);
            else
                fail("bad \\u escape");
        }
        return u;
    }

    static void appendUtf8(std::string& out, unsigned cp) {
        if (cp < 0x80) {
            out += char(cp);
        } else if (cp < 0x800) {
            out += char(0xC0 | (cp >> 6)), out += char(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += char(0xE0 | (cp >> 12)), out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
        } else {
            out += char(0xF0 | (cp >> 18)), out += char(0x80 | ((cp >> 12) & 0x3F)),
                out += char(0x80 | ((cp >> 6) & 0x3F)), out += char(0x80 | (cp & 0x3F));
        }
    }

    std::string string() {
        expect('"');
        std::string out;
        for (;;) {
            if (pos_ >= t_.size()) fail("unterminated string");
            const char c = t_[pos_++];
            if (c == '"') return out;
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
            if (c != '\\') {
                out += c;
                continue;
            }
            if (pos_ >= t_.size()) fail("unterminated string");
            switch (t_[pos_++]) {
                case '"':
                    out += '"';
                    break;
                case '\\':
                    out += '\\';
                    break;
                case '/':
                    out += '/';
                    break;
                case 'b':
                    out += '\b';
                    break;
                case 'f':
                    out += '\f';
                    break;
                case 'n':
                    out += '\n';
                    break;
                case 'r':
                    out += '\r';
                    break;
                case 't':
                    out += '\t';
                    break;
                case 'u': {
                    unsigned cp = hex4();
                    if (cp >= 0xD800 && cp < 0xDC00) {
                        if (t_.substr(pos_, 2) != "\\u") fail("unpaired surrogate in a \\u escape");
                        pos_ += 2;
                        const unsigned lo = hex4();
                        if (lo < 0xDC00 || lo >= 0xE000) fail("unpaired surrogate in a \\u escape");
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    } else if (cp >= 0xDC00 && cp < 0xE000) {
                        fail("unpaired surrogate in a \\u escape");
                    }
                    appendUtf8(out, cp);
                    break;
                }
                default:
                    fail("bad escape in a string");
            }
        }
    }

    double numberToken() {
        // -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?
        const std::size_t start = pos_;
        auto digits = [&] {
            const std::size_t d = pos_;
            while (pos_ < t_.size() && t_[pos_] >= '0' && t_[pos_] <= '9') ++pos_;
            return pos_ - d;
        };
        if (peek() == '-') ++pos_;
        if (peek() == '0')
            ++pos_;
        else if (digits() == 0)
            fail("unexpected character");
        if (peek() == '.') {
            ++pos_;
            if (digits() == 0) fail("a number needs digits after '.'");
        }
        if (peek() == 'e' || peek() == 'E') {
            ++pos_;
            if (peek() == '+' || peek() == '-') ++pos_;
            if (digits() == 0) fail("a number needs digits in its exponent");
        }
        double v = 0;
        const auto r = std::from_chars(t_.data() + start, t_.data() + pos_, v);
        if (r.ec != std::errc() || !std::isfinite(v)) {
            pos_ = start;
            fail("number out of range");
        }
        return v;
    }
};

}  // namespace

const Value* Value::find(std::string_view key) const {
    for (std::size_t i = 0; i < keys.size(); ++i)
        if (keys[i] == key) return &array[i];
    return nullptr;
}

Value parse(std::string_view text, const std::string& source) { return Parser(text, source).document(); }

std::string quote(std::string_view text) {
    std::string out = "\"";
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"')
            out += "\\\"";
        else if (c == '\\')
            out += "\\\\";
        else if (c == '\n')
            out += "\\n";
        else if (c == '\r')
            out += "\\r";
        else if (c == '\t')
            out += "\\t";
        else if (u < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", u);
            out += buf;
        } else
            out += c;
    }
    return out + "\"";
}

std::string number(double v) {
    if (!std::isfinite(v)) throw Error("cannot write a non-finite number as JSON");
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace ptm::detail::json
