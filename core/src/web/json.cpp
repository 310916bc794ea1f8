#include "web/json.hpp"

#include <charconv>
#include <cmath>

#include "ptm/error.hpp"

namespace ptm::detail::webjson {

const Value* Value::find(std::string_view key) const {
    if (type != Type::Object) return nullptr;
    for (std::size_t i = 0; i < keys.size(); ++i)
        if (keys[i] == key) return &items[i];
    return nullptr;
}

namespace {

constexpr int kMaxDepth = 64;

class Parser {
public:
    Parser(std::string_view text, const std::string& file) : s_(text), file_(file) {}

    Value document() {
        skipSpace();
        Value v = value(0);
        skipSpace();
        if (pos_ != s_.size()) fail("unexpected text after the document");
        return v;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw Error("JSON syntax error at byte " + std::to_string(pos_) + ": " + what, file_);
    }
    void skipSpace() {
        while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
            ++pos_;
    }
    bool eat(char c) {
        if (pos_ < s_.size() && s_[pos_] == c) {
            ++pos_;
            return true;
        }
        return false;
    }
    void expect(char c) {
        if (!eat(c)) fail(std::string("expected '") + c + "'");
    }
    void literal(std::string_view word) {
        if (s_.substr(pos_, word.size()) != word) fail("unknown literal");
        pos_ += word.size();
    }

    Value value(int depth) {
        if (depth > kMaxDepth) fail("nesting deeper than 64");
        if (pos_ >= s_.size()) fail("unexpected end");
        Value v;
        switch (s_[pos_]) {
        case '{': {
            ++pos_;
            v.type = Value::Type::Object;
            skipSpace();
            if (eat('}')) return v;
            do {
                skipSpace();
                if (pos_ >= s_.size() || s_[pos_] != '"') fail("expected a member name");
                std::string key = string();
                skipSpace();
                expect(':');
                skipSpace();
                v.keys.push_back(std::move(key));
                v.items.push_back(value(depth + 1));
                skipSpace();
            } while (eat(','));
            expect('}');
            return v;
        }
        case '[': {
            ++pos_;
            v.type = Value::Type::Array;
            skipSpace();
            if (eat(']')) return v;
            do {
                skipSpace();
                v.items.push_back(value(depth + 1));
                skipSpace();
            } while (eat(','));
            expect(']');
            return v;
        }
        case '"':
            v.type = Value::Type::String;
            v.string = string();
            return v;
        case 't': literal("true"); v.type = Value::Type::Bool; v.boolean = true; return v;
        case 'f': literal("false"); v.type = Value::Type::Bool; return v;
        case 'n': literal("null"); return v;
        default:
            v.type = Value::Type::Number;
            v.number = number();
            return v;
        }
    }

    double number() {
        const std::size_t start = pos_;
        eat('-');
        if (pos_ >= s_.size() || !(s_[pos_] >= '0' && s_[pos_] <= '9')) fail("expected a value");
        if (s_[pos_] == '0') ++pos_;
        else digits();
        if (eat('.')) {
            if (!digits()) fail("expected digits after '.'");
        }
        if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
            ++pos_;
            if (!eat('+')) eat('-');
            if (!digits()) fail("expected exponent digits");
        }
        double d = 0;
        const auto [end, ec] = std::from_chars(s_.data() + start, s_.data() + pos_, d);
        if (ec != std::errc() || end != s_.data() + pos_ || !std::isfinite(d)) {
            pos_ = start;
            fail("number out of range");
        }
        return d;
    }
    bool digits() {
        const std::size_t start = pos_;
        while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9') ++pos_;
        return pos_ > start;
    }
    unsigned hex4() {
        if (pos_ + 4 > s_.size()) fail("short \\u escape");
        unsigned u = 0;
        for (int i = 0; i < 4; ++i) {
            const char c = s_[pos_++];
            u <<= 4;
            if (c >= '0' && c <= '9') u |= unsigned(c - '0');
            else if (c >= 'a' && c <= 'f') u |= unsigned(c - 'a' + 10);
            else if (c >= 'A' && c <= 'F') u |= unsigned(c - 'A' + 10);
            else fail("bad \\u escape");
        }
        return u;
    }
    static void appendUtf8(std::string& out, unsigned cp) {
        if (cp < 0x80) out += char(cp);
        else if (cp < 0x800) { out += char(0xC0 | (cp >> 6)); out += char(0x80 | (cp & 0x3F)); }
        else if (cp < 0x10000) {
            out += char(0xE0 | (cp >> 12)); out += char(0x80 | ((cp >> 6) & 0x3F)); out += char(0x80 | (cp & 0x3F));
        } else {
            out += char(0xF0 | (cp >> 18)); out += char(0x80 | ((cp >> 12) & 0x3F));
            out += char(0x80 | ((cp >> 6) & 0x3F)); out += char(0x80 | (cp & 0x3F));
        }
    }
    std::string string() {
        expect('"');
        std::string out;
        while (true) {
            if (pos_ >= s_.size()) fail("unterminated string");
            const char c = s_[pos_++];
            if (c == '"') return out;
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string");
            if (c != '\\') {
                out += c;
                continue;
            }
            if (pos_ >= s_.size()) fail("unterminated escape");
            switch (s_[pos_++]) {
            case '"': out += '"'; break;
            case '\\': out += '\\'; break;
            case '/': out += '/'; break;
            case 'b': out += '\b'; break;
            case 'f': out += '\f'; break;
            case 'n': out += '\n'; break;
            case 'r': out += '\r'; break;
            case 't': out += '\t'; break;
            case 'u': {
                unsigned cp = hex4();
                if (cp >= 0xD800 && cp < 0xDC00) {  // a surrogate pair
                    if (!eat('\\') || !eat('u')) fail("lone surrogate");
                    const unsigned lo = hex4();
                    if (lo < 0xDC00 || lo >= 0xE000) fail("bad surrogate pair");
                    cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                } else if (cp >= 0xDC00 && cp < 0xE000) {
                    fail("lone surrogate");
                }
                appendUtf8(out, cp);
                break;
            }
            default: fail("unknown escape");
            }
        }
    }

    std::string_view s_;
    const std::string& file_;
    std::size_t pos_ = 0;
};

}  // namespace

Value parse(std::string_view text, const std::string& file) { return Parser(text, file).document(); }

}  // namespace ptm::detail::webjson
