// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/scan_origin.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <vector>

namespace roomscan {

namespace {

constexpr std::size_t kMinRowPoints = 50;
constexpr std::size_t kMinRows = 10;
constexpr float kMaxRowRms = 0.01f;   // a profile is planar to the range noise [m]
constexpr float kMaxAxisRms = 0.01f;  // the row planes meet in one line to about the same [m]
constexpr double kMinTurnDeg = 3.0;   // less turn leaves the line's position ill-defined
constexpr double kMinRowWidth = 0.05; // rms spread of a row across its line, below which the row is a line [m]

struct RowPlane
{
  std::size_t row = 0;
  Eigen::Vector3d normal;
  double d = 0.0; // normal . x = d
  double rms = 0.0;
};

/** The least-squares plane of a row's finite points, or nothing when the row has too few. */
std::optional<RowPlane>
fitRow(const pcl::PointCloud<pcl::PointXYZ>& cloud, std::size_t row)
{
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  std::size_t n = 0;
  for (std::size_t col = 0; col < cloud.width; ++col) {
    const auto& p = cloud.at(col, row);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>();
    sum += q;
    outer += q * q.transpose();
    ++n;
  }
  if (n < kMinRowPoints)
    return std::nullopt;
  const Eigen::Vector3d mean = sum / static_cast<double>(n);
  const Eigen::Matrix3d cov = outer / static_cast<double>(n) - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.eigenvalues()(1) < kMinRowWidth * kMinRowWidth)
    return std::nullopt; // the points of a row on one line leave its plane open
  RowPlane plane;
  plane.row = row;
  plane.normal = eig.eigenvectors().col(0);
  plane.d = plane.normal.dot(mean);
  plane.rms = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  return plane;
}

/** How far the beam angles of some rows, seen from `centre`, are from growing evenly with the column (rms [rad]).
  * A scanner's beams leave its mirror centre at equal angle steps, so this is least at the true centre.
  */
double
angleUnevenness(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<RowPlane>& rows,
                const Eigen::Vector3d& centre, const Eigen::Vector3d& axis)
{
  double sum = 0.0;
  std::size_t count = 0;
  for (const RowPlane& row : rows) {
    const Eigen::Vector3d w = row.normal.cross(axis).normalized();
    std::vector<double> col, angle;
    for (std::size_t c = 0; c < cloud.width; ++c) {
      const Eigen::Vector3d p = cloud.at(c, row.row).getVector3fMap().cast<double>();
      if (!p.allFinite())
        continue;
      double a = std::atan2(w.dot(p - centre), axis.dot(p - centre));
      if (!angle.empty()) // unwrap: neighbouring beams are less than half a turn apart
        a += 2.0 * M_PI * std::round((angle.back() - a) / (2.0 * M_PI));
      col.push_back(static_cast<double>(c));
      angle.push_back(a);
    }
    // Least-squares line angle = a0 + step * column, and its residuals.
    const double n = static_cast<double>(col.size());
    double sc = 0, sa = 0, scc = 0, sca = 0;
    for (std::size_t i = 0; i < col.size(); ++i) {
      sc += col[i];
      sa += angle[i];
      scc += col[i] * col[i];
      sca += col[i] * angle[i];
    }
    const double step = (n * sca - sc * sa) / (n * scc - sc * sc), a0 = (sa - step * sc) / n;
    for (std::size_t i = 0; i < col.size(); ++i) {
      const double r = angle[i] - a0 - step * col[i];
      sum += r * r;
    }
    count += col.size();
  }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

} // namespace

std::optional<Eigen::Vector3f>
findBeamCentre(const pcl::PointCloud<pcl::PointXYZ>& cloud, const ScanAxis& scan_axis)
{
  constexpr double kMaxCentreShift = 20.0; // [m]
  constexpr double kCoarseStep = 0.1;      // [m]
  constexpr double kMaxUnevenness = 0.1 * M_PI / 180.0;
  std::vector<RowPlane> sample; // a dozen rows across the sweep are plenty
  for (std::size_t r = 0; r < cloud.height; r += std::max<std::size_t>(1, cloud.height / 12))
    if (const auto plane = fitRow(cloud, r))
      sample.push_back(*plane);
  if (sample.empty())
    return std::nullopt;
  const Eigen::Vector3d point = scan_axis.point.cast<double>(), axis = scan_axis.direction.cast<double>();
  const auto unevenness = [&](double s) { return angleUnevenness(cloud, sample, point + s * axis, axis); };
  double best = 0.0, best_value = unevenness(0.0);
  for (double s = -kMaxCentreShift; s <= kMaxCentreShift; s += kCoarseStep)
    if (const double v = unevenness(s); v < best_value) {
      best = s;
      best_value = v;
    }
  // Golden-section search within the coarse step around the best: each step keeps one inner point and its value
  // (the golden ratio puts it where the next step needs it) and evaluates one new one.
  double lo = best - kCoarseStep, hi = best + kCoarseStep;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
  double f1 = unevenness(m1), f2 = unevenness(m2);
  while (hi - lo > 1e-4) {
    if (f1 < f2) {
      hi = m2;
      m2 = m1;
      f2 = f1;
      m1 = hi - g * (hi - lo);
      f1 = unevenness(m1);
    } else {
      lo = m1;
      m1 = m2;
      f1 = f2;
      m2 = lo + g * (hi - lo);
      f2 = unevenness(m2);
    }
  }
  const double s = (lo + hi) / 2.0;
  if (unevenness(s) > kMaxUnevenness)
    return std::nullopt;
  return (point + s * axis).cast<float>();
}

std::optional<ScanAxis>
findScanAxis(const pcl::PointCloud<pcl::PointXYZ>& cloud, const Eigen::Vector3f& origin)
{
  if (cloud.height < kMinRows || cloud.width < kMinRowPoints || cloud.size() != std::size_t{cloud.width} * cloud.height)
    return std::nullopt;
  std::vector<RowPlane> rows;
  std::vector<double> rms;
  for (std::size_t r = 0; r < cloud.height; ++r)
    if (const auto plane = fitRow(cloud, r)) {
      rows.push_back(*plane);
      rms.push_back(plane->rms);
    }
  if (rows.size() < kMinRows)
    return std::nullopt;
  std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
  const double row_rms = rms[rms.size() / 2];
  if (row_rms > kMaxRowRms)
    return std::nullopt;
  // Every row normal is perpendicular to the axis: the axis is the normals' null direction, and the spread of the
  // normals about it (their second singular value) says how far the rows turned.
  Eigen::MatrixXd normals(rows.size(), 3);
  Eigen::VectorXd offsets(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    normals.row(i) = rows[i].normal.transpose();
    offsets(i) = rows[i].d;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(normals, Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  const double turn = std::sqrt(sv(1) * sv(1) / static_cast<double>(rows.size()));
  if (turn < std::sin(kMinTurnDeg * M_PI / 180.0) / 2.0)
    return std::nullopt;
  const Eigen::Vector3d axis = svd.matrixV().col(2);
  // The point of the axis: in every row plane, and closest to the given origin along the axis.
  Eigen::MatrixXd A(rows.size() + 1, 3);
  Eigen::VectorXd b(rows.size() + 1);
  A.topRows(rows.size()) = normals;
  b.head(rows.size()) = offsets;
  A.row(rows.size()) = axis.transpose();
  b(rows.size()) = axis.dot(origin.cast<double>());
  const Eigen::Vector3d point = A.colPivHouseholderQr().solve(b);
  const double axis_rms = std::sqrt((normals * point - offsets).squaredNorm() / static_cast<double>(rows.size()));
  if (!point.allFinite() || axis_rms > kMaxAxisRms)
    return std::nullopt;
  ScanAxis result;
  result.point = point.cast<float>();
  result.direction = axis.cast<float>();
  result.row_rms = static_cast<float>(row_rms);
  result.axis_rms = static_cast<float>(axis_rms);
  result.turn = static_cast<float>(turn);
  result.rows = rows.size();
  return result;
}

} // namespace roomscan
