// SPDX-License-Identifier: Apache-2.0
#pragma once
// What the plain benchmark programs print beside their figures on a shared machine: the process's
// CPU seconds, the load average and the CPU model.

#include <fstream>
#include <string>

#include <sys/resource.h>

namespace ptm::bench {

/// CPU seconds of the process, all threads, user + system: what the machine's other load does not
/// inflate as much as wall time (page faults of fresh buffers land in system time).
inline double cpuSeconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// The 1-minute load average (-1 when unknown).
inline double loadAverage() {
    std::ifstream in("/proc/loadavg");
    double l = -1;
    in >> l;
    return l;
}

/// The CPU's model name from /proc/cpuinfo.
inline std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
    return "unknown";
}

}  // namespace ptm::bench
