// SPDX-License-Identifier: Apache-2.0
#include "cli.hpp"

#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace ptmkit {
namespace {

std::vector<Command>& registry() {
    static std::vector<Command> list;
    return list;
}

double nowSeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const OptionSpec* findSpec(const std::vector<OptionSpec>& specs, const std::string& name) {
    for (const auto& s : specs)
        if (s.name == name) return &s;
    return nullptr;
}

const OptionSpec* findShort(const std::vector<OptionSpec>& specs, char c) {
    for (const auto& s : specs)
        if (s.shortName == c) return &s;
    return nullptr;
}

double parseNumber(const std::string& text, const std::string& what) {
    if (text.empty()) throw UsageError(what + ": empty number");
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(v))
        throw UsageError(what + ": '" + text + "' is not a number");
    return v;
}

}  // namespace

std::vector<double> parseNumberList(const std::string& text, const std::string& what) {
    std::vector<double> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        out.push_back(parseNumber(text.substr(start, comma - start), what));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

Args::Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs, const std::string& command)
    : command_(command) {
    bool onlyPositionals = false;
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& a = argv[i];
        if (onlyPositionals || a.size() < 2 || a[0] != '-' ||
            (a[1] != '-' && !std::isalpha(static_cast<unsigned char>(a[1])))) {
            positionals_.push_back(a);  // includes "-", negative numbers
            continue;
        }
        if (a == "--") {
            onlyPositionals = true;
            continue;
        }
        std::string name, value;
        bool hasInlineValue = false;
        const OptionSpec* spec = nullptr;
        if (a[1] == '-') {
            name = a.substr(2);
            if (auto eq = name.find('='); eq != std::string::npos) {
                value = name.substr(eq + 1);
                name = name.substr(0, eq);
                hasInlineValue = true;
            }
            spec = findSpec(specs, name);
        } else {
            if (a.size() != 2) throw UsageError("unknown option '" + a + "' (see: ptmkit help " + command + ")");
            spec = findShort(specs, a[1]);
            if (spec) name = spec->name;
        }
        if (!spec) throw UsageError("unknown option '" + a + "' (see: ptmkit help " + command + ")");
        if (spec->takesValue && !hasInlineValue) {
            if (i + 1 >= argv.size()) throw UsageError("option --" + name + " needs a value");
            value = argv[++i];
        } else if (!spec->takesValue && hasInlineValue) {
            throw UsageError("option --" + name + " takes no value");
        }
        values_.emplace_back(name, value);
    }
}

bool Args::has(const std::string& name) const {
    for (const auto& [n, v] : values_)
        if (n == name) return true;
    return false;
}

std::optional<std::string> Args::get(const std::string& name) const {
    std::optional<std::string> out;
    for (const auto& [n, v] : values_)
        if (n == name) out = v;
    return out;
}

std::vector<std::string> Args::getAll(const std::string& name) const {
    std::vector<std::string> out;
    for (const auto& [n, v] : values_)
        if (n == name) out.push_back(v);
    return out;
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
    auto v = get(name);
    return v ? *v : fallback;
}

std::string Args::require(const std::string& name) const {
    auto v = get(name);
    if (!v) throw UsageError("missing required option --" + name + " (see: ptmkit help " + command_ + ")");
    return *v;
}

int Args::getInt(const std::string& name, int fallback) const {
    auto v = get(name);
    if (!v) return fallback;
    const double d = parseNumber(*v, "--" + name);
    if (d != std::floor(d) || std::fabs(d) > 1e9) throw UsageError("--" + name + ": '" + *v + "' is not an integer");
    return int(d);
}

double Args::getDouble(const std::string& name, double fallback) const {
    auto v = get(name);
    return v ? parseNumber(*v, "--" + name) : fallback;
}

std::optional<ptm::Vec3> Args::getLight(const std::string& name) const {
    auto v = get(name);
    if (!v) return std::nullopt;
    const auto n = parseNumberList(*v, "--" + name);
    if (n.size() != 2 && n.size() != 3) throw UsageError("--" + name + ": expected x,y or x,y,z, got '" + *v + "'");
    double x = n[0], y = n[1], z;
    if (n.size() == 3) {
        z = n[2];
    } else {
        const double r2 = x * x + y * y;
        if (!(r2 < 1.0))
            throw UsageError("--" + name + ": x,y = '" + *v + "' lies on or outside the unit circle (give x,y,z)");
        z = std::sqrt(1.0 - r2);
    }
    // Scaled by the largest component first, so 1e300 does not overflow the length to inf.
    const double scale = std::max({std::fabs(x), std::fabs(y), std::fabs(z)});
    if (scale == 0.0) throw UsageError("--" + name + ": the light direction must not be zero");
    x /= scale, y /= scale, z /= scale;
    const double len = std::sqrt(x * x + y * y + z * z);
    // The same rule as a fit's .lp lights: a PTM describes lights above the surface only.
    const ptm::Vec3 light{float(x / len), float(y / len), float(z / len)};
    if (!(light.z > 0.0f)) throw UsageError("--" + name + ": '" + *v + "' is not above the surface (z must be > 0)");
    return light;
}

std::optional<std::pair<int, int>> Args::getSize(const std::string& name) const {
    auto v = get(name);
    if (!v) return std::nullopt;
    const auto x = v->find_first_of("xX");
    if (x == std::string::npos) throw UsageError("--" + name + ": expected WxH, got '" + *v + "'");
    const double w = parseNumber(v->substr(0, x), "--" + name), h = parseNumber(v->substr(x + 1), "--" + name);
    if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h) || w > 65536 || h > 65536)
        throw UsageError("--" + name + ": '" + *v + "' is not a size WxH with 1..65536 pixels a side");
    return std::make_pair(int(w), int(h));
}

void Args::expectPositionals(std::size_t n, const std::string& what) const {
    if (positionals_.size() != n)
        throw UsageError("expected " + what + " (got " + std::to_string(positionals_.size()) +
                         " arguments; see: ptmkit help " + command_ + ")");
}

std::string fileExtension(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot + 1);
    for (auto& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void registerCommand(Command command) {
    command.options.push_back({"threads", true, "worker threads (default: all cores)", "N"});
    command.options.push_back({"quiet", false, "no progress output"});
    command.options.push_back({"help", false, "show this help", "", 'h'});
    registry().push_back(std::move(command));
}

const std::vector<Command>& commands() { return registry(); }

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), start_(nowSeconds()) {}

Progress::~Progress() { done(); }

bool Progress::update(double fraction) {
    if (quiet_ || finished_) return true;
    // Steps that finish within a second stay silent: only long ones earn a bar.
    if (!shown_ && nowSeconds() - start_ < 1.0) return true;
    shown_ = true;
    const int percent = int(std::clamp(fraction, 0.0, 1.0) * 100.0);
    if (percent == lastPercent_) return true;
    if (tty_) {
        const int filled = percent * 30 / 100;
        std::fprintf(stderr, "\r%-24s [%.*s%*s] %3d%%", label_.c_str(), filled, "##############################",
                     30 - filled, "", percent);
        std::fflush(stderr);
    } else if (percent / 25 != lastPercent_ / 25 || lastPercent_ < 0) {
        std::fprintf(stderr, "%s: %d%%\n", label_.c_str(), percent);  // plain lines for logs
    }
    lastPercent_ = percent;
    return true;
}

ptm::ProgressFn Progress::callback() {
    return [this](double f) { return update(f); };
}

void Progress::done() {
    if (quiet_ || finished_) return;
    finished_ = true;
    if (!shown_) return;
    const double secs = nowSeconds() - start_;
    if (tty_)
        std::fprintf(stderr, "\r%-24s [##############################] 100%% %.2fs\n", label_.c_str(), secs);
    else
        std::fprintf(stderr, "%s: done in %.2fs\n", label_.c_str(), secs);
}

ptm::Exec makeExec(const Args& args, Progress* progress) {
    ptm::Exec exec;
    exec.threads = args.threads();
    if (exec.threads < 0) throw UsageError("--threads must be >= 0");
    if (progress) exec.progress = progress->callback();
    return exec;
}

}  // namespace ptmkit
