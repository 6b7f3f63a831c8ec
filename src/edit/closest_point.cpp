#include "edit/closest_point.h"

#include <algorithm>
#include <limits>

namespace rgnf::detail {

ClosestPoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c) {
  ClosestPoint r;
  auto done = [&](double u, double v, double w) {
    r.bary = Eigen::Vector3d(u, v, w);
    r.point = u * a + v * b + w * c;
    r.distance2 = (p - r.point).squaredNorm();
    return r;
  };
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return done(1, 0, 0);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return done(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return done(1 - v, v, 0);
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return done(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return done(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return done(0, 1 - w, w);
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) return done(1, 0, 0);  // degenerate triangle: its first corner
  const double v = vb / sum, w = vc / sum;
  return done(1 - v - w, v, w);
}

TriangleTree::TriangleTree(const RowMatrixX3d& V, const RowMatrixX3i& F) : V_(V), F_(F) {
  const Index nf = F.rows();
  order_.resize(static_cast<size_t>(nf));
  std::vector<Eigen::Vector3d> centroids(static_cast<size_t>(nf));
  for (Index f = 0; f < nf; ++f) {
    order_[f] = static_cast<std::int32_t>(f);
    centroids[f] = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  }
  nodes_.reserve(static_cast<size_t>(2 * nf / 4 + 2));
  if (nf > 0) build(0, static_cast<std::int32_t>(nf), centroids);
}

std::int32_t TriangleTree::build(std::int32_t begin, std::int32_t end, std::vector<Eigen::Vector3d>& centroids) {
  constexpr std::int32_t kLeaf = 4;
  const std::int32_t id = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Eigen::Vector3d clo = lo, chi = hi;
  for (std::int32_t k = begin; k < end; ++k) {
    const std::int32_t f = order_[k];
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d q = V_.row(F_(f, c)).transpose();
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    clo = clo.cwiseMin(centroids[f]);
    chi = chi.cwiseMax(centroids[f]);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= kLeaf) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  const Eigen::Vector3d extent = chi - clo;
  if (extent[1] > extent[axis]) axis = 1;
  if (extent[2] > extent[axis]) axis = 2;
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::int32_t x, std::int32_t y) { return centroids[x][axis] < centroids[y][axis]; });
  const std::int32_t left = build(begin, mid, centroids);
  const std::int32_t right = build(mid, end, centroids);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

namespace {
double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}
}  // namespace

ClosestPoint TriangleTree::closest(const Eigen::Vector3d& p) const {
  ClosestPoint best;
  best.distance2 = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (box_distance2(p, n.lo, n.hi) >= best.distance2) continue;
    if (n.left < 0) {
      for (std::int32_t k = n.begin; k < n.end; ++k) {
        const std::int32_t f = order_[k];
        ClosestPoint c = closest_on_triangle(p, V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
                                             V_.row(F_(f, 2)).transpose());
        if (c.distance2 < best.distance2) {
          c.face = f;
          best = c;
        }
      }
      continue;
    }
    // Nearer child last, so it is popped first.
    const double dl = box_distance2(p, nodes_[n.left].lo, nodes_[n.left].hi);
    const double dr = box_distance2(p, nodes_[n.right].lo, nodes_[n.right].hi);
    if (dl < dr) {
      stack[top++] = n.right;
      stack[top++] = n.left;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return best;
}

}  // namespace rgnf::detail
