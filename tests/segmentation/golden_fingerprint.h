// SPDX-License-Identifier: BSD-3-Clause
// The fingerprint the golden tests compare: FNV-1a over integers and the bit patterns of floats.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <cstring>

namespace roomscan::testing {

/** \brief A stable 64-bit fingerprint (std::hash is not specified to be stable across builds). */
class Fingerprint
{
public:
  void bytes(const void* data, std::size_t n)
  {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= b[i];
      h_ *= 0x100000001B3ULL;
    }
  }
  void integer(std::int64_t v) { bytes(&v, sizeof v); }
  void real(float v) // the bit pattern: -0 and +0 differ, as do two NaNs with other payloads
  {
    std::uint32_t u = 0;
    std::memcpy(&u, &v, sizeof u);
    bytes(&u, sizeof u);
  }
  template<typename Derived>
  void vector(const Eigen::MatrixBase<Derived>& m)
  {
    for (Eigen::Index i = 0; i < m.size(); ++i)
      real(m(i));
  }
  std::uint64_t value() const { return h_; }

private:
  std::uint64_t h_ = 0xCBF29CE484222325ULL;
};

} // namespace roomscan::testing
