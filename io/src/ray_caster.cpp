// SPDX-License-Identifier: BSD-3-Clause
#include <roomscan/io/ray_caster.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace roomscan {

namespace {

constexpr double kEps = 1e-9;

void
shapeBounds(const Shape& s, Eigen::Vector3d& lo, Eigen::Vector3d& hi)
{
  switch (s.type) {
    case Shape::Type::parallelogram: {
      const Eigen::Vector3d c[4] = {s.o, s.o + s.e1, s.o + s.e2, s.o + s.e1 + s.e2};
      lo = hi = c[0];
      for (const auto& p : c) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      break;
    }
    case Shape::Type::box: {
      const Eigen::Vector3d ext = s.e1.cwiseAbs() + s.e2.cwiseAbs() + s.e3.cwiseAbs();
      lo = s.o - ext;
      hi = s.o + ext;
      break;
    }
    case Shape::Type::cylinder: {
      const Eigen::Vector3d p1 = s.o + s.e1 * s.h;
      lo = s.o.cwiseMin(p1) - Eigen::Vector3d::Constant(s.r);
      hi = s.o.cwiseMax(p1) + Eigen::Vector3d::Constant(s.r);
      break;
    }
    case Shape::Type::disc:
      lo = s.o - Eigen::Vector3d::Constant(s.r);
      hi = s.o + Eigen::Vector3d::Constant(s.r);
      break;
    case Shape::Type::triangle:
      lo = s.o.cwiseMin(s.o + s.e1).cwiseMin(s.o + s.e2);
      hi = s.o.cwiseMax(s.o + s.e1).cwiseMax(s.o + s.e2);
      break;
  }
  lo.array() -= 1e-9;
  hi.array() += 1e-9;
}

bool
hitAabb(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o, const Eigen::Vector3d& inv,
        double max_t, double& t_enter)
{
  double t0 = 0.0, t1 = max_t;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv[k];
    double b = (hi[k] - o[k]) * inv[k];
    if (a > b)
      std::swap(a, b);
    t0 = a > t0 ? a : t0;
    t1 = b < t1 ? b : t1;
    if (t0 > t1)
      return false;
  }
  t_enter = t0;
  return true;
}

} // namespace

void
Shape::prepare()
{
  if (type == Type::parallelogram) {
    const Eigen::Vector3d n = e1.cross(e2);
    const double nn = n.squaredNorm();
    aux[0] = n;
    aux[1] = nn > 0 ? Eigen::Vector3d(e2.cross(n) / nn) : Eigen::Vector3d::Zero();
    aux[2] = nn > 0 ? Eigen::Vector3d(n.cross(e1) / nn) : Eigen::Vector3d::Zero();
  } else if (type == Type::box) {
    const Eigen::Vector3d* axes[3] = {&e1, &e2, &e3};
    for (int k = 0; k < 3; ++k) {
      half[k] = axes[k]->norm();
      aux[k] = half[k] > 0 ? Eigen::Vector3d(*axes[k] / half[k]) : Eigen::Vector3d::Zero();
    }
  }
}

bool
intersectShape(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit)
{
  switch (s.type) {
    case Shape::Type::parallelogram: {
      const Eigen::Vector3d& n = s.aux[0]; // e1 x e2 (prepare())
      const double denom = n.dot(d);
      if (std::abs(denom) < kEps)
        return false;
      const double t = n.dot(s.o - o) / denom;
      if (t <= kEps || t >= hit.t)
        return false;
      const Eigen::Vector3d p = o + t * d - s.o;
      const double a = p.dot(s.aux[1]);
      const double b = p.dot(s.aux[2]);
      if (a < 0.0 || a > 1.0 || b < 0.0 || b > 1.0)
        return false;
      for (const auto& hole : s.holes)
        if (a > hole[0] && a < hole[2] && b > hole[1] && b < hole[3])
          return false;
      hit.t = t;
      hit.face = s.face;
      return true;
    }
    case Shape::Type::box: {
      const Eigen::Vector3d q = o - s.o;
      double t0 = -std::numeric_limits<double>::infinity(), t1 = hit.t;
      int enter = -1;
      for (int k = 0; k < 3; ++k) {
        const double half = s.half[k]; // unit axes and half sizes from prepare()
        const double ql = q.dot(s.aux[k]), dl = d.dot(s.aux[k]);
        if (std::abs(dl) < kEps) {
          if (std::abs(ql) > half)
            return false;
          continue;
        }
        double a = (-half - ql) / dl, b = (half - ql) / dl;
        const int face_a = 2 * k + 1; // entering at -half: the "-" face
        int face_enter = face_a;
        if (a > b) {
          std::swap(a, b);
          face_enter = 2 * k; // entering at +half
        }
        if (a > t0) {
          t0 = a;
          enter = face_enter;
        }
        t1 = std::min(t1, b);
        if (t0 > t1)
          return false;
      }
      if (enter < 0 || t0 <= kEps || t0 >= hit.t) // origin inside the box: boxes are seen from outside
        return false;
      hit.t = t0;
      hit.face = s.face + enter;
      return true;
    }
    case Shape::Type::cylinder: {
      const Eigen::Vector3d q = o - s.o;
      const Eigen::Vector3d qp = q - q.dot(s.e1) * s.e1;
      const Eigen::Vector3d dp = d - d.dot(s.e1) * s.e1;
      const double A = dp.squaredNorm();
      if (A < kEps)
        return false;
      const double B = 2.0 * qp.dot(dp), C = qp.squaredNorm() - s.r * s.r;
      const double disc = B * B - 4.0 * A * C;
      if (disc < 0.0)
        return false;
      const double sq = std::sqrt(disc);
      for (double t : {(-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)}) {
        if (t <= kEps || t >= hit.t)
          continue;
        const double axial = (q + t * d).dot(s.e1);
        if (axial >= 0.0 && axial <= s.h) {
          hit.t = t;
          hit.face = s.face;
          return true;
        }
      }
      return false;
    }
    case Shape::Type::disc: {
      const double denom = s.e3.dot(d);
      if (std::abs(denom) < kEps)
        return false;
      const double t = s.e3.dot(s.o - o) / denom;
      if (t <= kEps || t >= hit.t || (o + t * d - s.o).squaredNorm() > s.r * s.r)
        return false;
      hit.t = t;
      hit.face = s.face;
      return true;
    }
    case Shape::Type::triangle: {
      const Eigen::Vector3d pv = d.cross(s.e2);
      const double det = s.e1.dot(pv);
      if (std::abs(det) < 1e-14)
        return false;
      const double inv = 1.0 / det;
      const Eigen::Vector3d tv = o - s.o;
      const double a = tv.dot(pv) * inv;
      if (a < 0.0 || a > 1.0)
        return false;
      const Eigen::Vector3d qv = tv.cross(s.e1);
      const double b = d.dot(qv) * inv;
      if (b < 0.0 || a + b > 1.0)
        return false;
      const double t = s.e2.dot(qv) * inv;
      if (t <= kEps || t >= hit.t)
        return false;
      hit.t = t;
      hit.face = s.face;
      return true;
    }
  }
  return false;
}

void
RayCaster::build(std::vector<Shape> shapes)
{
  shapes_ = std::move(shapes);
  for (auto& shape : shapes_)
    shape.prepare();
  nodes_.clear();
  if (shapes_.empty())
    return;
  std::vector<Eigen::Vector3d> lo(shapes_.size()), hi(shapes_.size());
  for (std::size_t i = 0; i < shapes_.size(); ++i)
    shapeBounds(shapes_[i], lo[i], hi[i]);
  nodes_.reserve(2 * shapes_.size());
  buildNode(0, static_cast<int>(shapes_.size()), lo, hi);
}

int
RayCaster::buildNode(int first, int count, std::vector<Eigen::Vector3d>& lo, std::vector<Eigen::Vector3d>& hi)
{
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d blo = lo[first], bhi = hi[first], clo = (lo[first] + hi[first]) / 2, chi = clo;
  for (int i = first; i < first + count; ++i) {
    blo = blo.cwiseMin(lo[i]);
    bhi = bhi.cwiseMax(hi[i]);
    const Eigen::Vector3d c = (lo[i] + hi[i]) / 2;
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  nodes_[index].lo = blo;
  nodes_[index].hi = bhi;
  if (count <= 4) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  // Median split on the longest axis of the centroids: sort a permutation, then apply it to all arrays.
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), first);
  const int half = count / 2;
  std::nth_element(order.begin(), order.begin() + half, order.end(),
                   [&](int a, int b) { return lo[a][axis] + hi[a][axis] < lo[b][axis] + hi[b][axis]; });
  std::vector<Shape> s(count);
  std::vector<Eigen::Vector3d> l(count), h(count);
  for (int i = 0; i < count; ++i) {
    s[i] = std::move(shapes_[order[i]]);
    l[i] = lo[order[i]];
    h[i] = hi[order[i]];
  }
  for (int i = 0; i < count; ++i) {
    shapes_[first + i] = std::move(s[i]);
    lo[first + i] = l[i];
    hi[first + i] = h[i];
  }
  buildNode(first, half, lo, hi);
  const int right = buildNode(first + half, count - half, lo, hi);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

RayHit
RayCaster::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t) const
{
  RayHit hit;
  hit.t = max_t;
  if (nodes_.empty())
    return RayHit{};
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    double t_enter;
    if (!hitAabb(node.lo, node.hi, o, inv, hit.t, t_enter))
      continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i)
        intersectShape(shapes_[i], o, d, hit);
      continue;
    }
    const int left = static_cast<int>(&node - nodes_.data()) + 1, right = node.first;
    double tl, tr;
    const bool hl = hitAabb(nodes_[left].lo, nodes_[left].hi, o, inv, hit.t, tl);
    const bool hr = hitAabb(nodes_[right].lo, nodes_[right].hi, o, inv, hit.t, tr);
    if (hl && hr) { // push the farther child first so the nearer one is visited first
      stack[top++] = tl < tr ? right : left;
      stack[top++] = tl < tr ? left : right;
    } else if (hl) {
      stack[top++] = left;
    } else if (hr) {
      stack[top++] = right;
    }
  }
  if (hit.face < 0)
    return RayHit{};
  return hit;
}

RayHit
RayCaster::castBruteForce(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t) const
{
  RayHit hit;
  hit.t = max_t;
  for (const auto& s : shapes_)
    intersectShape(s, o, d, hit);
  if (hit.face < 0)
    return RayHit{};
  return hit;
}

} // namespace roomscan
