// SPDX-License-Identifier: Apache-2.0
#pragma once
// The one run-time SIMD dispatch of ptmkit (see docs/relighting.md, "SIMD dispatch").
//
// A kernel source is named *_kernels.cpp; CMake compiles it once per level with that level's
// flags (cmake/PtmkitSimd.cmake) and PTMKIT_SIMD_NS defined to the level's name, so everything
// it defines lives in namespace ptm::detail::<level> and it exports one table of function
// pointers per level. Callers pick the table with simd::select(). Only the kernel sources are
// compiled above the baseline; inline helpers of headers they share with baseline sources sit in
// the inline namespace PTMKIT_PER_LEVEL (per_level_<level>, per_level_baseline elsewhere), so each
// level gets its own copy (no ODR mixing).

#include <array>

#define PTMKIT_SIMD_CAT2(a, b) a##b
#define PTMKIT_SIMD_CAT(a, b) PTMKIT_SIMD_CAT2(a, b)
#if defined(PTMKIT_SIMD_NS)
#define PTMKIT_PER_LEVEL PTMKIT_SIMD_CAT(per_level_, PTMKIT_SIMD_NS)
#else
#define PTMKIT_PER_LEVEL per_level_baseline
#endif

namespace ptm::simd {

enum class Level { Scalar, Sse4, Avx2, Avx512 };
inline constexpr int kLevels = 4;

const char* name(Level level);
/// Whether this build carries kernels for `level` and this CPU (and its OS) runs them.
bool supported(Level level);
/// The best supported level.
Level best();
/// The level kernels run at: best(), capped by PTMKIT_SIMD (read once), unless a test forced it.
Level active();

/// Tests: run the kernels at `level` (must be supported) until the guard is destroyed.
class ForceLevel {
public:
    explicit ForceLevel(Level level);
    ~ForceLevel();
    ForceLevel(const ForceLevel&) = delete;
    ForceLevel& operator=(const ForceLevel&) = delete;

private:
    int previous_;
};

/// tables[level] for the active level; entries of levels not built are null and never chosen.
template <class Table>
const Table& select(const std::array<const Table*, kLevels>& tables) {
    for (int l = int(active()); l > 0; --l)
        if (tables[std::size_t(l)]) return *tables[std::size_t(l)];
    return *tables[0];
}

}  // namespace ptm::simd

// Declares `extern const Type name;` in each level namespace this build compiles, and
// `std::array<const Type*, 4> name##Levels()` listing them for simd::select.
#if defined(PTMKIT_SIMD_X86)
#define PTMKIT_SIMD_TABLES(Type, name)                                    \
    namespace scalar {                                                    \
    extern const Type name;                                               \
    }                                                                     \
    namespace sse4 {                                                      \
    extern const Type name;                                               \
    }                                                                     \
    namespace avx2 {                                                      \
    extern const Type name;                                               \
    }                                                                     \
    namespace avx512 {                                                    \
    extern const Type name;                                               \
    }                                                                     \
    inline std::array<const Type*, ::ptm::simd::kLevels> name##Levels() { \
        return {&scalar::name, &sse4::name, &avx2::name, &avx512::name};  \
    }
#else
#define PTMKIT_SIMD_TABLES(Type, name)                                    \
    namespace scalar {                                                    \
    extern const Type name;                                               \
    }                                                                     \
    inline std::array<const Type*, ::ptm::simd::kLevels> name##Levels() { \
        return {&scalar::name, nullptr, nullptr, nullptr};                \
    }
#endif
