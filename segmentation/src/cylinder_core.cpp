// SPDX-License-Identifier: BSD-3-Clause
// Cylinder detection: the orchestrator of the stages in cylinder_*.cpp, and the parameters' validation.
#include "cylinders/stages.h"

#include <roomscan/segmentation/cylinder_core.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

namespace roomscan {

namespace {

/** SplitMix64 finaliser: decorrelates the seeds of the per-cluster streams. */
std::uint64_t
mixSeed(std::uint64_t seed, std::uint64_t a, std::uint64_t b)
{
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (1 + a) + 0xBF58476D1CE4E5B9ull * (1 + b);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/** The reported form of an accepted fit: the axis oriented towards up (or its largest coordinate positive), its
  * point level with the lowest inlier. */
Cylinder
toCylinder(const std::vector<Eigen::Vector3f>& points, const cylinders::CylinderFit& fit,
           const cylinders::Verification& check, const Eigen::Vector3f& up)
{
  Cylinder c;
  Eigen::Vector3f axis = fit.model.axis;
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  if ((!up.isZero() && axis.dot(up) < 0.0f) || (up.isZero() && axis[largest] < 0.0f))
    axis = -axis;
  float lo = INFINITY, hi = -INFINITY;
  for (const int i : fit.inliers) {
    const float t = (points[i] - fit.model.point).dot(axis);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  c.axis = axis;
  c.axis_point = fit.model.point + lo * axis;
  c.radius = fit.model.radius;
  c.extent = Eigen::Vector2f(0.0f, hi - lo);
  c.inliers = fit.inliers;
  c.rms = fit.rms;
  c.arc_deg = check.arc_deg;
  return c;
}

/** Pieces of one cylinder found apart (at high noise a pillar can split into strips, each a good fit): a smaller
  * cylinder whose axis is parallel to a larger one's within 2 deg, within `distance` of it, and whose radius differs
  * by less than `distance`, gives its inliers to the larger. The input is ordered largest first. */
std::vector<Cylinder>
mergePieces(std::vector<Cylinder> all, float distance)
{
  std::vector<Cylinder> kept;
  for (auto& c : all) {
    bool merged = false;
    for (auto& k : kept) {
      const Eigen::Vector3f mid = c.axis_point + c.axis * (0.5f * (c.extent.x() + c.extent.y()));
      const Eigen::Vector3f off = mid - k.axis_point;
      const float apart = (off - off.dot(k.axis) * k.axis).norm();
      if (std::abs(c.axis.dot(k.axis)) > std::cos(2.0f * static_cast<float>(M_PI) / 180.0f) && apart < distance &&
          std::abs(c.radius - k.radius) < distance) {
        std::vector<int> joined;
        std::merge(k.inliers.begin(), k.inliers.end(), c.inliers.begin(), c.inliers.end(), std::back_inserter(joined));
        k.inliers.swap(joined);
        merged = true;
        break;
      }
    }
    if (!merged)
      kept.push_back(std::move(c));
  }
  return kept;
}

/** Takes cylinders out of one cluster until none is accepted: vertical axes first when up is known, then free. */
std::vector<Cylinder>
cylindersOfCluster(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& normals,
                   const cylinders::VoxelGrid& grid, std::vector<int> remaining, const CylinderParams& params,
                   const Eigen::Vector3f& viewpoint, std::size_t cluster)
{
  const Eigen::Vector3f up = params.up.isZero() ? Eigen::Vector3f::Zero() : params.up.normalized();
  std::vector<Eigen::Vector3f> modes;
  if (!up.isZero())
    modes.push_back(up);
  if (params.free_axes || up.isZero())
    modes.push_back(Eigen::Vector3f::Zero());
  std::vector<Cylinder> found;
  for (int attempt = 0; attempt < params.max_per_cluster; ++attempt) {
    // An accepted fit takes its inliers; a surface that is surely no cylinder (foliage, a sloping strip, a tilted
    // axis) gives them up too, so that the search goes on below it (a pot under its plant's leaves).
    bool taken = false;
    for (std::size_t m = 0; m < modes.size() && !taken; ++m) {
      const auto fit = cylinders::fitCylinder(points, normals, remaining, grid, modes[m], params, viewpoint,
                                              mixSeed(params.seed, cluster, attempt * modes.size() + m));
      const auto check = cylinders::verifyCylinder(points, normals, remaining, fit, params);
      if (!check.accepted && !check.no_cylinder_surface)
        continue;
      if (check.accepted)
        found.push_back(toCylinder(points, fit, check, up));
      std::vector<int> rest;
      std::set_difference(remaining.begin(), remaining.end(), fit.inliers.begin(), fit.inliers.end(),
                          std::back_inserter(rest));
      remaining.swap(rest);
      taken = true;
    }
    if (!taken || static_cast<int>(remaining.size()) < params.min_points)
      break;
  }
  return found;
}

/** \throws std::invalid_argument unless layout gives each of the points a pixel of its own. */
void
checkLayout(const ImageLayout& layout, std::size_t points)
{
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("roomscan::detectCylinders: the image layout " + what);
  };
  if (layout.width < 1 || layout.height < 1)
    fail("has " + std::to_string(layout.width) + " x " + std::to_string(layout.height) + " pixels");
  if (layout.pixel.size() != points)
    fail("places " + std::to_string(layout.pixel.size()) + " points, not " + std::to_string(points));
  std::vector<char> taken(static_cast<std::size_t>(layout.width) * layout.height, 0);
  for (const int p : layout.pixel) {
    if (p < 0 || static_cast<std::size_t>(p) >= taken.size())
      fail("has pixel " + std::to_string(p) + " outside its " + std::to_string(taken.size()));
    if (taken[p]++)
      fail("places two points at pixel " + std::to_string(p));
  }
}

} // namespace

void
CylinderParams::validate() const
{
  const auto fail = [](const std::string& field, double value, const std::string& valid) {
    throw std::invalid_argument("roomscan::CylinderParams::validate: " + field + " = " + std::to_string(value) +
                                " is invalid (valid: " + valid + ")");
  };
  if (!(min_radius > 0.0f))
    fail("min_radius", min_radius, "> 0 m");
  if (!(max_radius > min_radius) || !std::isfinite(max_radius))
    fail("max_radius", max_radius, "finite, > min_radius");
  if (!(inlier_distance > 0.0f) || !std::isfinite(inlier_distance))
    fail("inlier_distance", inlier_distance, "> 0 m");
  if (!(normal_max_angle_deg > 0.0f && normal_max_angle_deg <= 90.0f))
    fail("normal_max_angle_deg", normal_max_angle_deg, "(0, 90] deg");
  if (!(normal_radius > 0.0f) || !std::isfinite(normal_radius))
    fail("normal_radius", normal_radius, "> 0 m");
  if (!(cluster_distance > 0.0f) || !std::isfinite(cluster_distance))
    fail("cluster_distance", cluster_distance, "> 0 m");
  if (!(facet_max_width >= 0.0f) || !std::isfinite(facet_max_width))
    fail("facet_max_width", facet_max_width, ">= 0 m (0 = no plane is searched)");
  if (min_points < 5)
    fail("min_points", min_points, ">= 5");
  if (iterations < 1)
    fail("iterations", iterations, ">= 1");
  if (!(min_arc_deg >= 0.0f && min_arc_deg <= 360.0f))
    fail("min_arc_deg", min_arc_deg, "[0, 360] deg");
  if (!(min_arc_fill > 0.0f && min_arc_fill <= 1.0f))
    fail("min_arc_fill", min_arc_fill, "(0, 1]");
  if (!(max_line_rms_ratio > 0.0f) || !std::isfinite(max_line_rms_ratio))
    fail("max_line_rms_ratio", max_line_rms_ratio, "> 0");
  if (!(min_roundness >= 0.0f) || !std::isfinite(min_roundness))
    fail("min_roundness", min_roundness, ">= 0 m (0 = the line rms ratio alone)");
  if (!(min_normal_turn >= 0.0f && min_normal_turn <= 1.0f))
    fail("min_normal_turn", min_normal_turn, "[0, 1] (0 = not checked)");
  if (!(max_inside_ratio >= 0.0f) || !std::isfinite(max_inside_ratio))
    fail("max_inside_ratio", max_inside_ratio, ">= 0");
  if (!(max_axis_tilt_deg >= 0.0f && max_axis_tilt_deg <= 90.0f))
    fail("max_axis_tilt_deg", max_axis_tilt_deg, "[0, 90] deg (90 = any axis)");
  if (!up.allFinite())
    fail("up", up.norm(), "finite (zero = unknown)");
  if (max_per_cluster < 1)
    fail("max_per_cluster", max_per_cluster, ">= 1");
  if (threads < 0)
    fail("threads", threads, ">= 0 (0 = all cores)");
}

std::vector<Cylinder>
detectCylinders(const std::vector<Eigen::Vector3f>& points, const CylinderParams& params,
                const Eigen::Vector3f& viewpoint, const ImageLayout* image)
{
  params.validate();
  if (image)
    checkLayout(*image, points.size());
  std::vector<int> all_points(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    all_points[i] = static_cast<int>(i);
  const cylinders::VoxelGrid grid(points, all_points, params.cluster_distance);
  const std::vector<std::vector<int>> clusters = cylinders::clusterVoxels(grid, params.min_points);
  const bool from_image = image && params.image_normals && viewpoint.allFinite();
  const std::vector<Eigen::Vector3f> normals =
    from_image ? cylinders::estimateImageNormals(points, *image, clusters, viewpoint, params.normal_radius)
               : cylinders::estimateNormals(points, clusters, params.normal_radius);
  std::vector<std::vector<Cylinder>> per_cluster(clusters.size());
#ifdef _OPENMP
  const int threads = params.threads == 0 ? omp_get_max_threads() : params.threads;
#endif
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(clusters.size()); ++k)
    per_cluster[k] =
      cylindersOfCluster(points, normals, grid, clusters[k], params, viewpoint, static_cast<std::size_t>(k));
  std::vector<Cylinder> all;
  for (auto& list : per_cluster)
    for (auto& c : list)
      all.push_back(std::move(c));
  // Largest first; ties keep the clusters' order (stable), which does not depend on the threads.
  std::stable_sort(all.begin(), all.end(),
                   [](const Cylinder& a, const Cylinder& b) { return a.inliers.size() > b.inliers.size(); });
  all = mergePieces(std::move(all), params.inlier_distance);
  for (std::size_t k = 0; k < all.size(); ++k)
    all[k].id = static_cast<int>(k);
  return all;
}

} // namespace roomscan
