// SPDX-License-Identifier: BSD-3-Clause
// SegComp: scores a segmentation against ground truth (Hoover et al. 1996).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <limits>
#include <map>
#include <vector>

namespace roomscan {

/** \brief Region-level comparison of a segmentation with ground truth, after
  * A. Hoover et al., "An Experimental Comparison of Range Image Segmentation Algorithms",
  * IEEE PAMI 18(7), 1996 (the "SegComp" tool).
  *
  * Input: two label vectors of equal length, one integer per point: `predicted` (the segmentation
  * under test) and `ground_truth`. Every label >= 0 names a region; any negative label (by
  * convention -1) means "no region". Labels need not be contiguous.
  *
  * What is computed, exactly:
  * - Sizes. P_m = number of points of ground-truth region m (all of them, whatever their predicted
  *   label: points the segmentation left unassigned count against the region). For a detected region
  *   n, its points on ground-truth -1 are its "don't-care points"; P_n = number of its other points.
  *   O_mn = number of points in both m and n.
  * - Don't care. A detected region whose don't-care points are at least `dont_care_fraction` (50 %) of
  *   all its points is "don't care": it is neither a detection nor noise and takes no part below. For
  *   the other detected regions don't-care points are ignored (they are not in P_n), so a plane that
  *   also picks up a few points of unlabelled clutter is not penalised for them.
  * - With tolerance T in (0.5, 1], in this order, each region taking part in at most one
  *   classification (a region already used is skipped by the later steps):
  *   1. correct detection: the pair (m, n) with O_mn >= T P_m and O_mn >= T P_n (one-to-one; for
  *      T > 0.5 no region can have two such partners, so no tie can arise);
  *   2. over-segmentation: ground-truth region m and the set of at least two unused detected regions
  *      n_i with O_mn_i >= T P_n_i, provided sum_i O_mn_i >= T P_m;
  *   3. under-segmentation: detected region n and the set of at least two unused ground-truth regions
  *      m_i with O_m_in >= T P_m_i, provided sum_i O_m_in >= T P_n;
  *   4. missed: every ground-truth region not used above; noise: every detected region (not don't
  *      care) not used above.
  *   Regions are visited in ascending label order. Comparisons are inclusive and tolerate rounding
  *   (an overlap of exactly T P counts).
  * - precision = correct / detected regions (don't care excluded), recall = correct / ground-truth
  *   regions, F1 = 2 P R / (P + R). A ratio with nothing in its denominator is 1 (nothing detected:
  *   no false detection; nothing to find: nothing missed), so empty against empty scores 1, and F1 is 0
  *   when P + R = 0.
  * - Mean angle: for every correct pair whose two regions both have a normal, the angle between the
  *   normals ignoring orientation (in [0, 90] deg); their mean. Hoover measures the angle between
  *   adjacent regions instead; for planes the angle to the ground truth is the more direct measure.
  *   Normals come from the caller, or from a PCA plane fit of each region's points (fitRegionNormals()).
  */
class SegComp
{
public:
  /** \brief Scoring parameters. */
  struct Params
  {
    double tolerance = 0.8;          ///< overlap tolerance T, in (0.5, 1] [fraction of a region's points]
    double dont_care_fraction = 0.5; ///< detected regions with at least this share on ground-truth -1 are
                                     ///< "don't care", in (0, 1] [fraction of the region's points]

    /** \brief \throws std::invalid_argument naming the field, its value and the valid range. */
    void validate() const;
  };

  /** \brief A normal per region label (need not be unit length; zero or non-finite means none). */
  using RegionNormals = std::map<int, Eigen::Vector3f>;

  /** \brief One correct detection. */
  struct Correct
  {
    int ground_truth = -1;                                       ///< ground-truth label
    int detected = -1;                                           ///< predicted label
    std::size_t overlap = 0;                                     ///< O_mn [points]
    double angle_deg = std::numeric_limits<double>::quiet_NaN(); ///< between the normals, NaN if unknown [deg]
  };

  /** \brief One ground-truth region split into several detected ones. */
  struct OverSegmentation
  {
    int ground_truth = -1;     ///< ground-truth label
    std::vector<int> detected; ///< predicted labels, ascending
  };

  /** \brief Several ground-truth regions merged into one detected region. */
  struct UnderSegmentation
  {
    std::vector<int> ground_truth; ///< ground-truth labels, ascending
    int detected = -1;             ///< predicted label
  };

  /** \brief The scores. Counts are the sizes of the vectors (Hoover counts over- and under-segmentation
    * by instance: one per entry of `over` and `under`).
    */
  struct Result
  {
    double tolerance = 0.8;               ///< T used
    std::size_t ground_truth_regions = 0; ///< M
    std::size_t detected_regions = 0;     ///< N, don't-care regions excluded
    std::vector<Correct> correct;
    std::vector<OverSegmentation> over;
    std::vector<UnderSegmentation> under;
    std::vector<int> missed;                                          ///< ground-truth labels
    std::vector<int> noise;                                           ///< predicted labels
    std::vector<int> dont_care;                                       ///< predicted labels
    double precision = 1.0;                                           ///< correct / detected_regions
    double recall = 1.0;                                              ///< correct / ground_truth_regions
    double f1 = 1.0;                                                  ///< harmonic mean of precision and recall
    double mean_angle_deg = std::numeric_limits<double>::quiet_NaN(); ///< NaN without angle pairs [deg]
    std::size_t angle_pairs = 0;                                      ///< correct pairs that had both normals
  };

  SegComp() = default;
  explicit SegComp(const Params& params) { setParams(params); }

  /** \brief \throws std::invalid_argument when params are invalid (see Params::validate()). */
  void setParams(const Params& params);
  const Params& getParams() const { return params_; }

  /** \brief Sets Params::tolerance. \throws std::invalid_argument outside (0.5, 1]. */
  void setTolerance(double tolerance);
  double getTolerance() const { return params_.tolerance; }

  /** \brief Scores predicted against ground_truth (no angle).
    * \throws std::invalid_argument when the two vectors differ in length.
    */
  Result compare(const std::vector<int>& predicted, const std::vector<int>& ground_truth) const;

  /** \brief As above, plus the mean angle between the normals of correct pairs. */
  Result compare(const std::vector<int>& predicted, const std::vector<int>& ground_truth,
                 const RegionNormals& predicted_normals, const RegionNormals& ground_truth_normals) const;

  /** \brief As above, with the normals fitted by PCA to each region's points of cloud.
    * \throws std::invalid_argument when cloud and the label vectors differ in length.
    */
  Result compare(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& predicted,
                 const std::vector<int>& ground_truth) const;

private:
  Params params_;
};

/** \brief Normal of the least-squares plane (PCA: eigenvector of the smallest eigenvalue of the centred
  * covariance, accumulated in double) of each region's finite points. Regions with fewer than three
  * finite points, or collinear ones, get no entry.
  * \throws std::invalid_argument when cloud and labels differ in length.
  */
SegComp::RegionNormals fitRegionNormals(const pcl::PointCloud<pcl::PointXYZ>& cloud, const std::vector<int>& labels);

/** \brief JSON of a result: counts, the region lists, precision, recall, f1, mean angle (null when none). */
nlohmann::json toJson(const SegComp::Result& result);

} // namespace roomscan
