// Local repair of flipped faces after the global solve of Eq. 2 (see detail.h, repair_flips).
//
// Eq. 2 is a least-squares compromise: where the targets of neighbouring faces do not fit together
// (thin parts, folds the filter does not agree with), a small face can come out turned over. The
// repair re-solves Eq. 2 on a small patch around the flipped faces, everything outside held where the
// global solve put it, with those faces' E_Poisson weighted up towards a triangle turned halfway
// between their target and their neighbours (in the limit a face is a copy of that triangle, facing
// within 90° of its target). Faces that flip in turn join the set; the patch grows each round.
// Assembled term by term (the patch is a few hundred faces), in the same form as
// PoissonReconstructor's matrix (with weight 1 it reproduces the global solution to 1e-14).

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <unordered_map>
#include <vector>

#include <Eigen/SparseCholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "reconstruct/detail.h"

namespace rgnf::detail {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// The count does not fall monotonically (a heavier face can fold its neighbours until the patch
// has grown around them), so every round runs and the best result is kept.
constexpr int kMaxRounds = 12;
// More flipped faces than this (0.2% of the faces, at least 64) are not the update's folds but the
// input's (a decimated scan folded onto itself): repairing them would move much of the mesh.
constexpr Index kMinLimit = 64;
constexpr Index kLimitFraction = 500;
constexpr double kWeightGrowth = 3.0;  // a flipped face's E_Poisson weight: 3, 9, 27, ... by round

Vector3d point(const RowMatrixX3d& V, Index v) { return V.row(v).transpose(); }

/// (b − a) × (c − a) · n < 0, on raw rows: this runs over every face after every solve.
bool is_flipped(const RowMatrixX3d& P, const RowMatrixX3i& F, const Eigen::Ref<const RowMatrixX3d>& normals, Index f) {
  const double* a = P.data() + 3 * static_cast<std::ptrdiff_t>(F(f, 0));
  const double* b = P.data() + 3 * static_cast<std::ptrdiff_t>(F(f, 1));
  const double* c = P.data() + 3 * static_cast<std::ptrdiff_t>(F(f, 2));
  const double u0 = b[0] - a[0], u1 = b[1] - a[1], u2 = b[2] - a[2];
  const double v0 = c[0] - a[0], v1 = c[1] - a[1], v2 = c[2] - a[2];
  return (u1 * v2 - u2 * v1) * normals(f, 0) + (u2 * v0 - u0 * v2) * normals(f, 1) + (u0 * v1 - u1 * v0) * normals(f, 2) <
         0.0;
}

/// The one other face on edge (a, b) of face f if the edge is manifold, else -1.
Index face_across(const VertexFaces& vf, const RowMatrixX3i& F, Index f, Index a, Index b) {
  Index other = -1, count = 0;
  vf.each(a, [&](Index g) {
    if (g == f || g == other) return;
    for (int k = 0; k < 3; ++k)
      if (F(g, k) == b) {
        other = g;
        ++count;
        return;
      }
  });
  return count == 1 ? other : -1;
}

/// Rotation about the shared edge (a, b) taking face j's plane to face i's with j's far corner qj
/// on the other side of the edge from i's far corner qi: R_ij of E_smooth (the unfolding).
Matrix3d unfold(const Vector3d& a, const Vector3d& b, const Vector3d& qi, const Vector3d& qj) {
  const Vector3d u = (b - a).normalized();
  const Vector3d hi = ((qi - a) - (qi - a).dot(u) * u).normalized();
  const Vector3d hj = ((qj - a) - (qj - a).dot(u) * u).normalized();
  Matrix3d from, to;  // right-handed frames: (u, hj, u × hj) → (u, −hi, −u × hi)
  from << u, hj, u.cross(hj);
  to << u, -hi, -u.cross(hi);
  return to * from.transpose();
}

}  // namespace

VertexFaces::VertexFaces(const RowMatrixX3i& F, Index nv) : start(static_cast<size_t>(nv) + 1, 0) {
  for (Index i = 0; i < F.size(); ++i) ++start[static_cast<size_t>(F.data()[i]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  faces.resize(static_cast<size_t>(F.size()));
  std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
  for (Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) faces[static_cast<size_t>(fill[F(f, k)]++)] = static_cast<std::int32_t>(f);
}

FlipRepairInfo repair_flips(const FlipRepairProblem& pb, const Eigen::Ref<const RowMatrixX3d>& normals,
                            RowMatrixX3d& P) {
  const RowMatrixX3d& V = pb.ref.V;
  const RowMatrixX3i& F = pb.ref.F;
  const Index nv = V.rows(), nf = F.rows();
  FlipRepairInfo res;
  res.limit = std::max<Index>(kMinLimit, nf / kLimitFraction);
  // Flip state per face: one parallel count, then the list only if there is one.
  std::vector<char> flip(static_cast<size_t>(nf), 0);
  res.before = tbb::parallel_reduce(
      tbb::blocked_range<Index>(0, nf, 8192), Index{0},
      [&](const tbb::blocked_range<Index>& r, Index n) {
        for (Index f = r.begin(); f != r.end(); ++f) n += flip[f] = is_flipped(P, F, normals, f);
        return n;
      },
      std::plus<>());
  res.after = res.before;
  if (res.before == 0 || res.before > res.limit) return res;
  std::vector<Index> flipped;
  for (Index f = 0; f < nf; ++f)
    if (flip[f]) flipped.push_back(f);

  const VertexFaces& vf = pb.vertex_faces();
  // Everything else is per face or vertex of the patches (a few thousand at most): keyed.
  std::unordered_map<Index, Matrix3d> target;
  std::unordered_map<Index, Vector3d> goal;   // of the heavy faces
  std::unordered_map<Index, Vector3d> moved;  // current positions of the patch vertices
  std::unordered_map<Index, Vector3d> best;   // `moved` of the result with the fewest flips
  auto target_of = [&](Index f) -> const Matrix3d& {
    auto [it, inserted] = target.try_emplace(f);
    if (inserted) it->second = pb.target(f);
    return it->second;
  };
  auto pos = [&](Index v) -> Vector3d {
    const auto it = moved.find(v);
    return it != moved.end() ? it->second : point(P, v);
  };
  auto face_normal = [&](Index f) { return Vector3d((pos(F(f, 1)) - pos(F(f, 0))).cross(pos(F(f, 2)) - pos(F(f, 0)))); };
  std::vector<char> heavy(static_cast<size_t>(nf), 0), face_seen(static_cast<size_t>(nf), 0);
  std::vector<Index> heavy_faces;
  std::vector<std::int32_t> local(static_cast<size_t>(nv), -1);
  Index count = res.before;
  double weight = 1.0;
  for (int round = 0; round < kMaxRounds && !flipped.empty(); ++round) {
    weight *= kWeightGrowth;
    for (const Index f : flipped) {
      if (!heavy[f]) heavy_faces.push_back(f);
      heavy[f] = 1;
      // Its goal: halfway between its target and its neighbours' current normals. The target itself
      // is no goal: these faces' targets turn 90-130° from their neighbours' (the filter does not
      // agree with itself across a thin part), and holding a face to it folds the neighbours.
      Vector3d nb = Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        const Index g = face_across(vf, F, f, F(f, (k + 1) % 3), F(f, (k + 2) % 3));
        if (g >= 0) nb += face_normal(g).normalized();
      }
      const Vector3d t = normals.row(f).transpose().normalized();
      Vector3d g = nb.norm() > 0 ? Vector3d(t + nb.normalized()) : t;
      if (g.dot(t) <= 0 || g.norm() < 1e-6) g = t;
      goal[f] = g.normalized();
    }
    // The patch: vertices within `rings` rings of the heavy faces, except those held by the caller.
    std::vector<Index> free_v;
    auto add_free = [&](Index v) {
      if (local[v] < 0 && pb.movable(v)) {
        local[v] = static_cast<std::int32_t>(free_v.size());
        free_v.push_back(v);
      }
    };
    for (const Index f : heavy_faces)
      for (int k = 0; k < 3; ++k) add_free(F(f, k));
    const int rings = 1 + round / 2;
    for (int ring = 0, begin = 0; ring < rings; ++ring) {
      const int end = static_cast<int>(free_v.size());
      for (int i = begin; i < end; ++i)
        vf.each(free_v[static_cast<size_t>(i)], [&](Index g) {
          for (int k = 0; k < 3; ++k) add_free(F(g, k));
        });
      begin = end;
    }
    std::vector<Index> faces;  // every face with a free corner: the only ones that can change
    for (const Index v : free_v)
      vf.each(v, [&](Index g) {
        if (!face_seen[g]) face_seen[g] = 1, faces.push_back(g);
      });

    const Index n = static_cast<Index>(free_v.size());
    std::vector<Eigen::Triplet<double>> H;
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(n, 3);
    // Adds c · (Σ_s x_{v_s} d_s − τ)² per coordinate: the columns d_s belong to vertices v_s.
    auto add_term = [&](double c, const Index* verts, const Vector3d* d, int m, const Matrix3d& tau) {
      for (int s = 0; s < m; ++s) {
        const std::int32_t ls = local[verts[s]];
        if (ls < 0) continue;
        B.row(ls) += c * (d[s].transpose() * tau);
        for (int t = 0; t < m; ++t) {
          const double h = c * d[s].dot(d[t]);
          const std::int32_t lt = local[verts[t]];
          if (lt >= 0) H.emplace_back(ls, lt, h);
          else B.row(ls) -= h * pos(verts[t]).transpose();
        }
      }
    };
    for (const Index f : faces) {
      const Index vi[3] = {F(f, 0), F(f, 1), F(f, 2)};
      FaceGeometry gi;
      if (!face_geometry(V, F, f, gi)) {  // degenerate: the springs keeping its edge vectors
        for (int k = 0; k < 3; ++k) {
          const Index uv[2] = {vi[k], vi[(k + 1) % 3]};
          if (uv[0] == uv[1]) continue;
          const Vector3d d[2] = {Vector3d::UnitX(), -Vector3d::UnitX()};
          Matrix3d tau = Matrix3d::Zero();
          tau.row(0) = (V.row(uv[0]) - V.row(uv[1]));
          add_term(pb.spring_weight, uv, d, 2, tau);
        }
        continue;
      }
      // E_Poisson: w_f Σ_k |J_f row k − J*_f row k|², τ's column k = J*_f row k.
      const double w = gi.area * pb.poisson_scale * (heavy[f] ? weight : 1.0);
      add_term(w, vi, gi.grad, 3, heavy[f] ? Matrix3d(pb.toward(f, goal.at(f)).transpose()) : Matrix3d(target_of(f).transpose()));
      if (pb.smooth_scale == 0.0) continue;
      for (int k = 0; k < 3; ++k) {  // E_smooth across the edge opposite corner k, once per edge
        const Index a = vi[(k + 1) % 3], b = vi[(k + 2) % 3];
        const Index g = face_across(vf, F, f, a, b);
        if (g < 0 || pb.degenerate[g] || (face_seen[g] && g < f)) continue;
        FaceGeometry gj;
        face_geometry(V, F, g, gj);
        int kq = 0;
        while (F(g, kq) == a || F(g, kq) == b) ++kq;
        const Index q = F(g, kq);
        const Matrix3d R = unfold(point(V, a), point(V, b), point(V, vi[k]), point(V, q));
        // D's columns over (a, b, q_i, q_j): ∇φ^i − R ∇φ^j.
        const Index verts[4] = {a, b, vi[k], q};
        Vector3d d[4] = {gi.grad[(k + 1) % 3], gi.grad[(k + 2) % 3], gi.grad[k], Vector3d::Zero()};
        for (int c = 0; c < 3; ++c) {
          const Index v = F(g, c);
          d[v == a ? 0 : v == b ? 1 : 3] -= R * gj.grad[c];
        }
        const Matrix3d tau = pb.residual ? Matrix3d(target_of(f).transpose() - R * target_of(g).transpose())
                                         : Matrix3d::Zero();
        add_term(pb.smooth_scale * (V.row(a) - V.row(b)).norm(), verts, d, 4, tau);
      }
    }
    // A patch that holds a whole component has nothing fixing its translation: a tiny pull to
    // where it is keeps the system definite without moving it measurably.
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(H.begin(), H.end());
    const double eps = 1e-10 * std::max(1e-300, A.diagonal().cwiseAbs().maxCoeff());
    for (Index i = 0; i < n; ++i) {
      A.coeffRef(i, i) += eps;
      B.row(i) += eps * pos(free_v[static_cast<size_t>(i)]).transpose();
    }
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::MatrixXd Y = ldlt.solve(B);
    if (!Y.allFinite()) break;
    for (Index i = 0; i < n; ++i) moved[free_v[static_cast<size_t>(i)]] = Y.row(i).transpose();
    for (const Index v : free_v) local[v] = -1;
    // The new flip state of the patch's faces; the list for the next round keeps the old flipped
    // faces that still are, and adds the patch's new ones.
    std::vector<Index> next;
    for (const Index f : flipped)
      if (!face_seen[f]) next.push_back(f);
    for (const Index f : faces) {
      face_seen[f] = 0;
      const bool now = face_normal(f).dot(normals.row(f).transpose()) < 0.0;
      count += static_cast<Index>(now) - static_cast<Index>(flip[f]);
      flip[f] = now;
      if (now) next.push_back(f);
    }
    flipped.swap(next);
    res.rounds = round + 1;
    res.moved_vertices = std::max(res.moved_vertices, n);
    if (count < res.after) {
      res.after = count;
      best = moved;
    }
  }
  for (const auto& [v, x] : best) P.row(v) = x.transpose();
  return res;
}

}  // namespace rgnf::detail
