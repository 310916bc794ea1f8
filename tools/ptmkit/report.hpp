// SPDX-License-Identifier: Apache-2.0
#pragma once
// A small ordered key/value tree printed either for people ("key: value" lines) or as JSON,
// so `ptmkit info` builds its answer once and renders it both ways.

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ptmkit {

class ReportValue {
public:
    enum class Type { Null, Bool, Integer, Number, String, Array, Object };

    ReportValue() = default;
    ReportValue(bool b) : type_(Type::Bool), integer_(b) {}
    ReportValue(int i) : type_(Type::Integer), integer_(i) {}
    ReportValue(long long i) : type_(Type::Integer), integer_(i) {}
    ReportValue(std::size_t i) : type_(Type::Integer), integer_(static_cast<long long>(i)) {}
    ReportValue(double d) : type_(Type::Number), number_(d) {}
    ReportValue(float d) : type_(Type::Number), number_(d) {}
    ReportValue(const char* s) : type_(Type::String), string_(s) {}
    ReportValue(std::string s) : type_(Type::String), string_(std::move(s)) {}

    static ReportValue array() { return ReportValue(Type::Array); }
    static ReportValue object() { return ReportValue(Type::Object); }
    template <class T>
    static ReportValue arrayOf(const T& values) {
        ReportValue a = array();
        for (const auto& v : values) a.push(ReportValue(v));
        return a;
    }

    /// Appends to an array.
    ReportValue& push(ReportValue v);
    /// Adds a member to an object (kept in insertion order).
    ReportValue& set(const std::string& key, ReportValue v);

    /// Pretty JSON (2-space indent), non-finite numbers as null.
    std::string json(int indent = 0) const;
    /// Human form: objects as "key: value" lines (nested objects indented), arrays of scalars
    /// on one line, comma-separated.
    std::string text(int indent = 0) const;

private:
    explicit ReportValue(Type t) : type_(t) {}
    std::string scalarText() const;
    bool isScalar() const { return type_ != Type::Array && type_ != Type::Object; }

    Type type_ = Type::Null;
    long long integer_ = 0;
    double number_ = 0;
    std::string string_;
    std::vector<std::pair<std::string, ReportValue>> members_;  // arrays use empty keys
};

/// {"min", "max", "mean"} of n floats (n > 0): the per-plane summary `ptmkit info` prints.
ReportValue planeStats(const float* values, std::size_t n);

}  // namespace ptmkit
