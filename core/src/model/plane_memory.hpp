// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file plane_memory.hpp
/// Internal: the memory of coefficient planes (Ptm's PlaneStorage and the synthesis buffers).

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace ptm {

namespace detail {
/// Zeroed memory for coefficient planes. Blocks of a few MB and more are mapped on 2 MB
/// boundaries and marked for transparent huge pages: a 2048² LRGB PTM is 151 MB, and faulting it
/// in 4 KB pages cost more than fitting it (measured: docs/fitting.md). Throws std::bad_alloc.
void* allocatePlanes(std::size_t bytes);
void freePlanes(void* p, std::size_t bytes) noexcept;
}  // namespace detail

/// A std::vector allocator over detail::allocatePlanes. Its memory comes zeroed, so
/// value-initialised elements are not written again: the pages of a large buffer are first
/// touched by whoever fills them, not all at once by resize(). The one difference from
/// std::allocator: resize() within the capacity leaves the new elements as the capacity held
/// them, which is zero unless they were erased before.
template <typename T>
struct PlaneAllocator {
    using value_type = T;
    PlaneAllocator() noexcept = default;
    template <typename U>
    PlaneAllocator(const PlaneAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(detail::allocatePlanes(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { detail::freePlanes(p, n * sizeof(T)); }
    /// Value-initialisation of a trivial type on zeroed memory: nothing to write.
    template <typename U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        if constexpr (std::is_trivially_default_constructible_v<U>)
            ::new (static_cast<void*>(p)) U;
        else
            ::new (static_cast<void*>(p)) U();
    }
    template <typename U, typename... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <typename U>
    bool operator==(const PlaneAllocator<U>&) const noexcept {
        return true;
    }
};

}  // namespace ptm
