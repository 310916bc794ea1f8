// SPDX-License-Identifier: Apache-2.0
#include "ptm_options.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>
#include <system_error>

#include "ptm/error.hpp"

namespace ptmkit::oiio_ptm {
namespace {

constexpr std::string_view kPrefix = "ptm:";

/// Throws "ptm:<key>: <what> '<value>' <hint>" (built by appending: GCC 12 misreports
/// operator+ chains on string_views under -Wrestrict).
[[noreturn]] void fail(std::string_view key, std::string_view what, std::optional<std::string_view> value = {},
                       std::string_view hint = {}) {
    std::string message(what);
    if (value) message.append(" '").append(*value).append("'");
    if (!hint.empty()) message.append(" ").append(hint);
    std::string field(kPrefix);
    field.append(key);
    throw ptm::Error(message, {}, field);
}

/// Comma- and/or blank-separated finite numbers ("0.5,0.3", "0.5, 0.3, 0.8", "3").
std::vector<float> parseNumbers(std::string_view key, std::string_view text) {
    std::vector<float> values;
    std::size_t i = 0;
    while (i < text.size()) {
        if (text[i] == ',' || text[i] == ' ' || text[i] == '\t') {
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j < text.size() && text[j] != ',' && text[j] != ' ' && text[j] != '\t') ++j;
        std::string_view token = text.substr(i, j - i);
        if (!token.empty() && token.front() == '+') token.remove_prefix(1);
        float v = 0;
        const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
        if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(v))
            fail(key, "expected a list of finite numbers, got", text);
        values.push_back(v);
        i = j;
    }
    return values;
}

float parseScalar(std::string_view key, std::string_view text) {
    const std::vector<float> v = parseNumbers(key, text);
    if (v.size() != 1) fail(key, "expected one number, got", text);
    return v[0];
}

/// "x,y" (a point of the unit disc; z follows) or "x,y,z" (any non-zero direction).
ptm::Vec3 parseLight(std::string_view key, std::string_view text) {
    const std::vector<float> v = parseNumbers(key, text);
    ptm::Vec3 light;
    if (v.size() == 2) {
        const float r2 = v[0] * v[0] + v[1] * v[1];
        if (r2 > 1.0f) fail(key, "light x,y =", text, "lies outside the unit disc (give x,y,z instead)");
        light = {v[0], v[1], std::sqrt(1.0f - r2)};
    } else if (v.size() == 3) {
        light = {v[0], v[1], v[2]};
    } else {
        fail(key, "expected x,y or x,y,z, got", text);
    }
    if (light.x == 0 && light.y == 0 && light.z == 0) fail(key, "the light direction must not be zero");
    return light;  // as given: the core normalises (so a read equals the core's own relighting of it)
}

ptm::RelightMode parseMode(std::string_view key, std::string_view text) {
    for (ptm::RelightMode m : {ptm::RelightMode::Default, ptm::RelightMode::DiffuseGain, ptm::RelightMode::Specular,
                               ptm::RelightMode::Normals})
        if (text == modeName(m)) return m;
    fail(key, "unknown mode", text, "(default, diffuse-gain, specular, normals)");
}

}  // namespace

const char* modeName(ptm::RelightMode mode) {
    switch (mode) {
        case ptm::RelightMode::Default:
            return "default";
        case ptm::RelightMode::DiffuseGain:
            return "diffuse-gain";
        case ptm::RelightMode::Specular:
            return "specular";
        case ptm::RelightMode::Normals:
            return "normals";
    }
    return "default";
}

void applyOption(ReadParams& o, std::string_view key, std::string_view value) {
    if (key.substr(0, kPrefix.size()) == kPrefix) key.remove_prefix(kPrefix.size());
    if (key == "light") {
        o.light = parseLight(key, value);
    } else if (key == "mode") {
        o.params.mode = parseMode(key, value);
    } else if (key == "gain") {
        o.params.gain = parseScalar(key, value);
    } else if (key == "kd") {
        o.params.kd = parseScalar(key, value);
    } else if (key == "ks") {
        o.params.ks = parseScalar(key, value);
    } else if (key == "exponent") {
        o.params.exponent = parseScalar(key, value);
        if (o.params.exponent < 0) fail(key, "the exponent must be >= 0");
    } else if (key == "output") {
        if (value == "relit")
            o.coefficients = false;
        else if (value == "coefficients")
            o.coefficients = true;
        else
            fail(key, "unknown output", value, "(relit, coefficients)");
    } else if (key == "type") {
        if (value == "uint8")
            o.floatOutput = false;
        else if (value == "float")
            o.floatOutput = true;
        else
            fail(key, "unknown type", value, "(uint8, float)");
    } else {
        fail(key, "unknown option (light, mode, gain, kd, ks, exponent, output, type)");
    }
}

void applyConfig(ReadParams& o, const OIIO::ImageSpec& config) {
    for (const OIIO::ParamValue& p : config.extra_attribs) {
        const std::string name = p.name().string();
        if (name.compare(0, kPrefix.size(), kPrefix) != 0) continue;
        // Numbers and arrays print as "0.5, 0.3, 0.8", strings as themselves.
        const std::string value = p.get_string(0);
        applyOption(o, name, value);
    }
}

void applyQuery(ReadParams& o, std::string_view query) {
    while (!query.empty()) {
        const std::size_t amp = query.find('&');
        const std::string_view item = query.substr(0, amp);
        query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
        if (item.empty()) continue;
        const std::size_t eq = item.find('=');
        if (eq == std::string_view::npos) fail(item, "query item", item, "has no '=value'");
        applyOption(o, item.substr(0, eq), item.substr(eq + 1));
    }
}

SplitName splitQueryName(const std::string& name) {
    const std::size_t q = name.rfind('?');
    std::error_code ec;
    if (q == std::string::npos || std::filesystem::exists(name, ec)) return {name, {}};
    return {name.substr(0, q), name.substr(q + 1)};
}

}  // namespace ptmkit::oiio_ptm
