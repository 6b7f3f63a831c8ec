#pragma once
// Per-face geometry and rotations shared by the vertex updates.

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "rgnf/reconstruct/poisson_reconstructor.h"
#include "rgnf/types.h"

namespace rgnf::detail {

/// Geometry of one reference face: unit normal, area, and the gradients of its three hat
/// functions, ∇φ_j = n × e_j / 2A with e_j the edge opposite corner j, counter-clockwise.
struct FaceGeometry {
  Eigen::Vector3d grad[3];
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double area = 0.0;
};

/// Fills `g` for face f; returns false (area kept, gradients zero) when the face is degenerate
/// (area <= kDegenerateRelArea · longest edge²).
inline bool face_geometry(const RowMatrixX3d& V, const RowMatrixX3i& F, Index f, FaceGeometry& g) {
  const Eigen::Vector3d p0 = V.row(F(f, 0)).transpose(), p1 = V.row(F(f, 1)).transpose(),
                        p2 = V.row(F(f, 2)).transpose();
  const Eigen::Vector3d e0 = p2 - p1, e1 = p0 - p2, e2 = p1 - p0;
  const Eigen::Vector3d N = e2.cross(-e1);
  const double twice = N.norm();
  g.area = 0.5 * twice;
  const double longest2 = std::max({e0.squaredNorm(), e1.squaredNorm(), e2.squaredNorm()});
  if (!(g.area > kDegenerateRelArea * longest2)) {
    g.grad[0].setZero();
    g.grad[1].setZero();
    g.grad[2].setZero();
    g.normal.setZero();
    return false;
  }
  g.normal = N / twice;
  g.grad[0] = g.normal.cross(e0) / twice;
  g.grad[1] = g.normal.cross(e1) / twice;
  g.grad[2] = g.normal.cross(e2) / twice;
  return true;
}

/// A unit vector perpendicular to unit n (deterministic).
inline Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& n) {
  int k = 0;
  if (std::abs(n.y()) < std::abs(n[k])) k = 1;
  if (std::abs(n.z()) < std::abs(n[k])) k = 2;
  return n.cross(Eigen::Vector3d::Unit(k)).normalized();
}

/// Unit axis of the minimal rotation taking unit n to unit m (any perpendicular axis when they are
/// parallel or antiparallel).
inline Eigen::Vector3d rotation_axis(const Eigen::Vector3d& n, const Eigen::Vector3d& m) {
  const Eigen::Vector3d v = n.cross(m);
  const double s = v.norm();
  return s > 1e-12 ? Eigen::Vector3d(v / s) : any_perpendicular(n);
}

/// The minimal rotation taking unit n to unit m (about n × m, Rodrigues); a half turn about a
/// perpendicular axis when they are antiparallel.
inline Eigen::Matrix3d minimal_rotation(const Eigen::Vector3d& n, const Eigen::Vector3d& m) {
  const double c = n.dot(m);
  if (c < -1.0 + 1e-10) {
    const Eigen::Vector3d a = any_perpendicular(n);
    return 2.0 * a * a.transpose() - Eigen::Matrix3d::Identity();
  }
  const Eigen::Vector3d v = n.cross(m);
  Eigen::Matrix3d K;
  K << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return Eigen::Matrix3d::Identity() + K + (K * K) / (1.0 + c);
}

/// The flip test: triangle (a, b, c)'s normal (b − a) × (c − a) points against n (3 doubles each).
/// count_flipped_faces and the flip repair share it, so their counts agree to the last bit.
inline bool opposes(const double* a, const double* b, const double* c, const double* n) {
  const double u0 = b[0] - a[0], u1 = b[1] - a[1], u2 = b[2] - a[2];
  const double v0 = c[0] - a[0], v1 = c[1] - a[1], v2 = c[2] - a[2];
  return (u1 * v2 - u2 * v1) * n[0] + (u2 * v0 - u0 * v2) * n[1] + (u0 * v1 - u1 * v0) * n[2] < 0.0;
}

/// vertex → incident faces (a face once per corner), CSR; built once per reconstructor when the
/// flip repair first needs it.
struct VertexFaces {
  std::vector<std::int32_t> start, faces;
  VertexFaces(const RowMatrixX3i& F, Index nv);
  template <class Fn>
  void each(Index v, Fn&& fn) const {
    for (std::int32_t k = start[v]; k < start[v + 1]; ++k) fn(static_cast<Index>(faces[static_cast<size_t>(k)]));
  }
};

/// What repair_flips needs from the reconstructor (its system's terms, not its factorisation).
struct FlipRepairProblem {
  const TriMesh& ref;
  const std::vector<char>& degenerate;       // per face
  std::function<bool(Index)> movable;        // vertex may move (referenced, not held by the caller)
  std::function<Eigen::Matrix3d(Index)> target;  // the solve's target Jacobian J*_f of face f
  std::function<Eigen::Matrix3d(Index, const Eigen::Vector3d&)> toward;  // J*_f that turns f to a normal
  std::function<const VertexFaces&()> vertex_faces;
  double poisson_scale = 0.0;                // 1 / Ā
  double smooth_scale = 0.0;                 // λ / l̄e
  double spring_weight = 0.0;                // degenerate faces' springs
  bool residual = true;                      // SmoothTerm::kResidual
};

/// Re-solves Eq. 2 on growing patches around the faces of P whose normal opposes `normals` (the
/// targets' own normals), with
/// their E_Poisson weighted up, the rest of P held (flip_repair.cpp). P is replaced only by a result
/// with fewer flipped faces.
FlipRepairInfo repair_flips(const FlipRepairProblem& problem, const Eigen::Ref<const RowMatrixX3d>& normals,
                            RowMatrixX3d& P);

}  // namespace rgnf::detail
