// SPDX-License-Identifier: BSD-3-Clause
// The cylinder stages' own numerics: the smallest eigenvector of the image normals against Eigen's solver.
#include "cylinders/stages.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace {

/** A covariance with eigenvalues l1 <= l2 <= l3 about a random orthonormal basis; its first column is the truth. */
Eigen::Matrix3d
covarianceOf(double l1, double l2, double l3, std::mt19937_64& rng, Eigen::Vector3d& smallest)
{
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  const Eigen::Matrix3d R = q.toRotationMatrix();
  smallest = R.col(0);
  return R * Eigen::Vector3d(l1, l2, l3).asDiagonal() * R.transpose();
}

double
angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3d& b)
{
  return std::acos(std::min(1.0, std::abs(a.cast<double>().normalized().dot(b)))) * 180.0 / M_PI;
}

} // namespace

TEST(CylinderStages, SmallestEigenvectorMatchesTheTrueOneOfPatchesFlatOrRound)
{
  std::mt19937_64 rng(5);
  // Noise across a 6 cm patch (1 and 3 cm), a patch bent round a 5 cm bin, and a nearly isotropic blob.
  const struct
  {
    double l1, l2, l3, tolerance_deg;
  } cases[] = {
    {1e-4, 9e-4, 1e-3, 0.01}, {9e-4, 9e-4 * 2, 1e-3 * 2, 0.1}, {3e-4, 1.2e-3, 1.5e-3, 0.01}, {1e-3, 1.6e-3, 2e-3, 1.0}};
  for (const auto& c : cases)
    for (int k = 0; k < 200; ++k) {
      Eigen::Vector3d truth;
      const Eigen::Matrix3d cov = covarianceOf(c.l1, c.l2, c.l3, rng, truth);
      const Eigen::Vector3f n = roomscan::cylinders::smallestEigenvector(cov);
      ASSERT_NEAR(n.norm(), 1.0f, 1e-5f);
      ASSERT_LE(angleDeg(n, truth), c.tolerance_deg) << "eigenvalues " << c.l1 << " " << c.l2 << " " << c.l3;
    }
}

TEST(CylinderStages, SmallestEigenvectorOfALineOrAPointIsStillAUnitVector)
{
  // Points along a line: two eigenvalues vanish with the adjugate; the normal is then any vector across the line.
  std::mt19937_64 rng(6);
  Eigen::Vector3d unused;
  const Eigen::Matrix3d line = covarianceOf(0.0, 0.0, 1e-3, rng, unused);
  const Eigen::Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(line).eigenvectors().col(2);
  const Eigen::Vector3f n = roomscan::cylinders::smallestEigenvector(line);
  EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
  EXPECT_LT(std::abs(n.cast<double>().dot(axis)), 1e-6) << "the normal of a line is across it";
  EXPECT_TRUE(roomscan::cylinders::smallestEigenvector(Eigen::Matrix3d::Zero()).allFinite());
}
