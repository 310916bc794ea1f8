// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by benchmarks that print same-run ratios: a console reporter that also keeps each
// run's real and CPU time per iteration by run name (the median when repetitions are
// aggregated), and a main() body that reports through it with the SIMD level in the context.

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

#include "ptm/simd.hpp"

namespace ptm::bench {

class TimesReporter : public benchmark::ConsoleReporter {
public:
    struct Times {
        double real, cpu;
    };
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs)
            if (!r.error_occurred && r.iterations > 0 &&
                (r.run_type == Run::RT_Iteration || r.aggregate_name == "median"))
                times_[r.run_name.str()] = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
        ConsoleReporter::ReportRuns(runs);
    }

protected:
    std::map<std::string, Times> times_;
};

/// Runs the benchmarks given on the command line through `reporter`; `before` runs after the
/// arguments are checked (e.g. to say that data is missing). The exit code of main().
template <class Before>
int runBenchmarks(int argc, char** argv, TimesReporter& reporter, Before before) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("simd", ptm::simdSummary());  // the level the kernels run at
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    before();
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}

}  // namespace ptm::bench
