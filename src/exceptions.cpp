// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/exceptions.h>

namespace roomscan {

std::string
describe(const std::exception& e)
{
  std::string m = e.what();
  if (m.rfind(": ", 0) == 0)
    m.erase(0, 2);
  return m;
}

} // namespace roomscan
