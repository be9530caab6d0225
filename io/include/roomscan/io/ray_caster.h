// SPDX-License-Identifier: BSD-3-Clause
// Closest-hit ray casting against analytic shapes and triangles through a bounding volume hierarchy.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <vector>

namespace roomscan {

/** \brief A surface the ray caster can hit. Every shape belongs to one face (ground-truth id). */
struct Shape
{
  enum class Type : std::uint8_t
  {
    parallelogram, ///< o + a e1 + b e2, a, b in [0, 1], minus rectangular holes; both sides
    box,           ///< oriented box seen from outside; hit face = face + slab index (0..5: +x -x +y -y +z -z)
    cylinder,      ///< side of a cylinder around axis through p0 (axis unit a, length h, radius r)
    disc,          ///< disc of radius r centred at o with normal n
    triangle       ///< v0, v1, v2; both sides
  };
  Type type = Type::parallelogram;
  int face = -1; ///< face id reported for a hit (for boxes the id of the +x face; faces follow in slab order)
  Eigen::Vector3d o = Eigen::Vector3d::Zero();  ///< origin / centre / p0 / v0
  Eigen::Vector3d e1 = Eigen::Vector3d::Zero(); ///< edge 1 / box axis x * half size / cylinder axis / v1 - v0
  Eigen::Vector3d e2 = Eigen::Vector3d::Zero(); ///< edge 2 / box axis y * half size / v2 - v0
  Eigen::Vector3d e3 = Eigen::Vector3d::Zero(); ///< box axis z * half size / disc normal
  double r = 0.0;                               ///< cylinder / disc radius [m]
  double h = 0.0;                               ///< cylinder length [m]
  std::vector<Eigen::Vector4d> holes;           ///< parallelogram holes (a0, b0, a1, b1) in [0, 1] coordinates

  /** \brief Derived by RayCaster::build() (or prepare()) so that casting needs no square root:
    * parallelogram: aux[0] = e1 x e2, aux[1], aux[2] the dual vectors giving a and b; box: unit axes, half sizes.
    */
  Eigen::Vector3d aux[3] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double half[3] = {0.0, 0.0, 0.0};

  /** \brief Fills aux and half from the defining fields. */
  void prepare();
};

/** \brief Result of a ray cast. */
struct RayHit
{
  double t = std::numeric_limits<double>::infinity(); ///< distance along the unit direction [m]
  int face = -1;                                      ///< face id, -1 for no hit
};

/** \brief Closest-hit ray caster over a static set of shapes (a BVH with median splits).
  *
  * Thread safety: after build(), cast() is const and may be called from any number of threads.
  */
class RayCaster
{
public:
  /** \brief Builds the hierarchy over shapes (copied). */
  void build(std::vector<Shape> shapes);

  /** \brief Closest hit of the ray o + t d, 0 < t <= max_t (d must be unit length). */
  RayHit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
              double max_t = std::numeric_limits<double>::infinity()) const;

  /** \brief Closest hit by testing every shape (reference for tests). */
  RayHit castBruteForce(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                        double max_t = std::numeric_limits<double>::infinity()) const;

  std::size_t size() const { return shapes_.size(); }

  const std::vector<Shape>& shapes() const { return shapes_; }

private:
  struct Node
  {
    Eigen::Vector3d lo, hi; ///< bounds
    int first = 0;          ///< first shape (leaf) or right child index (inner)
    int count = 0;          ///< shapes in a leaf, 0 for inner nodes
  };
  int buildNode(int first, int count, std::vector<Eigen::Vector3d>& lo, std::vector<Eigen::Vector3d>& hi);

  std::vector<Shape> shapes_;
  std::vector<Node> nodes_;
};

/** \brief Intersects one shape (prepared: Shape::prepare(), which RayCaster::build() calls); updates hit when
  * closer than hit.t.
  */
bool intersectShape(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit);

} // namespace roomscan
