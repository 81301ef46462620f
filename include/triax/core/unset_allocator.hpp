// std::allocator, except that a vector growing by resize() leaves its new elements unset
// instead of zeroing them. For buffers sized for the most they may hold, whose elements are
// each written before anything reads them: only the pages written to are ever touched (on a
// virtual machine each fresh page costs microseconds), and no pass zeroes them first.
#pragma once

#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace triax {

template <class T>
struct UnsetAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UnsetAllocator<U>;
  };
  UnsetAllocator() = default;
  template <class U>
  UnsetAllocator(const UnsetAllocator<U>&) noexcept {}

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;  // default-initialized: unset for double and char
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// A buffer whose resize() leaves the new elements unset.
template <class T>
using UnsetVector = std::vector<T, UnsetAllocator<T>>;

}  // namespace triax
