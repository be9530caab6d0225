// SPDX-License-Identifier: BSD-3-Clause
// Up settings: auto or x,y,z; up from a VIEWPOINT orientation.
#include <roomscan/up_direction.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace roomscan {

Eigen::Vector3f
parseXyz(const std::string& text, const std::string& usage)
{
  std::stringstream ss(text);
  float v[3];
  char comma = ',';
  for (int k = 0; k < 3; ++k)
    if (!(ss >> v[k]) || (k < 2 && (!(ss >> comma) || comma != ',')))
      throw std::invalid_argument(usage + ", got '" + text + "'");
  if (ss >> comma)
    throw std::invalid_argument(usage + ", got '" + text + "'");
  const Eigen::Vector3f p(v[0], v[1], v[2]);
  if (!p.allFinite())
    throw std::invalid_argument(usage + " (finite numbers), got '" + text + "'");
  return p;
}

Eigen::Vector3f
parseUpVector(const std::string& text, const std::string& usage)
{
  const Eigen::Vector3f up = parseXyz(text, usage);
  if (up.norm() < 1e-6f)
    throw std::invalid_argument("--up must be a non-zero vector, got '" + text + "'");
  return up.normalized();
}

UpOption
parseUpOption(const std::string& text)
{
  UpOption o;
  if (text.empty() || text == "auto")
    return o;
  o.automatic = false;
  o.up = parseUpVector(text, "--up must be auto or x,y,z");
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

} // namespace roomscan
