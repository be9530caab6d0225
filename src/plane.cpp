// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/plane.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace roomscan {

namespace {
const char* const kClassNames[] = {"", "floor", "ceiling", "wall", "door", "table", "cupboard", "window", "other"};
} // namespace

std::string
toString(PlaneClass c)
{
  return kClassNames[static_cast<int>(c)];
}

PlaneClass
planeClassFromString(const std::string& name)
{
  if (name == "unknown")
    return PlaneClass::unknown;
  for (int i = 0; i < static_cast<int>(std::size(kClassNames)); ++i)
    if (name == kClassNames[i])
      return static_cast<PlaneClass>(i);
  throw std::invalid_argument(
    "roomscan::planeClassFromString: unknown class '" + name +
    "' (valid: floor, ceiling, wall, door, table, cupboard, window, other, unknown or empty)");
}

float
Plane::distance(const Eigen::Vector3f& p) const
{
  return std::abs(signedDistance(p));
}

Eigen::Vector3f
Plane::project(const Eigen::Vector3f& p) const
{
  return p - signedDistance(p) * normal;
}

Eigen::Vector2f
Plane::toPlane(const Eigen::Vector3f& p) const
{
  const Eigen::Vector3f q = p - centroid;
  return {q.dot(u), q.dot(v)};
}

Eigen::Vector3f
Plane::fromPlane(const Eigen::Vector2f& ab) const
{
  return project(centroid) + ab.x() * u + ab.y() * v;
}

std::array<Eigen::Vector3f, 4>
Plane::rectangleCorners() const
{
  return {fromPlane({rect_min.x(), rect_min.y()}), fromPlane({rect_max.x(), rect_min.y()}),
          fromPlane({rect_max.x(), rect_max.y()}), fromPlane({rect_min.x(), rect_max.y()})};
}

float
Plane::rectangleArea() const
{
  const Eigen::Vector2f e = (rect_max - rect_min).cwiseMax(0.0f);
  return e.x() * e.y();
}

float
Plane::area() const
{
  return outline.size() >= 3 ? polygonArea(outline) : rectangleArea();
}

void
Plane::setInPlaneAxes(const Eigen::Vector3f& major)
{
  Eigen::Vector3f a = major - major.dot(normal) * normal;
  if (a.norm() < 1e-6f) // major is parallel to the normal: take any perpendicular direction
    a = normal.unitOrthogonal();
  u = a.normalized();
  v = normal.cross(u);
}

void
Plane::orientTowards(const Eigen::Vector3f& viewpoint)
{
  if (signedDistance(viewpoint) < 0.0f) {
    normal = -normal;
    d = -d;
    // keep (u, v, normal) right-handed; the rectangle in (u, v) mirrors in v
    v = -v;
    const float lo = -rect_max.y(), hi = -rect_min.y();
    rect_min.y() = lo;
    rect_max.y() = hi;
  }
}

pcl::ModelCoefficients
Plane::toCoefficients() const
{
  pcl::ModelCoefficients c;
  c.values = {normal.x(), normal.y(), normal.z(), -d};
  return c;
}

float
angleBetween(const Plane& a, const Plane& b)
{
  const float c = std::min(1.0f, std::abs(a.normal.dot(b.normal)));
  return std::acos(c);
}

std::optional<Line3>
intersect(const Plane& a, const Plane& b, float min_angle)
{
  const Eigen::Vector3f dir = a.normal.cross(b.normal);
  const float s = dir.norm();
  if (s < std::sin(min_angle))
    return std::nullopt;
  // The point on both planes closest to the origin: x = alpha n_a + beta n_b.
  const float c = a.normal.dot(b.normal);
  const float det = 1.0f - c * c;
  const float alpha = (a.d - b.d * c) / det;
  const float beta = (b.d - a.d * c) / det;
  return Line3{alpha * a.normal + beta * b.normal, dir / s};
}

float
polygonArea(const std::vector<Eigen::Vector3f>& polygon)
{
  if (polygon.size() < 3)
    return 0.0f;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  const Eigen::Vector3f& o = polygon.front();
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i)
    sum += (polygon[i] - o).cross(polygon[i + 1] - o);
  return 0.5f * sum.norm();
}

} // namespace roomscan
