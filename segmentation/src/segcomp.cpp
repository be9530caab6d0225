// SPDX-License-Identifier: BSD-3-Clause
// SegComp scoring (Hoover et al. 1996) over two label vectors.
#include <roomscan/segmentation/segcomp.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

namespace roomscan {

namespace {

/** Labels >= 0 renumbered 0..K-1 in ascending label order. */
struct CompactLabels
{
  std::vector<int> names; // original label of each compact index
  std::vector<int> index; // per point: compact index, -1 for none
};

CompactLabels
compactLabels(const std::vector<int>& labels)
{
  CompactLabels c;
  c.index.assign(labels.size(), -1);
  int max_label = -1;
  for (int l : labels)
    max_label = std::max(max_label, l);
  if (max_label < 0)
    return c;
  const std::size_t dense_limit = std::max<std::size_t>(labels.size(), std::size_t{1} << 16);
  if (static_cast<std::size_t>(max_label) < dense_limit) {
    std::vector<int> map(static_cast<std::size_t>(max_label) + 1, -1);
    for (int l : labels)
      if (l >= 0)
        map[l] = 0;
    for (std::size_t l = 0; l < map.size(); ++l)
      if (map[l] == 0) {
        map[l] = static_cast<int>(c.names.size());
        c.names.push_back(static_cast<int>(l));
      }
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] >= 0)
        c.index[i] = map[labels[i]];
  } else { // sparse, huge label values
    std::unordered_map<int, int> map;
    for (int l : labels)
      if (l >= 0)
        map.emplace(l, 0);
    for (const auto& kv : map)
      c.names.push_back(kv.first);
    std::sort(c.names.begin(), c.names.end());
    for (std::size_t k = 0; k < c.names.size(); ++k)
      map[c.names[k]] = static_cast<int>(k);
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i] >= 0)
        c.index[i] = map[labels[i]];
  }
  return c;
}

/** overlap >= tolerance * size, inclusive, forgiving rounding of the product. */
bool
atLeast(std::size_t overlap, double tolerance, std::size_t size)
{
  const double need = tolerance * static_cast<double>(size);
  return static_cast<double>(overlap) >= need - 1e-9 * (1.0 + need);
}

constexpr double kRadToDeg = 57.29577951308232;

double
angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b)
{
  const double na = a.cast<double>().norm(), nb = b.cast<double>().norm();
  if (!(na > 0.0) || !(nb > 0.0) || !std::isfinite(na) || !std::isfinite(nb))
    return std::numeric_limits<double>::quiet_NaN();
  const double c = std::min(1.0, std::abs(a.cast<double>().dot(b.cast<double>())) / (na * nb));
  return std::acos(c) * kRadToDeg;
}

double
ratioOrOne(std::size_t num, std::size_t den)
{
  return den == 0 ? 1.0 : static_cast<double>(num) / static_cast<double>(den);
}

} // namespace

void
SegComp::Params::validate() const
{
  if (!(tolerance > 0.5 && tolerance <= 1.0))
    throw std::invalid_argument("roomscan::SegComp::tolerance is " + std::to_string(tolerance) +
                                "; valid: 0.5 < tolerance <= 1 (Hoover's T)");
  if (!(dont_care_fraction > 0.0 && dont_care_fraction <= 1.0))
    throw std::invalid_argument("roomscan::SegComp::dont_care_fraction is " + std::to_string(dont_care_fraction) +
                                "; valid: 0 < dont_care_fraction <= 1");
}

void
SegComp::setParams(const Params& params)
{
  params.validate();
  params_ = params;
}

void
SegComp::setTolerance(double tolerance)
{
  Params p = params_;
  p.tolerance = tolerance;
  setParams(p);
}

SegComp::Result
SegComp::compare(const std::vector<int>& predicted, const std::vector<int>& ground_truth) const
{
  return compare(predicted, ground_truth, RegionNormals{}, RegionNormals{});
}

SegComp::Result
SegComp::compare(const std::vector<int>& predicted, const std::vector<int>& ground_truth,
                 const RegionNormals& predicted_normals, const RegionNormals& ground_truth_normals) const
{
  if (predicted.size() != ground_truth.size())
    throw std::invalid_argument("roomscan::SegComp::compare: " + std::to_string(predicted.size()) +
                                " predicted labels but " + std::to_string(ground_truth.size()) +
                                " ground-truth labels; both need one label per point");
  const double t = params_.tolerance;
  const CompactLabels gt = compactLabels(ground_truth);
  const CompactLabels det = compactLabels(predicted);
  const std::size_t m_count = gt.names.size(), n_count = det.names.size();

  // Region sizes and the sparse overlap table.
  std::vector<std::size_t> size_gt(m_count, 0), size_det(n_count, 0), dont_care_points(n_count, 0);
  std::vector<std::vector<std::pair<int, std::size_t>>> rows_gt(m_count), rows_det(n_count);
  const bool dense = m_count * n_count <= (std::size_t{1} << 20);
  std::vector<std::size_t> table(dense ? m_count * n_count : 0, 0);
  std::unordered_map<std::uint64_t, std::size_t> sparse;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const int m = gt.index[i], n = det.index[i];
    if (m >= 0)
      ++size_gt[m];
    if (n < 0)
      continue;
    if (m < 0) {
      ++dont_care_points[n];
      continue;
    }
    ++size_det[n];
    if (dense)
      ++table[static_cast<std::size_t>(m) * n_count + n];
    else
      ++sparse[(static_cast<std::uint64_t>(m) << 32) | static_cast<std::uint32_t>(n)];
  }
  auto addEntry = [&](int m, int n, std::size_t o) {
    rows_gt[m].emplace_back(n, o);
    rows_det[n].emplace_back(m, o);
  };
  if (dense) {
    for (std::size_t m = 0; m < m_count; ++m)
      for (std::size_t n = 0; n < n_count; ++n)
        if (table[m * n_count + n] > 0)
          addEntry(static_cast<int>(m), static_cast<int>(n), table[m * n_count + n]);
  } else {
    for (const auto& kv : sparse)
      addEntry(static_cast<int>(kv.first >> 32), static_cast<int>(kv.first & 0xffffffffu), kv.second);
    for (auto& row : rows_gt)
      std::sort(row.begin(), row.end());
    for (auto& row : rows_det)
      std::sort(row.begin(), row.end());
  }

  Result r;
  r.tolerance = t;
  r.ground_truth_regions = m_count;
  std::vector<bool> dont_care(n_count, false), used_gt(m_count, false), used_det(n_count, false);
  for (std::size_t n = 0; n < n_count; ++n) {
    const double total = static_cast<double>(size_det[n] + dont_care_points[n]);
    dont_care[n] = static_cast<double>(dont_care_points[n]) >= params_.dont_care_fraction * total - 1e-9 * total;
    if (dont_care[n])
      r.dont_care.push_back(det.names[n]);
    else
      ++r.detected_regions;
  }

  // 1. correct detections
  for (std::size_t m = 0; m < m_count; ++m)
    for (const auto& [n, o] : rows_gt[m])
      if (!dont_care[n] && !used_det[n] && atLeast(o, t, size_gt[m]) && atLeast(o, t, size_det[n])) {
        used_gt[m] = used_det[n] = true;
        Correct c;
        c.ground_truth = gt.names[m];
        c.detected = det.names[n];
        c.overlap = o;
        const auto pn = predicted_normals.find(c.detected);
        const auto gn = ground_truth_normals.find(c.ground_truth);
        if (pn != predicted_normals.end() && gn != ground_truth_normals.end())
          c.angle_deg = angleDeg(pn->second, gn->second);
        r.correct.push_back(c);
        break;
      }

  // 2. over-segmentation: one ground-truth region, several detected regions each mostly inside it
  for (std::size_t m = 0; m < m_count; ++m) {
    if (used_gt[m])
      continue;
    std::vector<int> parts;
    std::size_t sum = 0;
    for (const auto& [n, o] : rows_gt[m])
      if (!dont_care[n] && !used_det[n] && atLeast(o, t, size_det[n])) {
        parts.push_back(n);
        sum += o;
      }
    if (parts.size() < 2 || !atLeast(sum, t, size_gt[m]))
      continue;
    used_gt[m] = true;
    OverSegmentation over;
    over.ground_truth = gt.names[m];
    for (int n : parts) {
      used_det[n] = true;
      over.detected.push_back(det.names[n]);
    }
    r.over.push_back(std::move(over));
  }

  // 3. under-segmentation: one detected region covering several ground-truth regions
  for (std::size_t n = 0; n < n_count; ++n) {
    if (dont_care[n] || used_det[n])
      continue;
    std::vector<int> parts;
    std::size_t sum = 0;
    for (const auto& [m, o] : rows_det[n])
      if (!used_gt[m] && atLeast(o, t, size_gt[m])) {
        parts.push_back(m);
        sum += o;
      }
    if (parts.size() < 2 || !atLeast(sum, t, size_det[n]))
      continue;
    used_det[n] = true;
    UnderSegmentation under;
    under.detected = det.names[n];
    for (int m : parts) {
      used_gt[m] = true;
      under.ground_truth.push_back(gt.names[m]);
    }
    r.under.push_back(std::move(under));
  }

  // 4. the rest
  for (std::size_t m = 0; m < m_count; ++m)
    if (!used_gt[m])
      r.missed.push_back(gt.names[m]);
  for (std::size_t n = 0; n < n_count; ++n)
    if (!dont_care[n] && !used_det[n])
      r.noise.push_back(det.names[n]);

  r.precision = ratioOrOne(r.correct.size(), r.detected_regions);
  r.recall = ratioOrOne(r.correct.size(), r.ground_truth_regions);
  r.f1 = r.precision + r.recall > 0.0 ? 2.0 * r.precision * r.recall / (r.precision + r.recall) : 0.0;
  double angle_sum = 0.0;
  for (const auto& c : r.correct)
    if (std::isfinite(c.angle_deg)) {
      angle_sum += c.angle_deg;
      ++r.angle_pairs;
    }
  if (r.angle_pairs > 0)
    r.mean_angle_deg = angle_sum / static_cast<double>(r.angle_pairs);
  return r;
}

SegComp::Result
SegComp::compare(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& predicted,
                 const std::vector<int>& ground_truth) const
{
  if (cloud.size() != predicted.size() || cloud.size() != ground_truth.size())
    throw std::invalid_argument("roomscan::SegComp::compare: the cloud has " + std::to_string(cloud.size()) +
                                " points but there are " + std::to_string(predicted.size()) + " predicted and " +
                                std::to_string(ground_truth.size()) + " ground-truth labels; need one per point");
  return compare(predicted, ground_truth, fitRegionNormals(cloud, predicted), fitRegionNormals(cloud, ground_truth));
}

SegComp::RegionNormals
fitRegionNormals(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& labels)
{
  if (cloud.size() != labels.size())
    throw std::invalid_argument("roomscan::fitRegionNormals: the cloud has " + std::to_string(cloud.size()) +
                                " points but there are " + std::to_string(labels.size()) + " labels");
  const CompactLabels c = compactLabels(labels);
  const std::size_t k = c.names.size();
  // Two passes (mean, then centred covariance) in double: exact enough 1e6 m from the origin.
  std::vector<Eigen::Vector3d> mean(k, Eigen::Vector3d::Zero());
  std::vector<std::size_t> count(k, 0);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto& p = cloud[i];
    if (c.index[i] < 0 || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    mean[c.index[i]] += p.getVector3fMap().cast<double>();
    ++count[c.index[i]];
  }
  for (std::size_t j = 0; j < k; ++j)
    if (count[j] > 0)
      mean[j] /= static_cast<double>(count[j]);
  std::vector<Eigen::Matrix3d> cov(k, Eigen::Matrix3d::Zero());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const auto& p = cloud[i];
    if (c.index[i] < 0 || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      continue;
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>() - mean[c.index[i]];
    cov[c.index[i]] += q * q.transpose();
  }
  SegComp::RegionNormals normals;
  for (std::size_t j = 0; j < k; ++j) {
    if (count[j] < 3)
      continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov[j]);
    const Eigen::Vector3d ev = es.eigenvalues();  // ascending
    if (!(ev[2] > 0.0) || ev[1] <= 1e-12 * ev[2]) // all points equal, or collinear
      continue;
    normals[c.names[j]] = es.eigenvectors().col(0).cast<float>();
  }
  return normals;
}

nlohmann::json
toJson(const SegComp::Result& r)
{
  nlohmann::json j;
  j["tolerance"] = r.tolerance;
  j["ground_truth_regions"] = r.ground_truth_regions;
  j["detected_regions"] = r.detected_regions;
  j["counts"] = {{"correct", r.correct.size()}, {"over_segmented", r.over.size()}, {"under_segmented", r.under.size()},
                 {"missed", r.missed.size()},   {"noise", r.noise.size()},         {"dont_care", r.dont_care.size()}};
  nlohmann::json correct = nlohmann::json::array();
  for (const auto& c : r.correct) {
    nlohmann::json e{{"ground_truth", c.ground_truth}, {"detected", c.detected}, {"overlap", c.overlap}};
    e["angle_deg"] = std::isfinite(c.angle_deg) ? nlohmann::json(c.angle_deg) : nlohmann::json(nullptr);
    correct.push_back(e);
  }
  j["correct"] = correct;
  nlohmann::json over = nlohmann::json::array();
  for (const auto& o : r.over)
    over.push_back({{"ground_truth", o.ground_truth}, {"detected", o.detected}});
  j["over_segmented"] = over;
  nlohmann::json under = nlohmann::json::array();
  for (const auto& u : r.under)
    under.push_back({{"ground_truth", u.ground_truth}, {"detected", u.detected}});
  j["under_segmented"] = under;
  j["missed"] = r.missed;
  j["noise"] = r.noise;
  j["dont_care"] = r.dont_care;
  j["precision"] = r.precision;
  j["recall"] = r.recall;
  j["f1"] = r.f1;
  j["mean_angle_deg"] = std::isfinite(r.mean_angle_deg) ? nlohmann::json(r.mean_angle_deg) : nlohmann::json(nullptr);
  j["angle_pairs"] = r.angle_pairs;
  return j;
}

} // namespace roomscan
