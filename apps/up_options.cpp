// SPDX-License-Identifier: BSD-3-Clause
// --up: auto or x,y,z.
#include "up_options.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace roomscan::apps {

UpOption
parseUpOption(const std::string& text)
{
  UpOption o;
  if (text.empty() || text == "auto")
    return o;
  std::stringstream ss(text);
  float v[3];
  char comma = ',';
  for (int k = 0; k < 3; ++k)
    if (!(ss >> v[k]) || (k < 2 && (!(ss >> comma) || comma != ',')))
      throw std::invalid_argument("--up must be auto or x,y,z, got '" + text + "'");
  if (ss >> comma)
    throw std::invalid_argument("--up must be auto or x,y,z, got '" + text + "'");
  const Eigen::Vector3f up(v[0], v[1], v[2]);
  if (!up.allFinite() || up.norm() < 1e-6f)
    throw std::invalid_argument("--up must be a non-zero vector, got '" + text + "'");
  o.automatic = false;
  o.up = up.normalized();
  return o;
}

std::optional<Eigen::Vector3f>
upFromViewpoint(const Eigen::Quaternionf& orientation)
{
  const Eigen::Vector4f q = orientation.coeffs();
  if (!q.allFinite() || std::abs(q.norm() - 1.0f) > 1e-3f)
    return std::nullopt;
  if (orientation.angularDistance(Eigen::Quaternionf::Identity()) < 1e-6f)
    return std::nullopt; // PCD's default: says nothing
  return orientation.normalized() * Eigen::Vector3f::UnitZ();
}

} // namespace roomscan::apps
