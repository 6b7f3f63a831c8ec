#pragma once
// Closest points on a triangle mesh: an axis-aligned bounding-box tree over the faces (median
// splits across the longest side), queried depth-first with pruning by box distance. Used by
// coating transfer between meshes of different connectivity.

#include <cstdint>
#include <vector>

#include "rgnf/types.h"

namespace rgnf::detail {

struct ClosestPoint {
  Index face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();  // weights of the face's corners F(face, 0..2)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance2 = 0.0;
};

/// Closest point to p on triangle (a, b, c), with barycentric weights (Ericson, Real-Time
/// Collision Detection, 5.1.5: Voronoi regions of the vertices, edges and face).
ClosestPoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& c);

class TriangleTree {
 public:
  /// Keeps references to V and F: they must outlive the tree.
  TriangleTree(const RowMatrixX3d& V, const RowMatrixX3i& F);
  /// The closest point of the mesh to p. O(log #F) typically.
  ClosestPoint closest(const Eigen::Vector3d& p) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    std::int32_t left = -1, right = -1;  // children, or -1 for a leaf
    std::int32_t begin = 0, end = 0;     // faces order_[begin, end) of a leaf
  };
  std::int32_t build(std::int32_t begin, std::int32_t end, std::vector<Eigen::Vector3d>& centroids);
  const RowMatrixX3d& V_;
  const RowMatrixX3i& F_;
  std::vector<std::int32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace rgnf::detail
