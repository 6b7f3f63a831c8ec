// PoissonReconstructor against Eq. 2 assembled the straightforward way: element by element from the
// paper's formulas (E_Poisson per face, E_smooth per interior edge with its 3 by 4 operator D_e),
// the degenerate faces' springs, fixed vertices, a pinned vertex per free component and the
// re-centring, solved with a sparse LDLT. The library gathers the same sums in another order, so
// the positions must agree to rounding: 1e-10 of the bounding-box diagonal.

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <gtest/gtest.h>

#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/mesh/topology.h"
#include "rgnf/random.h"
#include "rgnf/reconstruct/poisson_reconstructor.h"

namespace rgnf {
namespace {

constexpr double kAgree = 1e-10;

using Eigen::Matrix3d;
using Eigen::Vector3d;
using RowJ = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

struct RefFace {
  bool degenerate = true;
  double area = 0.0;
  Vector3d normal = Vector3d::Zero();
  Vector3d grad[3];  // ∇φ of corners 0, 1, 2
};

RefFace ref_face(const TriMesh& m, Index f) {
  RefFace g;
  Vector3d p[3];
  for (int c = 0; c < 3; ++c) p[c] = m.V.row(m.F(f, c)).transpose();
  const Vector3d N = (p[1] - p[0]).cross(p[2] - p[0]);
  g.area = 0.5 * N.norm();
  double longest2 = 0.0;
  for (int c = 0; c < 3; ++c) longest2 = std::max(longest2, (p[(c + 1) % 3] - p[c]).squaredNorm());
  g.degenerate = !(g.area > kDegenerateRelArea * longest2);
  for (int c = 0; c < 3; ++c) g.grad[c].setZero();
  if (g.degenerate) return g;
  g.normal = N.normalized();
  for (int c = 0; c < 3; ++c) g.grad[c] = g.normal.cross(p[(c + 2) % 3] - p[(c + 1) % 3]) / (2.0 * g.area);
  return g;
}

/// The rotation about the edge (a, b) that takes f_j's plane onto f_i's with f_j's far corner on
/// the other side of the edge (of the two rotations onto the plane, the unfolding one).
Matrix3d unfold(const Vector3d& a, const Vector3d& b, const Vector3d& qi, const Vector3d& qj, const Vector3d& ni,
                const Vector3d& nj) {
  const Vector3d u = (b - a).normalized();
  const Vector3d hi = ((qi - a) - (qi - a).dot(u) * u).normalized();
  const Vector3d hj = ((qj - a) - (qj - a).dot(u) * u).normalized();
  Matrix3d best = Matrix3d::Identity();
  double best_side = 2.0;
  for (double sign : {1.0, -1.0}) {
    const Vector3d target = sign * ni;
    const double angle = std::atan2(u.dot(nj.cross(target)), nj.dot(target));
    const Matrix3d R = Eigen::AngleAxisd(angle, u).toRotationMatrix();
    const double side = hi.dot(R * hj);
    if (side < best_side) {
      best_side = side;
      best = R;
    }
  }
  return best;
}

/// Positions minimising Eq. 2 for targets T (#F by 9), assembled and solved directly.
RowMatrixX3d reference_solve(const TriMesh& m, const ReconstructParams& p, const FaceGradients& T,
                             const std::vector<Index>& fixed, const RowMatrixX3d& fixed_pos) {
  const Index nv = m.num_vertices(), nf = m.num_faces();
  const double abar = mean_face_area(m), lbar = mean_edge_length(m);
  std::vector<RefFace> face(static_cast<size_t>(nf));
  for (Index f = 0; f < nf; ++f) face[f] = ref_face(m, f);
  std::map<std::pair<Index, Index>, double> H;  // full symmetric matrix
  RowMatrixX3d B = RowMatrixX3d::Zero(nv, 3);
  auto Tf = [&](Index f) { return RowJ(Eigen::Map<const RowJ>(T.row(f).data())); };

  for (Index f = 0; f < nf; ++f) {  // E_Poisson / Ā
    if (face[f].degenerate) continue;
    const double w = face[f].area / abar;
    for (int s = 0; s < 3; ++s) {
      for (int t = 0; t < 3; ++t) H[{m.F(f, s), m.F(f, t)}] += w * face[f].grad[s].dot(face[f].grad[t]);
      B.row(m.F(f, s)) += w * (Tf(f) * face[f].grad[s]).transpose();
    }
  }
  if (p.lambda > 0.0) {  // λ E_smooth / l̄e
    const MeshTopology topo = MeshTopology::build(m.F, nv);
    for (Index e = 0; e < topo.num_edges(); ++e) {
      if (topo.edge_valence(e) != 2) continue;
      const Index i = topo.edge_faces(e)[0], j = topo.edge_faces(e)[1];
      if (i == j || face[i].degenerate || face[j].degenerate) continue;
      const Index a = topo.edges()(e, 0), b = topo.edges()(e, 1);
      auto far = [&](Index f) {
        for (int c = 0; c < 3; ++c)
          if (m.F(f, c) != a && m.F(f, c) != b) return static_cast<Index>(m.F(f, c));
        return a;
      };
      const Vector3d pa = m.V.row(a).transpose(), pb = m.V.row(b).transpose();
      const Matrix3d R = unfold(pa, pb, m.V.row(far(i)).transpose(), m.V.row(far(j)).transpose(), face[i].normal,
                                face[j].normal);
      const double c = p.lambda / lbar * (pb - pa).norm();
      std::vector<Index> local;  // D's columns
      auto column = [&](Index v) {
        const auto it = std::find(local.begin(), local.end(), v);
        if (it != local.end()) return static_cast<int>(it - local.begin());
        local.push_back(v);
        return static_cast<int>(local.size()) - 1;
      };
      Eigen::Matrix<double, 3, 4> D = Eigen::Matrix<double, 3, 4>::Zero();
      for (int k = 0; k < 3; ++k) D.col(column(m.F(i, k))) += face[i].grad[k];
      for (int k = 0; k < 3; ++k) D.col(column(m.F(j, k))) -= R * face[j].grad[k];
      const Eigen::Matrix<double, 4, 4> K = c * D.transpose() * D;
      for (size_t s = 0; s < local.size(); ++s)
        for (size_t t = 0; t < local.size(); ++t) H[{local[s], local[t]}] += K(s, t);
      if (p.smooth_term == SmoothTerm::kResidual) {
        const Matrix3d tau = Tf(i).transpose() - R * Tf(j).transpose();  // column k: τ_k
        const Eigen::Matrix<double, 4, 3> C = c * D.transpose() * tau;
        for (size_t s = 0; s < local.size(); ++s) B.row(local[s]) += C.row(s);
      }
    }
  }
  const double spring = kDegenerateSpring / (lbar * lbar);  // degenerate faces keep their edge vectors
  for (Index f = 0; f < nf; ++f) {
    if (!face[f].degenerate) continue;
    for (int k = 0; k < 3; ++k) {
      const Index u = m.F(f, k), v = m.F(f, (k + 1) % 3);
      if (u == v) continue;
      H[{u, u}] += spring;
      H[{v, v}] += spring;
      H[{u, v}] -= spring;
      H[{v, u}] -= spring;
      B.row(u) += spring * (m.V.row(u) - m.V.row(v));
      B.row(v) -= spring * (m.V.row(u) - m.V.row(v));
    }
  }

  // Components (faces sharing a vertex); free ones pin their last vertex here (the library pins its first).
  std::vector<Index> parent(static_cast<size_t>(nv));
  std::iota(parent.begin(), parent.end(), Index{0});
  auto find = [&](Index x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<char> referenced(static_cast<size_t>(nv), 0);
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      referenced[m.F(f, k)] = 1;
      const Index x = find(m.F(f, 0)), y = find(m.F(f, k));
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    }
  std::vector<char> is_fixed(static_cast<size_t>(nv), 0), held(static_cast<size_t>(nv), 0);
  RowMatrixX3d X = m.V;  // known values: reference positions for pinned and isolated vertices
  for (size_t s = 0; s < fixed.size(); ++s) {
    is_fixed[fixed[s]] = 1;
    X.row(fixed[s]) = fixed_pos.row(static_cast<Index>(s));
    held[find(fixed[s])] = 1;
  }
  std::vector<Index> pinned(static_cast<size_t>(nv), -1);
  for (Index v = 0; v < nv; ++v)
    if (referenced[v] && !is_fixed[v] && !held[find(v)]) pinned[find(v)] = v;
  std::vector<Index> unknown(static_cast<size_t>(nv), -1);
  Index n = 0;
  for (Index v = 0; v < nv; ++v)
    if (referenced[v] && !is_fixed[v] && pinned[find(v)] != v) unknown[v] = n++;

  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, 3);
  for (Index v = 0; v < nv; ++v)
    if (unknown[v] >= 0) b.row(unknown[v]) = B.row(v);
  for (const auto& [key, value] : H) {
    const auto [r, c] = key;
    if (unknown[r] < 0) continue;
    if (unknown[c] >= 0) entries.emplace_back(unknown[r], unknown[c], value);
    else b.row(unknown[r]) -= value * X.row(c);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::MatrixXd x = ldlt.solve(b);
  for (Index v = 0; v < nv; ++v)
    if (unknown[v] >= 0) X.row(v) = x.row(unknown[v]);

  // Free components keep their reference centroid.
  std::map<Index, std::pair<Eigen::RowVector3d, Index>> shift;
  for (Index v = 0; v < nv; ++v) {
    if (!referenced[v] || held[find(v)]) continue;
    auto& [sum, count] = shift.try_emplace(find(v), Eigen::RowVector3d::Zero(), 0).first->second;
    sum += m.V.row(v) - X.row(v);
    ++count;
  }
  for (Index v = 0; v < nv; ++v)
    if (referenced[v] && !held[find(v)]) X.row(v) += shift[find(v)].first / static_cast<double>(shift[find(v)].second);
  return X;
}

double rel_diff(const RowMatrixX3d& a, const RowMatrixX3d& b, const TriMesh& m) {
  return (a - b).cwiseAbs().maxCoeff() / bounding_box(m.V).diagonal();
}

TriMesh concat(const std::vector<std::pair<TriMesh, Eigen::RowVector3d>>& parts) {
  TriMesh m;
  Index nv = 0, nf = 0;
  for (const auto& [part, shift] : parts) {
    nv += part.num_vertices();
    nf += part.num_faces();
  }
  m.V.resize(nv, 3);
  m.F.resize(nf, 3);
  nv = nf = 0;
  for (const auto& [part, shift] : parts) {
    m.V.middleRows(nv, part.num_vertices()) = part.V.rowwise() + shift;
    m.F.middleRows(nf, part.num_faces()) = part.F.array() + static_cast<std::int32_t>(nv);
    nv += part.num_vertices();
    nf += part.num_faces();
  }
  return m;
}

TriMesh bumped(TriMesh m, double amplitude) {
  for (Index v = 0; v < m.V.rows(); ++v) {
    const Eigen::RowVector3d q = m.V.row(v);
    m.V.row(v) += amplitude * std::sin(5.0 * q.x() + 1.0) * std::cos(4.0 * q.y()) * std::sin(3.0 * q.z() + 2.0) *
                  q.normalized();
  }
  return m;
}

/// Many cases in one mesh: a bumpy closed sphere; an open bumpy sheet with one face flipped
/// (inconsistent orientation) and three faces on one edge (non-manifold); a tetrahedron (valence-3
/// vertices: E_smooth's wing pairs coincide with edges); a two-sided triangle (both faces on the
/// same corners); a zero-area sliver, a face with a repeated corner, a vertex held only by a
/// degenerate face; and an unreferenced vertex.
TriMesh hard_mesh() {
  TriMesh sheet = grid_plane(6);
  for (Index v = 0; v < sheet.V.rows(); ++v) sheet.V(v, 2) = 0.15 * std::sin(3.0 * sheet.V(v, 0)) * std::cos(2.0 * sheet.V(v, 1));
  std::swap(sheet.F(7, 1), sheet.F(7, 2));
  TriMesh tet;
  tet.V.resize(4, 3);
  tet.V << 0, 0, 0, 1, 0.1, 0, 0.2, 1, 0.1, 0.3, 0.2, 0.9;
  tet.F.resize(4, 3);
  tet.F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2;
  TriMesh twosided;
  twosided.V.resize(3, 3);
  twosided.V << 0, 0, 0, 1, 0, 0.2, 0.3, 1, 0;
  twosided.F.resize(2, 3);
  twosided.F << 0, 1, 2, 0, 2, 1;
  TriMesh m = concat({{bumped(icosphere(2), 0.08), Eigen::RowVector3d(0, 0, 0)},
                      {sheet, Eigen::RowVector3d(3, 0, 0)},
                      {tet, Eigen::RowVector3d(0, 3, 0)},
                      {twosided, Eigen::RowVector3d(3, 3, 0)}});
  const Index nv = m.num_vertices(), nf = m.num_faces();
  const Index s0 = bumped(icosphere(2), 0.08).num_vertices();  // the sheet's first vertex
  const Index sf = icosphere(2).num_faces();                     // the sheet's first face
  m.V.conservativeResize(nv + 4, 3);
  m.V.row(nv) = 0.5 * (m.V.row(m.F(sf, 0)) + m.V.row(m.F(sf, 1)));          // on an edge: sliver
  m.V.row(nv + 1) = 2.0 * m.V.row(m.F(sf + 3, 1)) - m.V.row(m.F(sf + 3, 0));  // held by the sliver only
  m.V.row(nv + 2) = m.V.row(s0 + 9) + Eigen::RowVector3d(0.05, 0.02, 0.3);     // third face on an edge
  m.V.row(nv + 3) = Eigen::RowVector3d(9, 9, 9);                              // unreferenced
  m.F.conservativeResize(nf + 4, 3);
  m.F.row(nf) << m.F(sf, 0), static_cast<std::int32_t>(nv), m.F(sf, 1);
  m.F.row(nf + 1) << m.F(sf + 5, 0), m.F(sf + 5, 0), m.F(sf + 5, 1);
  m.F.row(nf + 2) << m.F(sf + 3, 0), m.F(sf + 3, 1), static_cast<std::int32_t>(nv + 1);
  m.F.row(nf + 3) << m.F(sf + 10, 0), m.F(sf + 10, 1), static_cast<std::int32_t>(nv + 2);
  return m;
}

RowMatrixX3d perturbed(const TriMesh& m, double amount, std::uint64_t seed) {
  Rng rng(seed);
  RowMatrixX3d N = face_normals(m);
  for (Index f = 0; f < N.rows(); ++f) {
    const Eigen::RowVector3d r(rng.normal(), rng.normal(), rng.normal());
    if (N.row(f).squaredNorm() > 0.0) N.row(f) = (N.row(f) + amount * r).normalized();
  }
  return N;
}

FaceGradients random_gradients(Index nf, std::uint64_t seed) {
  Rng rng(seed);
  FaceGradients G(nf, 9);
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 9; ++k) G(f, k) = (k % 4 == 0 ? 1.0 : 0.0) + 0.4 * rng.normal();
  return G;
}

TEST(PoissonReconstructorReference, HardMeshCasesAgreeWithTheDirectAssembly) {
  const TriMesh m = hard_mesh();
  {
    const PoissonReconstructor probe(m);
    ASSERT_EQ(probe.info().degenerate_faces, 2 + 1);  // the two-sided pair is not degenerate
    ASSERT_EQ(probe.info().nonmanifold_edges, 2);  // the sliver's edge and the third face's
    ASSERT_EQ(probe.info().isolated_vertices, 1);
    ASSERT_EQ(probe.info().components, 4);
  }
  // Small turns, and large ones (beyond kProject's 60°, some back-facing, some zero targets).
  const RowMatrixX3d small = perturbed(m, 0.4, 5);
  RowMatrixX3d large = perturbed(m, 2.0, 6);
  large.row(3).setZero();
  large.row(40).setZero();
  for (SmoothTerm term : {SmoothTerm::kResidual, SmoothTerm::kPaper}) {
    for (double lambda : {0.0, 0.5, 2.0}) {
      for (TargetMode mode : {TargetMode::kProject, TargetMode::kRotate}) {
        ReconstructParams p;
  p.flip_repair = false;
      p.flip_repair = false;
        p.flip_repair = false;  // Eq. 2's minimiser itself
        p.lambda = lambda;
        p.smooth_term = term;
        p.target = mode;
        const PoissonReconstructor rec(m, p);
        for (const RowMatrixX3d* N : {&small, static_cast<const RowMatrixX3d*>(&large)}) {
          const RowMatrixX3d X = rec.solve(*N);
          const RowMatrixX3d R = reference_solve(m, p, rec.target_gradients(*N), {}, RowMatrixX3d());
          EXPECT_LT(rel_diff(X, R, m), kAgree)
              << to_string(term) << ", lambda " << lambda << ", " << to_string(mode) << (N == &small ? ", small" : ", large");
        }
      }
    }
  }
}

TEST(PoissonReconstructorReference, ArbitraryGradientsAndFixedVerticesAgree) {
  const TriMesh m = hard_mesh();
  const FaceGradients G = random_gradients(m.num_faces(), 9);
  // Fixed: a few sphere vertices (that component is held, not re-centred) and one tetrahedron corner.
  const Index s0 = bumped(icosphere(2), 0.08).num_vertices();
  const std::vector<Index> fixed = {0, 5, 17, s0 + 36 + 1};
  RowMatrixX3d moved(static_cast<Index>(fixed.size()), 3);
  for (size_t k = 0; k < fixed.size(); ++k) moved.row(static_cast<Index>(k)) = m.V.row(fixed[k]) + Eigen::RowVector3d(0.1, -0.2, 0.05 * k);
  for (SmoothTerm term : {SmoothTerm::kResidual, SmoothTerm::kPaper}) {
    for (double lambda : {0.0, 0.5}) {
      ReconstructParams p;
  p.flip_repair = false;
      p.flip_repair = false;
      p.lambda = lambda;
      p.smooth_term = term;
      const PoissonReconstructor rec(m, p, fixed);
      ASSERT_EQ(rec.fixed_vertices(), fixed);
      EXPECT_LT(rel_diff(rec.solve_gradients(G, moved), reference_solve(m, p, G, fixed, moved), m), kAgree)
          << to_string(term) << ", lambda " << lambda;
      const FaceGradients own = rec.reference_gradients();
      EXPECT_LT(rel_diff(rec.solve_gradients(own), reference_solve(m, p, own, fixed, rec.reference().V(fixed, Eigen::all)), m),
                kAgree);
    }
  }
}

// A larger closed mesh, so the assembly's parallel tasks split the work.
TEST(PoissonReconstructorReference, LargerMeshAgrees) {
  const TriMesh m = bumped(icosphere(4), 0.03);
  const RowMatrixX3d N = perturbed(m, 0.3, 11);
  ReconstructParams p;
  p.flip_repair = false;
  const PoissonReconstructor rec(m, p);
  EXPECT_LT(rel_diff(rec.solve(N), reference_solve(m, p, rec.target_gradients(N), {}, RowMatrixX3d()), m), kAgree);
}

}  // namespace
}  // namespace rgnf
