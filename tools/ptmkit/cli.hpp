// SPDX-License-Identifier: Apache-2.0
#pragma once
// The ptmkit command-line framework: a command registry, an argument parser and a progress bar.
// Each command lives in its own cmd_<name>.cpp and registers itself with PTMKIT_COMMAND.

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/model.hpp"

namespace ptmkit {

/// Wrong usage (unknown option, missing value, bad number): exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One option a command accepts. Options that take a value consume the next argument whatever it
/// looks like (so `--light -0.5,-0.5,0.7` works), or take it after '=' (`--light=...`).
struct OptionSpec {
    std::string name;  ///< without the leading dashes, e.g. "light"
    bool takesValue = true;
    std::string help;  ///< one line, shown by `ptmkit help CMD`
    std::string valueName = "VALUE";
    char shortName = 0;  ///< e.g. 'o' for -o
    bool repeatable = false;
};

/// Parsed arguments of one command.
class Args {
public:
    Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs, const std::string& command);

    bool has(const std::string& name) const;
    /// The (last) value of an option, or nothing.
    std::optional<std::string> get(const std::string& name) const;
    std::vector<std::string> getAll(const std::string& name) const;
    /// Every option given, in the order given (name, value): for options that apply to the one
    /// before them (`--sphere A --mask MA --sphere B`).
    const std::vector<std::pair<std::string, std::string>>& inOrder() const { return values_; }
    std::string get(const std::string& name, const std::string& fallback) const;
    /// Required option: UsageError naming it when absent.
    std::string require(const std::string& name) const;
    int getInt(const std::string& name, int fallback) const;
    double getDouble(const std::string& name, double fallback) const;
    /// "x,y" (z = sqrt(1-x²-y²), x²+y² < 1) or "x,y,z", normalised. UsageError when malformed or
    /// not above the surface (z > 0: the rule a fit's .lp lights follow too).
    std::optional<ptm::Vec3> getLight(const std::string& name) const;
    /// "WxH".
    std::optional<std::pair<int, int>> getSize(const std::string& name) const;

    const std::vector<std::string>& positionals() const { return positionals_; }
    /// Exactly `n` positionals (UsageError otherwise) — `what` names them in the message.
    void expectPositionals(std::size_t n, const std::string& what) const;

    /// --threads N (default 0 = all cores), --quiet.
    int threads() const { return getInt("threads", 0); }
    bool quiet() const { return has("quiet"); }
    const std::string& command() const { return command_; }

private:
    std::string command_;
    std::vector<std::pair<std::string, std::string>> values_;
    std::vector<std::string> positionals_;
};

/// Parses a comma-separated list of numbers ("0.5,-0.3,0.8"; decimal commas are not allowed here).
std::vector<double> parseNumberList(const std::string& text, const std::string& what);

/// The extension of a file name, lower case, without the dot ("" when there is none).
std::string fileExtension(const std::string& path);

/// A command: name, one-line summary, usage text, its options and the function that runs it.
/// The options --threads, --quiet and --help are added to every command.
struct Command {
    std::string name;
    std::string summary;
    std::string usage;  ///< e.g. "ptmkit relight FILE --light x,y[,z] -o OUT" + extra paragraphs
    std::vector<OptionSpec> options;
    std::function<int(const Args&)> run;  ///< returns the exit code (0 ok)
};

/// Registry used by main().
void registerCommand(Command command);
const std::vector<Command>& commands();

/// Progress reporting for long steps: a bar on a terminal, plain lines otherwise, nothing with
/// --quiet. Nothing is shown during the first second, so quick steps stay silent.
class Progress {
public:
    Progress(std::string label, bool quiet);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    /// Update to fraction in [0,1]; always returns true (never cancels).
    bool update(double fraction);
    /// A ptm::ProgressFn feeding this bar.
    ptm::ProgressFn callback();
    /// Finish the line (called by the destructor too).
    void done();

private:
    std::string label_;
    bool quiet_, tty_, finished_ = false, shown_ = false;
    int lastPercent_ = -1;
    double start_;
};

/// An Exec for the core from --threads and a progress bar (may be null).
ptm::Exec makeExec(const Args& args, Progress* progress = nullptr);

}  // namespace ptmkit

/// Registers a command at static-initialisation time: PTMKIT_COMMAND(makeFitCommand) where
/// makeFitCommand() returns a ptmkit::Command.
#define PTMKIT_COMMAND(factory)                                                            \
    namespace {                                                                            \
    const bool ptmkit_registered_##factory = (::ptmkit::registerCommand(factory()), true); \
    }
