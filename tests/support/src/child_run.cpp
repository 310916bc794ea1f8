// SPDX-License-Identifier: Apache-2.0
#include "ptm_test/child_run.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <exception>
#include <fstream>

#include "ptm/error.hpp"

namespace ptm::test {

bool addressLimitAvailable() {
#if defined(__SANITIZE_ADDRESS__)
    return false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    return false;
#else
    return true;
#endif
#else
    return true;
#endif
}

ChildRun runInChild(const std::function<void()>& f, std::size_t addressHeadroom) {
    int fds[2];
    if (pipe(fds) != 0) return {"pipe failed", false, true, 0};
    const pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        if (addressHeadroom && addressLimitAvailable()) {
            long pages = 0;
            std::ifstream("/proc/self/statm") >> pages;
            const rlim_t limit = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + rlim_t(addressHeadroom);
            const rlimit lim{limit, limit};
            setrlimit(RLIMIT_AS, &lim);
        }
        int code = 2;
        std::string msg = "no error";
        try {
            f();
        } catch (const ptm::Error& e) {
            msg = e.what(), code = 0;
        } catch (const std::exception& e) {
            msg = std::string("not a ptm::Error: ") + e.what(), code = 3;
        }
        if (write(fds[1], msg.data(), msg.size()) < 0) code = 4;
        _exit(code);
    }
    close(fds[1]);
    ChildRun run;
    char buf[512];
    for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) run.message.append(buf, std::size_t(n));
    close(fds[0]);
    int status = 0;
    rusage usage{};
    wait4(pid, &status, 0, &usage);
    run.crashed = !WIFEXITED(status);
    run.threw = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    run.peakKb = usage.ru_maxrss;
    return run;
}

long idleChildPeakKb() {
    return runInChild([] { throw ptm::Error("idle"); }).peakKb;
}

}  // namespace ptm::test
