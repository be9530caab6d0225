// SPDX-License-Identifier: BSD-3-Clause
// CGAL's Efficient RANSAC as a cylinder peer (see shapes_cgal_peer.h). The only translation unit that includes CGAL.
#include "shapes_cgal_peer.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Random.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

namespace roomscan::bench {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
/** An input point: position, normal and the index reported for it (CGAL reorders its input range). */
using OrientedPoint = std::tuple<Kernel::Point_3, Kernel::Vector_3, int>;
using OrientedPoints = std::vector<OrientedPoint>;
using PositionMap = CGAL::Nth_of_tuple_property_map<0, OrientedPoint>;
using NormalMap = CGAL::Nth_of_tuple_property_map<1, OrientedPoint>;

using Traits = CGAL::Shape_detection::Efficient_RANSAC_traits<Kernel, OrientedPoints, PositionMap, NormalMap>;

/** CGAL's cylinder, invalid when its radius is outside a range, so RANSAC never scores it. CGAL constructs its
  * shapes itself (new ShapeT, no arguments), so the range is a thread-local that RadiusRange sets for one call. */
class RadiusLimitedCylinder : public CGAL::Shape_detection::Cylinder<Traits>
{
public:
  /** Sets the range of the cylinders this thread constructs, until it leaves the scope. */
  class RadiusRange
  {
  public:
    RadiusRange(double min_radius, double max_radius) : saved_min_(min_radius_), saved_max_(max_radius_)
    {
      min_radius_ = min_radius;
      max_radius_ = max_radius;
    }
    ~RadiusRange()
    {
      min_radius_ = saved_min_;
      max_radius_ = saved_max_;
    }
    RadiusRange(const RadiusRange&) = delete;
    RadiusRange& operator=(const RadiusRange&) = delete;

  private:
    double saved_min_, saved_max_;
  };

protected:
  void create_shape(const std::vector<std::size_t>& indices) override
  {
    CGAL::Shape_detection::Cylinder<Traits>::create_shape(indices);
    if (this->m_is_valid && !(this->radius() >= min_radius_ && this->radius() <= max_radius_))
      this->m_is_valid = false;
  }

private:
  static inline thread_local double min_radius_ = 0.0;                                ///< [m]
  static inline thread_local double max_radius_ = std::numeric_limits<double>::max(); ///< [m]
};

using Ransac = CGAL::Shape_detection::Efficient_RANSAC<Traits>;

/** The points with finite positions and normals, each with its reported index. */
OrientedPoints
orientedPoints(const pcl::PointCloud<pcl::PointXYZ>& points, const pcl::PointCloud<pcl::Normal>& normals,
               const std::vector<int>& cloud_index)
{
  OrientedPoints out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f p = points[i].getVector3fMap(), n = normals[i].getNormalVector3fMap();
    if (p.allFinite() && n.allFinite() && n.squaredNorm() > 0.0f)
      out.emplace_back(Kernel::Point_3(p.x(), p.y(), p.z()), Kernel::Vector_3(n.x(), n.y(), n.z()), cloud_index[i]);
  }
  return out;
}

/** A detected CGAL cylinder in roomscan's form: inliers mapped back, the axis point moved level with the lowest
  * inlier, the extent along the axis and the rms of the radial residuals. */
Cylinder
toCylinder(const RadiusLimitedCylinder& shape, const OrientedPoints& input, const Eigen::Vector3f& up)
{
  const Kernel::Line_3 line = shape.axis();
  const Kernel::Vector_3 v = line.to_vector();
  Eigen::Vector3d axis = Eigen::Vector3d(v.x(), v.y(), v.z()).normalized();
  if (up.squaredNorm() > 0.0f && axis.dot(up.cast<double>()) < 0.0)
    axis = -axis;
  const Kernel::Point_3 o = line.point(0);
  const Eigen::Vector3d origin(o.x(), o.y(), o.z());
  const double radius = shape.radius();
  Cylinder c;
  c.radius = static_cast<float>(radius);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum_sq = 0.0;
  for (const std::size_t k : shape.indices_of_assigned_points()) {
    const Kernel::Point_3& q = std::get<0>(input[k]);
    const Eigen::Vector3d d = Eigen::Vector3d(q.x(), q.y(), q.z()) - origin;
    const double along = d.dot(axis);
    lo = std::min(lo, along);
    hi = std::max(hi, along);
    const double residual = (d - along * axis).norm() - radius;
    sum_sq += residual * residual;
    c.inliers.push_back(std::get<2>(input[k]));
  }
  const std::size_t n = c.inliers.size();
  if (n == 0)
    lo = hi = 0.0;
  c.axis = axis.cast<float>();
  c.axis_point = (origin + lo * axis).cast<float>();
  c.extent = Eigen::Vector2f(0.0f, static_cast<float>(hi - lo));
  c.rms = n ? static_cast<float>(std::sqrt(sum_sq / static_cast<double>(n))) : 0.0f;
  return c;
}

/** Restores CGAL's thread-local default generator on leaving the scope, so a seeded call leaves no trace. */
class SeededDefaultRandom
{
public:
  explicit SeededDefaultRandom(std::uint32_t seed) : saved_(CGAL::get_default_random())
  {
    CGAL::get_default_random() = CGAL::Random(seed);
  }
  ~SeededDefaultRandom() { CGAL::get_default_random() = saved_; }
  SeededDefaultRandom(const SeededDefaultRandom&) = delete;
  SeededDefaultRandom& operator=(const SeededDefaultRandom&) = delete;

private:
  CGAL::Random saved_;
};

} // namespace

std::vector<Cylinder>
cgalCylinders(const pcl::PointCloud<pcl::PointXYZ>& points, const pcl::PointCloud<pcl::Normal>& normals,
              const std::vector<int>& cloud_index, const CylinderParams& params, const CgalPeerParams& cgal)
{
  params.validate();
  if (normals.size() != points.size() || cloud_index.size() != points.size())
    throw std::invalid_argument("roomscan::bench::cgalCylinders: " + std::to_string(points.size()) + " points, " +
                                std::to_string(normals.size()) + " normals and " + std::to_string(cloud_index.size()) +
                                " indices; all three must be equal");
  if (!(cgal.cluster_epsilon > 0.0f) || !(cgal.probability > 0.0f && cgal.probability <= 1.0f))
    throw std::invalid_argument("roomscan::bench::cgalCylinders: cluster_epsilon " +
                                std::to_string(cgal.cluster_epsilon) + " must be > 0 and probability " +
                                std::to_string(cgal.probability) + " in (0, 1]");
  OrientedPoints input = orientedPoints(points, normals, cloud_index);
  if (input.size() < static_cast<std::size_t>(params.min_points))
    return {};
  const SeededDefaultRandom seeded(cgal.seed);
  const RadiusLimitedCylinder::RadiusRange radius_range(params.min_radius, params.max_radius);
  Ransac ransac;
  ransac.set_input(input);
  ransac.add_shape_factory<RadiusLimitedCylinder>();
  if (cgal.with_planes)
    ransac.add_shape_factory<CGAL::Shape_detection::Plane<Traits>>();
  Ransac::Parameters options;
  options.probability = cgal.probability;
  options.min_points = static_cast<std::size_t>(params.min_points);
  options.epsilon = params.inlier_distance;
  options.cluster_epsilon = cgal.cluster_epsilon;
  options.normal_threshold = std::cos(params.normal_max_angle_deg * M_PI / 180.0);
  ransac.detect(options);
  std::vector<Cylinder> out;
  for (const auto& shape : ransac.shapes())
    if (const auto* cylinder = dynamic_cast<const RadiusLimitedCylinder*>(shape.get()))
      out.push_back(toCylinder(*cylinder, input, params.up));
  std::stable_sort(out.begin(), out.end(),
                   [](const Cylinder& a, const Cylinder& b) { return a.inliers.size() > b.inliers.size(); });
  for (std::size_t k = 0; k < out.size(); ++k)
    out[k].id = static_cast<int>(k);
  return out;
}

} // namespace roomscan::bench
