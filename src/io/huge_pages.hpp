// Large buffers are touched once, page by page; on a virtual machine each 4 KiB page
// fault is costly. Asking for transparent huge pages (where the kernel offers them on
// request) cuts the faults 512-fold. Advice only: nothing changes where it is refused.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>

namespace triax::io::detail {

inline void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = 2u << 20;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace triax::io::detail
