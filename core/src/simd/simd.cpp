// SPDX-License-Identifier: Apache-2.0
// CPU detection, the PTMKIT_SIMD cap and the active level (see simd.hpp).
#include "simd/simd.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "ptm/simd.hpp"

#if defined(PTMKIT_SIMD_X86)
#include <cpuid.h>
#endif

namespace ptm::simd {
namespace {

constexpr const char* kNames[kLevels] = {"scalar", "sse4", "avx2", "avx512"};

#if defined(PTMKIT_SIMD_X86)
// Every feature the level's compiler flags (cmake/PtmkitSimd.cmake) let the compiler use, plus
// the OS saving the registers (XCR0): sse4 = x86-64-v2, avx2 = x86-64-v3, avx512 = x86-64-v4 +
// AVX512_VBMI (the relight byte interleave).
Level detect() {
    unsigned a, b, c, d;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return Level::Scalar;
    const unsigned ecx1 = c;
    auto bit = [](unsigned reg, int i) { return (reg >> i) & 1u; };
    const bool v2 = bit(ecx1, 0) && bit(ecx1, 9) && bit(ecx1, 13) && bit(ecx1, 19) && bit(ecx1, 20) && bit(ecx1, 23);
    unsigned lahf = 0, lzcnt = 0;
    if (__get_cpuid(0x80000001, &a, &b, &c, &d)) {
        lahf = bit(c, 0);
        lzcnt = bit(c, 5);
    }
    if (!v2 || !lahf) return Level::Scalar;
    // AVX state needs OSXSAVE and XCR0 bits 1-2 (SSE, YMM); AVX-512 also bits 5-7.
    if (!bit(ecx1, 27)) return Level::Sse4;
    unsigned xlo, xhi;
    __asm__("xgetbv" : "=a"(xlo), "=d"(xhi) : "c"(0));
    const bool ymmState = (xlo & 0x6u) == 0x6u, zmmState = (xlo & 0xE6u) == 0xE6u;
    if (__get_cpuid_max(0, nullptr) < 7) return Level::Sse4;
    __cpuid_count(7, 0, a, b, c, d);
    const unsigned ebx7 = b, ecx7 = c;
    const bool v3 = ymmState && bit(ecx1, 28) /*avx*/ && bit(ecx1, 12) /*fma*/ && bit(ecx1, 29) /*f16c*/ &&
                    bit(ecx1, 22) /*movbe*/ && bit(ecx1, 26) /*xsave*/ && bit(ebx7, 5) /*avx2*/ &&
                    bit(ebx7, 3) /*bmi1*/ && bit(ebx7, 8) /*bmi2*/ && lzcnt;
    if (!v3) return Level::Sse4;
    const bool v4 = zmmState && bit(ebx7, 16) /*f*/ && bit(ebx7, 17) /*dq*/ && bit(ebx7, 28) /*cd*/ &&
                    bit(ebx7, 30) /*bw*/ && bit(ebx7, 31) /*vl*/ && bit(ecx7, 1) /*vbmi*/;
    return v4 ? Level::Avx512 : Level::Avx2;
}
#else
Level detect() { return Level::Scalar; }
#endif

Level bestLevel() {
    static const Level level = detect();
    return level;
}

// PTMKIT_SIMD caps the level; an unknown value is reported once on stderr and ignored.
Level capped() {
    static const Level level = [] {
        const Level top = bestLevel();
        const char* env = std::getenv("PTMKIT_SIMD");
        if (!env || !*env) return top;
        for (int l = 0; l < kLevels; ++l)
            if (std::strcmp(env, kNames[l]) == 0) return Level(l) < top ? Level(l) : top;
        std::fprintf(stderr, "ptmkit: warning: PTMKIT_SIMD=%s is not one of scalar, sse4, avx2, avx512: ignored\n",
                     env);
        return top;
    }();
    return level;
}

std::atomic<int> forced{-1};

}  // namespace

const char* name(Level level) { return kNames[int(level)]; }
bool supported(Level level) { return level <= bestLevel(); }
Level best() { return bestLevel(); }

Level active() {
    const int f = forced.load(std::memory_order_relaxed);
    return f >= 0 ? Level(f) : capped();
}

ForceLevel::ForceLevel(Level level) : previous_(forced.exchange(int(supported(level) ? level : best()))) {}
ForceLevel::~ForceLevel() { forced.store(previous_); }

}  // namespace ptm::simd

namespace ptm {

const char* simdLevel() { return simd::name(simd::active()); }

std::string simdSummary() {
    std::string s = std::string(simdLevel()) + " (available:";
    for (int l = 1; l <= int(simd::best()); ++l) s += std::string(" ") + simd::name(simd::Level(l));
    if (simd::best() == simd::Level::Scalar) s += " scalar";
    return s + ")";
}

}  // namespace ptm
