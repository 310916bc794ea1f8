// SPDX-License-Identifier: Apache-2.0
// relight's .dome files (lights.hpp): reading, writing, and the lamps they give the fit.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/lights.hpp"
#include "util/json.hpp"

namespace ptm {
namespace {

namespace json = detail::json;
using json::Value;

constexpr const char* kConfigurations[] = {"directional", "spherical", "lights3d"};

struct Reader {
    const std::string& source;

    [[noreturn]] void fail(const std::string& field, const std::string& what) const {
        throw Error(what, source, field);
    }

    double number(const Value& v, const std::string& field) const {
        if (v.type != Value::Type::Number) fail(field, "expected a number");
        return v.number;
    }
    double length(const Value& root, const char* key) const {
        const Value* v = root.find(key);
        if (!v || v->type == Value::Type::Null) return 0;
        const double x = number(*v, key);
        if (x < 0) fail(key, "must not be negative");
        return x;
    }
    std::string text(const Value& root, const char* key) const {
        const Value* v = root.find(key);
        if (!v || v->type == Value::Type::Null) return {};
        if (v->type != Value::Type::String) fail(key, "expected a string");
        return v->string;
    }
    // An array of objects {x, y, z} (or {r, g, b}).
    template <typename T>
    std::vector<T> triples(const Value& root, const char* key, const char* names) const {
        std::vector<T> out;
        const Value* v = root.find(key);
        if (!v || v->type == Value::Type::Null) return out;
        if (v->type != Value::Type::Array) fail(key, "expected an array");
        for (std::size_t i = 0; i < v->size(); ++i) {
            const std::string field = std::string(key) + "[" + std::to_string(i) + "]";
            if (i >= v->array.size() || v->array[i].type != Value::Type::Object)  // numbers alone are in v->numbers
                fail(field, "expected an object with members " + std::string(names, 1) + ", " +
                                std::string(names + 1, 1) + ", " + std::string(names + 2, 1));
            const Value& e = v->array[i];
            double c[3];
            for (int k = 0; k < 3; ++k) {
                const std::string name(names + k, 1);
                const Value* m = e.find(name);
                if (!m) fail(field + "." + name, "missing");
                c[k] = number(*m, field + "." + name);
            }
            out.push_back(T{float(c[0]), float(c[1]), float(c[2])});
        }
        return out;
    }
};

std::string lightField(const char* array, std::size_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

}  // namespace

// A dome of thousands of lights is a few hundred kB; the limit bounds the parsed tree.
constexpr std::size_t kMaxDomeBytes = std::size_t(1) << 20;

Dome parseDome(std::string_view text, const std::string& source) {
    if (text.size() > kMaxDomeBytes)
        throw Error(std::to_string(text.size()) + " bytes is too large for a .dome (at most 1 MB)", source);
    const Value root = json::parse(text, source);
    const Reader r{source};
    if (root.type != Value::Type::Object) r.fail({}, "a .dome file holds one JSON object");
    Dome d;
    d.label = r.text(root, "label");
    d.notes = r.text(root, "notes");
    d.imageWidth = r.length(root, "imageWidth");
    d.domeDiameter = r.length(root, "domeDiameter");
    if (const Value* v = root.find("verticalOffset"); v && v->type != Value::Type::Null)
        d.verticalOffset = r.number(*v, "verticalOffset");
    if (const Value* v = root.find("lightConfiguration"); v && v->type != Value::Type::Null) {
        if (v->type != Value::Type::String) r.fail("lightConfiguration", "expected a string");
        int k = 0;
        while (k < 3 && v->string != kConfigurations[k]) ++k;
        if (k == 3) r.fail("lightConfiguration", "'" + v->string + "' is not directional, spherical or lights3d");
        d.lightConfiguration = DomeLights(k);
    }
    d.directions = r.triples<Vec3>(root, "directions", "xyz");
    d.positions3d = r.triples<Vec3>(root, "positions3d", "xyz");
    d.ledAdjust = r.triples<std::array<float, 3>>(root, "ledAdjust", "rgb");
    for (std::size_t i = 0; i < d.directions.size(); ++i) {
        const Vec3& l = d.directions[i];
        if (!std::isfinite(l.x) || !std::isfinite(l.y) || !std::isfinite(l.z) || (l.x == 0 && l.y == 0 && l.z == 0))
            r.fail(lightField("directions", i), "light " + std::to_string(i) + ": zero or not finite");
        d.directions[i] = normalized(l);
    }
    for (std::size_t i = 0; i < d.positions3d.size(); ++i) {
        const Vec3& p = d.positions3d[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            r.fail(lightField("positions3d", i), "light " + std::to_string(i) + ": not finite");
    }
    for (std::size_t i = 0; i < d.ledAdjust.size(); ++i)
        for (float g : d.ledAdjust[i])
            if (!(g > 0) || !std::isfinite(g))
                r.fail(lightField("ledAdjust", i),
                       "light " + std::to_string(i) + ": gains must be positive and finite");
    if (!std::isfinite(d.imageWidth) || !std::isfinite(d.domeDiameter) || !std::isfinite(d.verticalOffset))
        r.fail({}, "lengths must be finite");
    return d;
}

Dome readDome(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > kMaxDomeBytes)
        throw Error(std::to_string(size) + " bytes is too large for a .dome (at most 1 MB)", path);
    const auto bytes = readFileBytes(path);
    return parseDome(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
}

namespace {

std::string triplesJson(const std::vector<Vec3>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i)
        s += std::string(i ? ",\n" : "\n") + "        { \"x\": " + json::number(v[i].x) +
             ", \"y\": " + json::number(v[i].y) + ", \"z\": " + json::number(v[i].z) + " }";
    return s + (v.empty() ? "]" : "\n    ]");
}

std::string gainsJson(const std::vector<std::array<float, 3>>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i)
        s += std::string(i ? ",\n" : "\n") + "        { \"r\": " + json::number(v[i][0]) +
             ", \"g\": " + json::number(v[i][1]) + ", \"b\": " + json::number(v[i][2]) + " }";
    return s + (v.empty() ? "]" : "\n    ]");
}

}  // namespace

std::string formatDome(const Dome& d) {
    std::vector<Vec3> sphere;
    if (d.domeDiameter > 0)
        for (const Vec3& l : d.directions) {
            const Vec3 n = normalized(l);
            const double r = d.domeDiameter / 2;
            sphere.push_back({float(n.x * r), float(n.y * r), float(n.z * r + d.verticalOffset)});
        }
    std::string s = "{\n";
    s += "    \"label\": " + json::quote(d.label) + ",\n";
    s += "    \"notes\": " + json::quote(d.notes) + ",\n";
    s += "    \"imageWidth\": " + json::number(d.imageWidth) + ",\n";
    s += "    \"domeDiameter\": " + json::number(d.domeDiameter) + ",\n";
    s += "    \"verticalOffset\": " + json::number(d.verticalOffset) + ",\n";
    s += "    \"lightConfiguration\": " + json::quote(kConfigurations[int(d.lightConfiguration)]) + ",\n";
    s += "    \"directions\": " + triplesJson(d.directions) + ",\n";
    s += "    \"positionsSphere\": " + triplesJson(sphere) + ",\n";
    s += "    \"positions3d\": " + triplesJson(d.positions3d) + ",\n";
    s += "    \"ledAdjust\": " + gainsJson(d.ledAdjust) + "\n";
    return s + "}\n";
}

void writeDome(const std::string& path, const Dome& dome) {
    const std::string text = formatDome(dome);
    writeFileAtomically(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::optional<NearLights> domeNearLights(const Dome& d, std::size_t count, const std::string& source) {
    const auto countError = [&](const char* field, std::size_t have) {
        throw Error(
            "the dome has " + std::to_string(have) + " lights but there are " + std::to_string(count) + " photos",
            source, field);
    };
    if (!d.ledAdjust.empty() && d.ledAdjust.size() != count) countError("ledAdjust", d.ledAdjust.size());
    if (d.lightConfiguration == DomeLights::Directional) {
        if (!d.directions.empty() && d.directions.size() != count) countError("directions", d.directions.size());
        return std::nullopt;
    }
    NearLights lamps;
    lamps.imageWidth = d.imageWidth;
    if (!(d.imageWidth > 0))
        throw Error("a zero or missing image width with lamp positions in mm: the fit cannot place the pixels", source,
                    "imageWidth");
    if (d.lightConfiguration == DomeLights::Spherical) {
        if (d.directions.size() != count) countError("directions", d.directions.size());
        if (!(d.domeDiameter > 0))
            throw Error("a spherical dome needs its diameter (zero or missing)", source, "domeDiameter");
        const double r = d.domeDiameter / 2;
        for (const Vec3& l : d.directions)
            lamps.positions.push_back({float(l.x * r), float(l.y * r), float(l.z * r + d.verticalOffset)});
    } else {
        if (d.positions3d.size() != count) countError("positions3d", d.positions3d.size());
        lamps.positions = d.positions3d;
    }
    for (std::size_t i = 0; i < count; ++i)
        if (!(lamps.positions[i].z > 0)) {
            char buf[160];
            std::snprintf(buf, sizeof buf, "light %zu at (%.6g, %.6g, %.6g) mm is at or below the object plane", i,
                          double(lamps.positions[i].x), double(lamps.positions[i].y), double(lamps.positions[i].z));
            throw Error(buf, source, d.lightConfiguration == DomeLights::Spherical ? "directions" : "positions3d");
        }
    return lamps;
}

Dome sphericalDome(std::span<const Vec3> directions, double radius, double verticalOffset) {
    Dome d;
    d.imageWidth = 1;
    d.domeDiameter = 2 * radius;
    d.verticalOffset = verticalOffset;
    d.lightConfiguration = DomeLights::Spherical;
    for (const Vec3& l : directions) d.directions.push_back(normalized(l));
    return d;
}

}  // namespace ptm
