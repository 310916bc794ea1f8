// SPDX-License-Identifier: Apache-2.0
#include "report.hpp"

#include <algorithm>
#include <cmath>

namespace ptmkit {
namespace {

std::string quote(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\r':
                out += "\\r";
                break;
            case '\t':
                out += "\\t";
                break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += char(c);  // UTF-8 passes through
                }
        }
    }
    return out + "\"";
}

std::string number(double d, int digits = 9) {
    if (!std::isfinite(d)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*g", digits, d);
    return buf;
}

}  // namespace

ReportValue& ReportValue::push(ReportValue v) {
    members_.emplace_back(std::string(), std::move(v));
    return members_.back().second;
}

ReportValue& ReportValue::set(const std::string& key, ReportValue v) {
    members_.emplace_back(key, std::move(v));
    return members_.back().second;
}

std::string ReportValue::scalarText() const {
    switch (type_) {
        case Type::Null:
            return "null";
        case Type::Bool:
            return integer_ ? "true" : "false";
        case Type::Integer:
            return std::to_string(integer_);
        case Type::Number:
            return number(number_);
        case Type::String:
            return quote(string_);
        default:
            return "";
    }
}

std::string ReportValue::json(int indent) const {
    if (isScalar()) return scalarText();
    const bool isArray = type_ == Type::Array;
    if (members_.empty()) return isArray ? "[]" : "{}";
    bool flat = isArray;
    for (const auto& m : members_) flat = flat && m.second.isScalar();
    if (flat) {  // arrays of numbers stay on one line
        std::string out = "[";
        for (std::size_t i = 0; i < members_.size(); ++i) out += (i ? ", " : "") + members_[i].second.json();
        return out + "]";
    }
    const std::string pad(std::size_t(indent + 2), ' ');
    std::string out = isArray ? "[\n" : "{\n";
    for (std::size_t i = 0; i < members_.size(); ++i) {
        out += pad;
        if (!isArray) out += quote(members_[i].first) + ": ";
        out += members_[i].second.json(indent + 2);
        out += i + 1 < members_.size() ? ",\n" : "\n";
    }
    return out + std::string(std::size_t(indent), ' ') + (isArray ? "]" : "}");
}

std::string ReportValue::text(int indent) const {
    if (type_ == Type::String) return string_;
    if (type_ == Type::Number) return number(number_, 6);  // people read 6 digits, JSON keeps 9
    if (isScalar()) return scalarText();
    bool flat = true;
    for (const auto& m : members_) flat = flat && m.second.isScalar();
    // Arrays of scalars, and small records such as {min, max, mean}, fit on one line.
    if (flat && (type_ == Type::Array || (indent > 0 && members_.size() <= 4))) {
        std::string out;
        for (std::size_t i = 0; i < members_.size(); ++i) {
            if (i) out += ", ";
            if (type_ == Type::Object) out += members_[i].first + " ";
            out += members_[i].second.text();
        }
        return out;
    }
    std::string out;
    const std::string pad(std::size_t(indent), ' ');
    for (std::size_t i = 0; i < members_.size(); ++i) {
        const auto& [key, value] = members_[i];
        std::string label = key;
        if (type_ == Type::Array) label.append("[").append(std::to_string(i)).append("]");
        const std::string body = value.text(indent + 2);
        if (body.find('\n') == std::string::npos)
            out += pad + label + ": " + body + "\n";
        else
            out += pad + label + ":\n" + body;
    }
    return out;
}

ReportValue planeStats(const float* values, std::size_t n) {
    const auto [lo, hi] = std::minmax_element(values, values + n);
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += values[i];
    ReportValue s = ReportValue::object();
    s.set("min", *lo);
    s.set("max", *hi);
    s.set("mean", sum / double(n));
    return s;
}

}  // namespace ptmkit
