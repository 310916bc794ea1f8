// SPDX-License-Identifier: Apache-2.0
// ptmkit: the command-line tool. Dispatches to the commands registered by cmd_*.cpp.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "cli.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/simd.hpp"
#include "ptm/version.hpp"

namespace {

// SIGINT/SIGTERM/SIGHUP: remove the temporary file of a write in progress (the earlier file at
// the output path stays as it was) and exit 128 + signal, as a shell reports a killed program.
extern "C" void onTerminatingSignal(int signal) {
    ptm::removePendingTemporaryFiles();
    ::_exit(128 + signal);
}

void installSignalHandlers() {
    for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction previous {};
        if (::sigaction(signal, nullptr, &previous) == 0 && previous.sa_handler == SIG_IGN)
            continue;  // e.g. SIGHUP under nohup: keep ignoring it
        struct sigaction action {};
        action.sa_handler = onTerminatingSignal;
        sigemptyset(&action.sa_mask);
        ::sigaction(signal, &action, nullptr);
    }
}

const ptmkit::Command* findCommand(const std::string& name) {
    for (const auto& c : ptmkit::commands())
        if (c.name == name) return &c;
    return nullptr;
}

void printOverview() {
    std::printf("ptmkit %s: reflectance-function textures (PTM): fit, read/write, relight, synthesize\n\n",
                PTMKIT_VERSION_STRING);
    std::printf("usage: ptmkit COMMAND [options]   (ptmkit help COMMAND for details)\n\ncommands:\n");
    std::vector<const ptmkit::Command*> sorted;
    for (const auto& c : ptmkit::commands()) sorted.push_back(&c);
    std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->name < b->name; });
    for (auto* c : sorted) std::printf("  %-10s %s\n", c->name.c_str(), c->summary.c_str());
    std::printf("\nexit codes: 0 ok, 1 runtime error, 2 usage error, 128+N stopped by signal N\n");
}

void printHelp(const ptmkit::Command& c) {
    std::printf("ptmkit %s: %s\n\nusage: %s\n\noptions:\n", c.name.c_str(), c.summary.c_str(), c.usage.c_str());
    for (const auto& o : c.options) {
        std::string flag = "--" + o.name + (o.takesValue ? " " + o.valueName : "");
        if (o.shortName) flag = std::string("-") + o.shortName + ", " + flag;
        std::printf("  %-28s %s\n", flag.c_str(), o.help.c_str());
    }
}

}  // namespace

int main(int argc, char** argv) {
    installSignalHandlers();
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
        printOverview();
        return 2;
    }
    const std::string name = args[0];
    if (name == "--version" || name == "version") {
        std::printf("ptmkit %s\nsimd: %s\n", PTMKIT_VERSION_STRING, ptm::simdSummary().c_str());
        return 0;
    }
    if (name == "help" || name == "--help" || name == "-h") {
        if (args.size() < 2) {
            printOverview();
            return 0;
        }
        if (auto* c = findCommand(args[1])) {
            printHelp(*c);
            return 0;
        }
        std::fprintf(stderr, "ptmkit: unknown command '%s' (see: ptmkit help)\n", args[1].c_str());
        return 2;
    }
    const ptmkit::Command* command = findCommand(name);
    if (!command) {
        std::fprintf(stderr, "ptmkit: unknown command '%s' (see: ptmkit help)\n", name.c_str());
        return 2;
    }
    args.erase(args.begin());
    try {
        ptmkit::Args parsed(args, command->options, command->name);
        if (parsed.has("help")) {
            printHelp(*command);
            return 0;
        }
        return command->run(parsed);
    } catch (const ptmkit::UsageError& e) {
        std::fprintf(stderr, "ptmkit %s: %s\n", name.c_str(), e.what());
        return 2;
    } catch (const ptm::Cancelled&) {
        std::fprintf(stderr, "ptmkit %s: cancelled\n", name.c_str());
        return 1;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "ptmkit %s: error: out of memory\n", name.c_str());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "ptmkit %s: error: %s\n", name.c_str(), e.what());
        return 1;
    }
}
