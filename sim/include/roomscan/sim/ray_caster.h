// SPDX-License-Identifier: BSD-3-Clause
// Closest-hit ray casting against analytic shapes and triangles through a bounding volume hierarchy.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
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
  int shape = -1; ///< index of the hit shape in RayCaster::shapes() (build order), -1 for no hit
};

/** \brief Closest-hit ray caster over a static set of shapes.
  *
  * Two bounding volume hierarchies, one over the analytic shapes and one over the triangles, built with the
  * binned surface area heuristic (Wald 2007, "On fast construction of SAH-based bounding volume hierarchies")
  * and collapsed to wide nodes whose children are tested together in SIMD, with float bounds rounded outwards
  * (one node = four cache lines). Over the triangles a node has up to 8 children, and which binary nodes become
  * nodes is chosen for the least summed node area (after Ylitie 2017, "Efficient incoherent ray traversal on
  * GPUs through compressed wide BVHs"); over the analytic shapes up to 4, collapsed greedily, widest first.
  * Traversal visits the children nearest first and skips everything beyond the closest hit so far. The node
  * test is conservative (the ray origin is widened by one float ulp and the far distance by a bound on the
  * float rounding, after Ize 2013, "Robust BVH ray traversal"), so the hierarchy never loses a hit; every shape
  * test and the returned distance are computed in double exactly as intersectShape() does.
  * (A ray with a non-finite origin or a direction without a component of at least 1e-30 is cast by brute force.)
  *
  * The result does not depend on the hierarchy: of several shapes hit at exactly the same distance the one with
  * the lowest index in shapes() wins, as in castBruteForce().
  *
  * Thread safety: after build(), cast() is const and may be called from any number of threads.
  */
class RayCaster
{
public:
  /** \brief Builds the hierarchies over shapes (copied; shapes() keeps their order). */
  void build(std::vector<Shape> shapes);

  /** \brief Closest hit of the ray o + t d, 0 < t < max_t (d must be unit length).
    * \param[in] hint index of a shape the ray probably hits (e.g. the previous ray's RayHit::shape), tested first
    * so that the traversal can skip more nodes; -1 for none. The result is the same with or without it.
    */
  RayHit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
              double max_t = std::numeric_limits<double>::infinity(), int hint = -1) const;

  /** \brief Closest hit by testing every shape (reference for tests). */
  RayHit castBruteForce(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                        double max_t = std::numeric_limits<double>::infinity()) const;

  std::size_t size() const { return shapes_.size(); }

  const std::vector<Shape>& shapes() const { return shapes_; }

  /** \brief Nodes of both hierarchies (for tests and benchmarks). */
  std::size_t nodeCount() const { return prim_bvh_.nodes.size() + tri_bvh_.nodes.size(); }

  /** \brief Levels of the deeper hierarchy (0 when empty). */
  int depth() const { return std::max(prim_bvh_.depth, tri_bvh_.depth); }

private:
  /** \brief An 8-wide node, 256 bytes (four cache lines): the bounds of its children as rows lo x, lo y, lo z,
    * hi x, hi y, hi z of 8 floats each (rounded outwards; empty slots inverted: lo = +inf, hi = -inf), per child the
    * node index (count 0) or the first item of a leaf of count items (in the triangle hierarchy: the first
    * TriangleGroup of a leaf of count groups).
    */
  struct alignas(64) Node
  {
    float bounds[6][8];
    std::uint32_t child[8];
    std::uint32_t count[8];
  };
  /** \brief nodes[0] is the root; empty when there are no items. */
  struct Bvh
  {
    std::vector<Node> nodes;
    int depth = 0;
  };
  /** \brief Up to 4 triangles of one leaf, tested together: per coordinate (x, y, z) the 4 lanes of vertex,
    * edge 1 and edge 2, then face ids and indices in shapes_; 320 bytes (five cache lines). Unused lanes are
    * zero triangles (determinant 0: never hit).
    */
  struct alignas(64) TriangleGroup
  {
    double o[3][4], e1[3][4], e2[3][4];
    int face[4];
    int index[4];
  };
  struct RayData;

  /** \brief hitTriangle() on the lanes of a group at once (the same double operations per lane). */
  static bool hitGroup(const TriangleGroup& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit);

  static void buildBvh(Bvh& bvh, std::vector<int>& order, const std::vector<Eigen::Vector3d>& lo,
                       const std::vector<Eigen::Vector3d>& hi, int max_leaf, double traversal_cost, int width);
  /** \brief Closest hit in one hierarchy of nodes with at most kLanes (4 or 8) children: leaf(first, count)
    * tests a leaf and returns whether hit changed; prefetch(first, count) fetches a leaf's items into the cache
    * (nullptr: no prefetching at all).
    */
  template<int kLanes, class LeafTest, class LeafPrefetch>
  static void traverse(const Bvh& bvh, const RayData& ray, RayHit& hit, LeafTest&& leaf, LeafPrefetch&& prefetch);

  std::vector<Shape> shapes_;
  std::vector<Shape> prims_;              ///< analytic shapes in hierarchy order
  std::vector<int> prim_index_;           ///< their index in shapes_
  std::vector<TriangleGroup> tri_groups_; ///< triangles in hierarchy order, a leaf = consecutive groups
  Bvh prim_bvh_, tri_bvh_;
};

/** \brief Intersects one shape (prepared: Shape::prepare(), which RayCaster::build() calls); updates hit.t and
  * hit.face when closer than hit.t (hit.shape is left alone).
  */
bool intersectShape(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit);

} // namespace roomscan
