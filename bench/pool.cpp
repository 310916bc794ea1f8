// SPDX-License-Identifier: Apache-2.0
// The thread pool's cost per parallel region: 20000 regions of 8 short chunks (~2000 dependent
// adds each) at 1 and 2 threads, wall and process CPU time per region. The CPU time above the
// 1-thread figure is what the pool spends waking, waiting or (before it blocked) spinning.
//   bench_pool
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "parallel/parallel.hpp"

int main() {
    for (const int threads : {1, 2}) {
        ptm::Exec exec;
        exec.threads = threads;
        std::atomic<long> sink{0};
        constexpr int kRegions = 20000;
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        for (int r = 0; r < kRegions; ++r)
            ptm::detail::parallelFor(8, 1, exec, [&](std::int64_t b, std::int64_t) {
                volatile double x = 0;
                for (int i = 0; i < 2000; ++i) x = x + i;
                sink += b;
            });
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
        std::printf("threads %d: %.1f us wall, %.1f us CPU per region\n", threads, wall / kRegions * 1e6,
                    cpu / kRegions * 1e6);
    }
    return 0;
}
