// SPDX-License-Identifier: Apache-2.0
#pragma once
// A function run in a forked child, so a test can measure what one call costs alone (its peak
// resident memory, whatever earlier tests left in this process) and survive a crash in it. The
// memory tests of every reader use it: a tiny file declaring a huge image must be refused cheaply.

#include <cstddef>
#include <functional>
#include <string>

namespace ptm::test {

/// What the child did: the ptm::Error message it caught (or why it has none) and its peak RSS.
struct ChildRun {
    std::string message;
    bool threw = false;    ///< ended with a ptm::Error
    bool crashed = false;  ///< ended by a signal
    long peakKb = 0;       ///< peak resident memory (wait4's ru_maxrss)
};

/// Whether runInChild can cap the address space (not under AddressSanitizer, whose shadow memory
/// needs terabytes of it).
bool addressLimitAvailable();

/// Runs `f` in a forked child. With `addressHeadroom` > 0 (and addressLimitAvailable()) the child's
/// address space is capped at its size at the fork plus the headroom, so even an allocation that is
/// never touched fails, as a std::bad_alloc the child reports as "not a ptm::Error".
ChildRun runInChild(const std::function<void()>& f, std::size_t addressHeadroom = 0);

/// The peak resident memory of a child that does nothing: the baseline of runInChild's peaks.
long idleChildPeakKb();

}  // namespace ptm::test
