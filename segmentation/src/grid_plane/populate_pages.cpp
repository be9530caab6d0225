// SPDX-License-Identifier: BSD-3-Clause
// detail::populatePages: fresh buffers mapped in one call instead of a page fault per 4 KiB.
#include <roomscan/segmentation/grid_plane_core.h>

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace roomscan {
namespace detail {

void
populatePages(void* data, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + page - 1) & ~(page - 1), end = (first + bytes) & ~(page - 1);
  if (end > begin) // (a hint: before Linux 5.14, or for memory that cannot be populated, it fails and nothing changes)
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

} // namespace detail
} // namespace roomscan
