#include "rgnf/reconstruct/poisson_reconstructor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>

#include <tbb/parallel_for.h>

#include "reconstruct/detail.h"
#include "rgnf/errors.h"
#include "rgnf/mesh/geometry.h"

namespace rgnf {

std::string_view to_string(UpdateMethod method) {
  switch (method) {
    case UpdateMethod::kPoisson: return "poisson";
    case UpdateMethod::kSun: return "sun";
  }
  return "?";
}

UpdateMethod parse_update_method(std::string_view name) {
  if (name == "poisson") return UpdateMethod::kPoisson;
  if (name == "sun") return UpdateMethod::kSun;
  throw InvalidInputError("parse_update_method: unknown vertex update '" + std::string(name) +
                          "' (expected poisson or sun)");
}

std::string_view to_string(TargetMode mode) {
  switch (mode) {
    case TargetMode::kRotate: return "rotate";
    case TargetMode::kProject: return "project";
  }
  return "?";
}

TargetMode parse_target_mode(std::string_view name) {
  if (name == "rotate") return TargetMode::kRotate;
  if (name == "project") return TargetMode::kProject;
  throw InvalidInputError("parse_target_mode: unknown target mode '" + std::string(name) +
                          "' (expected rotate or project)");
}

std::string_view to_string(SmoothTerm term) {
  switch (term) {
    case SmoothTerm::kPaper: return "paper";
    case SmoothTerm::kResidual: return "residual";
  }
  return "?";
}

SmoothTerm parse_smooth_term(std::string_view name) {
  if (name == "paper") return SmoothTerm::kPaper;
  if (name == "residual") return SmoothTerm::kResidual;
  throw InvalidInputError("parse_smooth_term: unknown smooth term '" + std::string(name) +
                          "' (expected paper or residual)");
}

void ReconstructParams::validate() const {
  if (!std::isfinite(lambda) || lambda < 0.0) {
    throw InvalidInputError("ReconstructParams: lambda must be finite and >= 0, got " + std::to_string(lambda));
  }
  if (sun_iterations < 1 || sun_iterations > 100000) {
    throw InvalidInputError("ReconstructParams: sun_iterations must be in [1, 100000], got " +
                            std::to_string(sun_iterations));
  }
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

using detail::FaceGeometry;
using Eigen::Matrix3d;
using Eigen::Vector3d;

/// Rotation about the shared edge (a, b) that unfolds face j into face i's plane: it fixes the edge
/// direction and sends the in-plane direction from the edge towards j's opposite corner q_j to the
/// direction pointing away from i's opposite corner q_i (the flattened hinge). Orientation-free.
Matrix3d unfolding_rotation(const Vector3d& a, const Vector3d& b, const Vector3d& qi, const Vector3d& qj) {
  const Vector3d u = (b - a).normalized();
  Vector3d hi = (qi - a) - (qi - a).dot(u) * u;
  Vector3d hj = (qj - a) - (qj - a).dot(u) * u;
  hi.normalize();
  hj.normalize();
  const Vector3d ti = -hi;  // where h_j must go
  // Orthonormal frames (u, h_j, u × h_j) → (u, -h_i, u × -h_i): both right-handed, so a rotation.
  return u * u.transpose() + ti * hj.transpose() + u.cross(ti) * u.cross(hj).transpose();
}

// An interior edge (a, b) carrying E_smooth: its faces and their corners opposite the edge.
struct SmoothEdge {
  std::int32_t a, b, fi, fj, qi, qj;
};

// The edge's term for one coordinate: D (3 by 4) maps the values at `vertex` (f_i's corners, then
// q_j) to ∇g_i − R_ij ∇g_j; weight = l_e (times λ/l̄e by the caller).
struct SmoothElement {
  std::array<std::int32_t, 4> vertex;
  Eigen::Matrix<double, 3, 4> D;
  Matrix3d R;
  double length;
};

// From the two faces' corner gradients (∇φ of f_i's and f_j's corners, 3 columns each).
void smooth_element(const RowMatrixX3d& V, const RowMatrixX3i& F, const SmoothEdge& s, const Matrix3d& grad_i,
                    const Matrix3d& grad_j, SmoothElement& el) {
  el.R = unfolding_rotation(V.row(s.a).transpose(), V.row(s.b).transpose(), V.row(s.qi).transpose(),
                            V.row(s.qj).transpose());
  el.vertex = {F(s.fi, 0), F(s.fi, 1), F(s.fi, 2), -1};
  el.D.setZero();
  el.D.leftCols<3>() = grad_i;
  const Matrix3d rotated = el.R * grad_j;
  for (int c = 0; c < 3; ++c) {
    const std::int32_t v = F(s.fj, c);
    int slot = 0;
    while (slot < 3 && el.vertex[slot] != v) ++slot;
    if (slot == 3) el.vertex[3] = v;
    el.D.col(slot) -= rotated.col(c);
  }
  el.length = (V.row(s.a) - V.row(s.b)).norm();
}

void smooth_element(const RowMatrixX3d& V, const RowMatrixX3i& F, const SmoothEdge& s, SmoothElement& el) {
  FaceGeometry gi, gj;
  detail::face_geometry(V, F, s.fi, gi);
  detail::face_geometry(V, F, s.fj, gj);
  Matrix3d Gi, Gj;
  Gi << gi.grad[0], gi.grad[1], gi.grad[2];
  Gj << gj.grad[0], gj.grad[1], gj.grad[2];
  smooth_element(V, F, s, Gi, Gj, el);
}

/// Undirected edges of F with their incident faces (CSR). Built without sorting, since this runs
/// inside the timed factorisation: vertex → faces by counting, then for each vertex u the edges
/// (u, w > u) of its faces, deduplicated with a marker array. Edges come ordered by their smaller
/// vertex; each edge's faces ascend.
struct EdgeFaces {
  std::vector<std::int32_t> a, b;        // endpoints, a < b
  std::vector<std::int64_t> ptr;         // faces of edge e: faces[ptr[e] .. ptr[e+1])
  std::vector<std::int32_t> faces;
};

EdgeFaces edge_faces(const RowMatrixX3i& F, Index nv) {
  const Index nf = F.rows();
  std::vector<std::int64_t> vstart(static_cast<size_t>(nv) + 1, 0);
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) ++vstart[F(f, k) + 1];
  for (Index v = 0; v < nv; ++v) vstart[v + 1] += vstart[v];
  std::vector<std::int32_t> vfaces(static_cast<size_t>(vstart[nv]));
  {
    std::vector<std::int64_t> fill(vstart.begin(), vstart.end() - 1);
    for (Index f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) vfaces[fill[F(f, k)]++] = static_cast<std::int32_t>(f);
  }
  EdgeFaces out;
  out.a.reserve(static_cast<size_t>(nf) * 3 / 2 + 16);
  out.b.reserve(out.a.capacity());
  std::vector<std::int32_t> mark(static_cast<size_t>(nv), -1), slot(static_cast<size_t>(nv), -1);
  std::vector<std::int32_t> count;
  count.reserve(out.a.capacity());
  // Pass 1: number the edges and count their faces.
  for (Index u = 0; u < nv; ++u) {
    for (std::int64_t k = vstart[u]; k < vstart[u + 1]; ++k) {
      const std::int32_t f = vfaces[k];
      if (k > vstart[u] && vfaces[k - 1] == f) continue;  // face lists u twice (repeated corner)
      for (int c = 0; c < 3; ++c) {
        const std::int32_t w = F(f, c);
        if (w <= u) continue;
        if (c > 0 && F(f, c - 1) == w) continue;  // the same corner vertex twice in this face
        if (c == 2 && F(f, 0) == w) continue;
        if (mark[w] != u) {
          mark[w] = static_cast<std::int32_t>(u);
          slot[w] = static_cast<std::int32_t>(out.a.size());
          out.a.push_back(static_cast<std::int32_t>(u));
          out.b.push_back(w);
          count.push_back(0);
        }
        ++count[slot[w]];
      }
    }
  }
  const size_t ne = out.a.size();
  out.ptr.assign(ne + 1, 0);
  for (size_t e = 0; e < ne; ++e) out.ptr[e + 1] = out.ptr[e] + count[e];
  out.faces.resize(static_cast<size_t>(out.ptr[ne]));
  // Pass 2: the same walk fills the face lists (faces ascend because vfaces does).
  std::fill(mark.begin(), mark.end(), -1);
  std::vector<std::int64_t> fill(out.ptr.begin(), out.ptr.end() - 1);
  std::size_t next_edge = 0;
  for (Index u = 0; u < nv; ++u) {
    for (std::int64_t k = vstart[u]; k < vstart[u + 1]; ++k) {
      const std::int32_t f = vfaces[k];
      if (k > vstart[u] && vfaces[k - 1] == f) continue;
      for (int c = 0; c < 3; ++c) {
        const std::int32_t w = F(f, c);
        if (w <= u) continue;
        if (c > 0 && F(f, c - 1) == w) continue;
        if (c == 2 && F(f, 0) == w) continue;
        if (mark[w] != u) {
          mark[w] = static_cast<std::int32_t>(u);
          slot[w] = static_cast<std::int32_t>(next_edge++);
        }
        out.faces[fill[slot[w]]++] = f;
      }
    }
  }
  return out;
}

}  // namespace

struct PoissonReconstructor::Impl {
  TriMesh ref;
  ReconstructParams params;
  std::vector<Index> fixed;
  ReconstructInfo info;

  std::vector<std::int32_t> var;         // vertex → unknown, or -1 (isolated, pinned, fixed)
  std::vector<std::int32_t> fixed_slot;  // vertex → index into `fixed`, or -1
  std::vector<std::int32_t> vcomp;       // vertex → component, or -1 (isolated)
  std::vector<char> comp_shift;          // component is re-centred after the solve
  RowMatrixX3d comp_centroid;            // reference centroid of each component
  std::vector<Index> comp_size;
  std::vector<char> degenerate;          // per face
  double poisson_scale = 0.0;            // 1 / Ā
  double spring_weight = 0.0;            // kDegenerateSpring / l̄e²
  std::vector<std::array<std::int32_t, 2>> springs;
  SparseMatrixd coupling;                // unknowns by fixed: the matrix's columns of fixed vertices
  std::vector<SmoothEdge> smooth_edges;  // kept for SmoothTerm::kResidual's right-hand side
  SpdSolver solver;
  Index unknowns = 0;

  explicit Impl(SpdBackend backend, SpdOrdering ordering) : solver(backend, ordering) {}

  void build(const ProgressCallback& progress);
  Eigen::MatrixXd rhs_for(const FaceGradients* G, const Eigen::Ref<const RowMatrixX3d>* normals,
                          const RowMatrixX3d& fixed_pos) const;
  RowMatrixX3d positions(const Eigen::MatrixXd& X, const RowMatrixX3d& fixed_pos) const;
  Matrix3d target_map(const Vector3d& n, const Eigen::RowVector3d& target) const;
  RowMatrixX3d reference_fixed_positions() const {
    RowMatrixX3d P(static_cast<Index>(fixed.size()), 3);
    for (size_t k = 0; k < fixed.size(); ++k) P.row(static_cast<Index>(k)) = ref.V.row(fixed[k]);
    return P;
  }
};

Matrix3d PoissonReconstructor::Impl::target_map(const Vector3d& n, const Eigen::RowVector3d& target) const {
  const double len = target.norm();
  if (!(len > 0.0)) return Matrix3d::Identity();  // no target: keep the face as it is
  const Vector3d m = target.transpose() / len;
  const Matrix3d R = detail::minimal_rotation(n, m);
  if (params.target == TargetMode::kRotate) return R;
  // Rotation, then a shrink by s across the rotation axis inside the target plane. s = cos θ up
  // to kProjectMaxTurn: exactly the orthogonal projection onto that plane. Beyond, s climbs back
  // to 1 (the paper's rotation) at 90° and stays there for back-facing targets.
  const double c = n.dot(m);
  const double s = c >= kProjectMinScale ? c : std::min(1.0, 2.0 * kProjectMinScale - c);
  const Vector3d w = m.cross(detail::rotation_axis(n, m));
  return (Matrix3d::Identity() - (1.0 - s) * w * w.transpose()) * R;
}

void PoissonReconstructor::Impl::build(const ProgressCallback& progress) {
  const auto t_assemble = Clock::now();
  detail::report_progress(progress, 0.0, "assemble");
  const RowMatrixX3d& V = ref.V;
  const RowMatrixX3i& F = ref.F;
  const Index nv = V.rows(), nf = F.rows();

  // Faces: degenerate flags, Ā; edges: incidence, l̄e.
  degenerate.assign(static_cast<size_t>(nf), 0);
  double area_sum = 0.0;
  for (Index f = 0; f < nf; ++f) {
    FaceGeometry g;
    const bool ok = detail::face_geometry(V, F, f, g);
    degenerate[f] = !ok;
    info.degenerate_faces += !ok;
    area_sum += g.area;
  }
  info.mean_face_area = area_sum / static_cast<double>(nf);
  const EdgeFaces edges = edge_faces(F, nv);
  const Index ne = static_cast<Index>(edges.a.size());
  double length_sum = 0.0;
  for (Index e = 0; e < ne; ++e) length_sum += (V.row(edges.a[e]) - V.row(edges.b[e])).norm();
  info.mean_edge_length = ne > 0 ? length_sum / static_cast<double>(ne) : 0.0;
  if (!(info.mean_face_area > 0.0) || !(info.mean_edge_length > 0.0)) {
    throw InvalidInputError("PoissonReconstructor: the mesh has zero total area (every face is degenerate)");
  }
  poisson_scale = 1.0 / info.mean_face_area;
  spring_weight = kDegenerateSpring / (info.mean_edge_length * info.mean_edge_length);
  const double smooth_scale = params.lambda / info.mean_edge_length;

  // Components (faces sharing a vertex), as MeshTopology defines them.
  std::vector<std::int32_t> parent(static_cast<size_t>(nv));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::int32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](std::int32_t x, std::int32_t y) {
    x = find(x);
    y = find(y);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  };
  for (Index f = 0; f < nf; ++f) {
    unite(F(f, 0), F(f, 1));
    unite(F(f, 0), F(f, 2));
  }
  std::vector<char> referenced(static_cast<size_t>(nv), 0);
  for (Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) referenced[F(f, k)] = 1;
  vcomp.assign(static_cast<size_t>(nv), -1);
  std::vector<std::int32_t> label(static_cast<size_t>(nv), -1);
  Index ncomp = 0;
  for (Index v = 0; v < nv; ++v) {
    if (!referenced[v]) {
      ++info.isolated_vertices;
      continue;
    }
    const std::int32_t root = find(static_cast<std::int32_t>(v));
    if (label[root] < 0) label[root] = static_cast<std::int32_t>(ncomp++);
    vcomp[v] = label[root];
  }
  info.components = ncomp;
  comp_size.assign(static_cast<size_t>(ncomp), 0);
  comp_centroid = RowMatrixX3d::Zero(ncomp, 3);
  for (Index v = 0; v < nv; ++v) {
    if (vcomp[v] < 0) continue;
    ++comp_size[vcomp[v]];
    comp_centroid.row(vcomp[v]) += V.row(v);
  }
  for (Index c = 0; c < ncomp; ++c) comp_centroid.row(c) /= static_cast<double>(comp_size[c]);

  // Unknowns: every referenced vertex except the fixed ones and one pinned vertex per free component.
  fixed_slot.assign(static_cast<size_t>(nv), -1);
  comp_shift.assign(static_cast<size_t>(ncomp), 1);
  for (size_t s = 0; s < fixed.size(); ++s) {
    fixed_slot[fixed[s]] = static_cast<std::int32_t>(s);
    if (vcomp[fixed[s]] >= 0) comp_shift[vcomp[fixed[s]]] = 0;
  }
  info.fixed_vertices = static_cast<Index>(fixed.size());
  var.assign(static_cast<size_t>(nv), -1);
  std::vector<char> pinned_done(static_cast<size_t>(ncomp), 0);
  for (Index v = 0; v < nv; ++v) {
    const std::int32_t c = vcomp[v];
    if (c < 0 || fixed_slot[v] >= 0) continue;
    if (comp_shift[c] && !pinned_done[c]) {
      pinned_done[c] = 1;
      ++info.pinned_vertices;
      continue;
    }
    var[v] = static_cast<std::int32_t>(unknowns++);
  }
  info.unknowns = unknowns;

  // Opposite corner of face f across edge (a, b).
  auto opposite = [&](std::int32_t f, std::int32_t a, std::int32_t b) {
    for (int k = 0; k < 3; ++k)
      if (F(f, k) != a && F(f, k) != b) return F(f, k);
    return F(f, 0);  // unreachable for non-degenerate faces
  };
  // Interior edges carrying E_smooth, and springs of degenerate faces.
  std::vector<SmoothEdge>& smooth = smooth_edges;
  smooth.clear();
  smooth.reserve(static_cast<size_t>(ne));
  for (Index e = 0; e < ne; ++e) {
    const std::int64_t count = edges.ptr[e + 1] - edges.ptr[e];
    if (count > 2) ++info.nonmanifold_edges;
    if (count != 2 || params.lambda == 0.0) continue;
    const std::int32_t fi = edges.faces[edges.ptr[e]], fj = edges.faces[edges.ptr[e] + 1];
    if (fi == fj || degenerate[fi] || degenerate[fj]) continue;
    const std::int32_t a = edges.a[e], b = edges.b[e];
    smooth.push_back({a, b, fi, fj, opposite(fi, a, b), opposite(fj, a, b)});
  }
  info.smooth_edges = static_cast<Index>(smooth.size());
  for (Index f = 0; f < nf; ++f) {
    if (!degenerate[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t u = F(f, k), v = F(f, (k + 1) % 3);
      if (u != v) springs.push_back({u, v});
    }
  }


  // Sparsity pattern of the lower triangle: diagonal, edges, and the "wing" pairs (q_i, q_j) that
  // E_smooth couples across each interior edge. Bucketed by column, then sorted per column.
  std::vector<std::int64_t> colstart(static_cast<size_t>(unknowns) + 1, 0);
  auto for_each_pair = [&](auto&& fn) {
    for (Index e = 0; e < ne; ++e) fn(edges.a[e], edges.b[e]);
    for (const SmoothEdge& s : smooth) fn(s.qi, s.qj);
  };
  for_each_pair([&](std::int32_t u, std::int32_t v) {
    const std::int32_t ru = var[u], rv = var[v];
    if (ru >= 0 && rv >= 0 && ru != rv) ++colstart[std::min(ru, rv) + 1];
  });
  for (Index c = 0; c < unknowns; ++c) colstart[c + 1] += colstart[c];
  std::vector<std::int32_t> rows(static_cast<size_t>(colstart[unknowns]));
  {
    std::vector<std::int64_t> fill(colstart.begin(), colstart.end() - 1);
    for_each_pair([&](std::int32_t u, std::int32_t v) {
      const std::int32_t ru = var[u], rv = var[v];
      if (ru >= 0 && rv >= 0 && ru != rv) rows[fill[std::min(ru, rv)]++] = std::max(ru, rv);
    });
  }
  SparseMatrixd A(unknowns, unknowns);
  {
    std::vector<int> outer(static_cast<size_t>(unknowns) + 1, 0);
    std::vector<int> inner;
    inner.reserve(rows.size() + static_cast<size_t>(unknowns));
    for (Index c = 0; c < unknowns; ++c) {
      auto first = rows.begin() + colstart[c], last = rows.begin() + colstart[c + 1];
      std::sort(first, last);
      last = std::unique(first, last);
      inner.push_back(static_cast<int>(c));  // diagonal first
      inner.insert(inner.end(), first, last);
      outer[c + 1] = static_cast<int>(inner.size());
    }
    if (inner.size() > static_cast<size_t>(INT32_MAX)) {
      throw InvalidInputError("PoissonReconstructor: the system is too large for 32-bit sparse indices");
    }
    A.resizeNonZeros(static_cast<Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), A.innerIndexPtr());
    std::fill(A.valuePtr(), A.valuePtr() + inner.size(), 0.0);
  }
  rows.clear();
  rows.shrink_to_fit();

  // Values. add(u, v, x) adds x to the full symmetric matrix's entry (row u, column v); callers
  // visit every ordered pair, so only the lower half is stored and fixed columns go to `coupling`.
  int* outer = A.outerIndexPtr();
  int* inner = A.innerIndexPtr();
  double* values = A.valuePtr();
  std::vector<Eigen::Triplet<double, int>> coupling_entries;
  auto add = [&](std::int32_t u, std::int32_t v, double x) {
    const std::int32_t ru = var[u];
    if (ru < 0) return;
    const std::int32_t rv = var[v];
    if (rv >= 0) {
      if (ru < rv) return;
      int k = outer[rv];
      while (inner[k] != ru) ++k;  // present by construction
      values[k] += x;
    } else if (fixed_slot[v] >= 0) {
      coupling_entries.emplace_back(ru, fixed_slot[v], x);
    }
  };

  // Element matrices are computed in parallel blocks and scattered serially (the scatter is
  // cheap; the geometry, rotations and products are not).
  constexpr Index kBlock = 1 << 15;
  {
    std::vector<Eigen::Matrix3d> K(static_cast<size_t>(std::min(nf, kBlock)));
    for (Index begin = 0; begin < nf; begin += kBlock) {
      const Index end = std::min(nf, begin + kBlock);
      tbb::parallel_for(tbb::blocked_range<Index>(begin, end, 1024), [&](const tbb::blocked_range<Index>& r) {
        for (Index f = r.begin(); f != r.end(); ++f) {
          if (degenerate[f]) continue;
          FaceGeometry g;
          detail::face_geometry(V, F, f, g);
          Eigen::Matrix3d G;
          G << g.grad[0], g.grad[1], g.grad[2];
          K[f - begin] = (g.area * poisson_scale) * (G.transpose() * G);  // cotangent weights / Ā
        }
      });
      for (Index f = begin; f < end; ++f) {
        if (degenerate[f]) continue;
        const Eigen::Matrix3d& k = K[f - begin];
        for (int s = 0; s < 3; ++s)
          for (int t = 0; t < 3; ++t) add(F(f, s), F(f, t), k(s, t));
      }
    }
  }
  detail::report_progress(progress, 0.05, "assemble");

  {
    struct Element {
      std::array<std::int32_t, 4> vertex;
      Eigen::Matrix4d K;
    };
    const Index ns = static_cast<Index>(smooth.size());
    std::vector<Element> elements(static_cast<size_t>(std::min(ns, kBlock)));
    for (Index begin = 0; begin < ns; begin += kBlock) {
      const Index end = std::min(ns, begin + kBlock);
      tbb::parallel_for(tbb::blocked_range<Index>(begin, end, 1024), [&](const tbb::blocked_range<Index>& r) {
        SmoothElement g;
        for (Index k = r.begin(); k != r.end(); ++k) {
          smooth_element(V, F, smooth[k], g);
          Element& el = elements[k - begin];
          el.vertex = g.vertex;
          el.K = (smooth_scale * g.length) * (g.D.transpose() * g.D);
        }
      });
      for (Index k = begin; k < end; ++k) {
        const Element& el = elements[k - begin];
        const int nslots = el.vertex[3] >= 0 ? 4 : 3;
        for (int p = 0; p < nslots; ++p)
          for (int q = 0; q < nslots; ++q) add(el.vertex[p], el.vertex[q], el.K(p, q));
      }
    }
  }
  for (const auto& [u, v] : springs) {
    add(u, u, spring_weight);
    add(v, v, spring_weight);
    add(u, v, -spring_weight);
    add(v, u, -spring_weight);
  }
  if (!fixed.empty()) {
    coupling.resize(unknowns, static_cast<Index>(fixed.size()));
    coupling.setFromTriplets(coupling_entries.begin(), coupling_entries.end());
  }
  info.assemble_s = seconds_since(t_assemble);
  if (params.smooth_term != SmoothTerm::kResidual) std::vector<SmoothEdge>().swap(smooth_edges);

  if (unknowns == 0) {
    info.solver = solver.info();
    return;
  }
  detail::report_progress(progress, 0.1, "analyse");
  std::vector<int> perm;
  const bool given = params.ordering == SpdOrdering::kGeometric || params.ordering == SpdOrdering::kNested;
  if (solver.info().backend == SpdBackend::kCholmod && given) {
    RowMatrixX3d points(unknowns, 3);
    for (Index v = 0; v < nv; ++v)
      if (var[v] >= 0) points.row(var[v]) = V.row(v);
    const auto t_order = Clock::now();
    perm = params.ordering == SpdOrdering::kNested ? hybrid_nested_dissection(A, points)
                                                   : geometric_nested_dissection(A, points);
    info.ordering_s = seconds_since(t_order);
  }
  if (solver.analyse_pattern(A, perm) != SolverStatus::kNotComputed) solver.throw_if_failed("PoissonReconstructor (analyse)");
  info.analyse_s = solver.info().analyse_s + info.ordering_s;
  detail::report_progress(progress, 0.3, "factorise");
  solver.factorise(A);
  solver.throw_if_failed("PoissonReconstructor (factorise)");
  info.factorise_s = solver.info().factorise_s;
  info.solver = solver.info();
  detail::report_progress(progress, 1.0, "factorise");
}

Eigen::MatrixXd PoissonReconstructor::Impl::rhs_for(const FaceGradients* G,
                                                    const Eigen::Ref<const RowMatrixX3d>* normals,
                                                    const RowMatrixX3d& fixed_pos) const {
  const RowMatrixX3d& V = ref.V;
  const RowMatrixX3i& F = ref.F;
  const Index nf = F.rows();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(unknowns, 3);
  const bool residual = params.smooth_term == SmoothTerm::kResidual && !smooth_edges.empty();
  // The residual smoothness term needs every face's target Jacobian J*_f (= M_f P_f); kept only then.
  FaceGradients targets(residual ? nf : 0, 9);
  FaceGradients grads(residual ? nf : 0, 9);  // column-major 3x3: the corners' ∇φ
  // Per-face work (geometry, target map) in parallel blocks into a buffer, scattered serially:
  // b_a += (A_f/Ā) J_f ∇φ_a for the three corners a of face f.
  constexpr Index kBlock = 1 << 15;
  Eigen::Matrix<double, Eigen::Dynamic, 9, Eigen::RowMajor> contrib(std::min(nf, kBlock), 9);
  for (Index begin = 0; begin < nf; begin += kBlock) {
    const Index end = std::min(nf, begin + kBlock);
    tbb::parallel_for(tbb::blocked_range<Index>(begin, end, 1024), [&](const tbb::blocked_range<Index>& r) {
      for (Index f = r.begin(); f != r.end(); ++f) {
        auto row = contrib.row(f - begin);
        if (degenerate[f]) {
          row.setZero();
          if (residual) {
            targets.row(f).setZero();
            grads.row(f).setZero();
          }
          continue;
        }
        FaceGeometry g;
        detail::face_geometry(V, F, f, g);
        Matrix3d J;
        if (G != nullptr) {
          J = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(G->row(f).data());
        } else {
          J = target_map(g.normal, normals->row(f));  // J ∇φ = M P ∇φ = M ∇φ: ∇φ lies in the plane
        }
        const double w = g.area * poisson_scale;
        for (int s = 0; s < 3; ++s) row.segment<3>(3 * s) = w * (J * g.grad[s]).transpose();
        if (residual) {
          const Matrix3d Jt = G != nullptr ? J : Matrix3d(J * (Matrix3d::Identity() - g.normal * g.normal.transpose()));
          Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(targets.row(f).data()) = Jt;
          Eigen::Map<Matrix3d> gf(grads.row(f).data());
          gf << g.grad[0], g.grad[1], g.grad[2];
        }
      }
    });
    for (Index f = begin; f < end; ++f) {
      for (int s = 0; s < 3; ++s) {
        const std::int32_t r = var[F(f, s)];
        if (r >= 0) B.row(r) += contrib.row(f - begin).segment<3>(3 * s);
      }
    }
  }
  if (residual) {
    // E_smooth on the misfit: w_e |D_e x_k − τ_k|² with τ_k = ∇g*_{i,k} − R_ij ∇g*_{j,k} adds
    // w_e D_eᵀ τ_k to the right-hand side (the matrix is the paper's).
    const double smooth_scale = params.lambda / info.mean_edge_length;
    const Index ns = static_cast<Index>(smooth_edges.size());
    struct Contribution {
      std::array<std::int32_t, 4> vertex;
      Eigen::Matrix<double, 4, 3> C;
    };
    std::vector<Contribution> buffer(static_cast<size_t>(std::min(ns, kBlock)));
    for (Index begin = 0; begin < ns; begin += kBlock) {
      const Index end = std::min(ns, begin + kBlock);
      tbb::parallel_for(tbb::blocked_range<Index>(begin, end, 1024), [&](const tbb::blocked_range<Index>& r) {
        SmoothElement el;
        for (Index k = r.begin(); k != r.end(); ++k) {
          const SmoothEdge& e = smooth_edges[static_cast<size_t>(k)];
          smooth_element(V, F, e, Eigen::Map<const Matrix3d>(grads.row(e.fi).data()),
                         Eigen::Map<const Matrix3d>(grads.row(e.fj).data()), el);
          const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Ji(targets.row(e.fi).data());
          const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Jj(targets.row(e.fj).data());
          const Matrix3d T = Ji.transpose() - el.R * Jj.transpose();  // column k: τ_k
          Contribution& c = buffer[static_cast<size_t>(k - begin)];
          c.vertex = el.vertex;
          c.C = (smooth_scale * el.length) * (el.D.transpose() * T);
        }
      });
      for (Index k = begin; k < end; ++k) {
        const Contribution& c = buffer[static_cast<size_t>(k - begin)];
        for (int p = 0; p < 4; ++p) {
          if (c.vertex[p] < 0) continue;
          const std::int32_t r = var[c.vertex[p]];
          if (r >= 0) B.row(r) += c.C.row(p);
        }
      }
    }
  }
  for (const auto& [u, v] : springs) {
    const Eigen::RowVector3d d = spring_weight * (V.row(u) - V.row(v));
    if (var[u] >= 0) B.row(var[u]) += d;
    if (var[v] >= 0) B.row(var[v]) -= d;
  }
  if (!fixed.empty()) B -= coupling * fixed_pos;
  return B;
}

RowMatrixX3d PoissonReconstructor::Impl::positions(const Eigen::MatrixXd& X, const RowMatrixX3d& fixed_pos) const {
  const Index nv = ref.V.rows();
  RowMatrixX3d P(nv, 3);
  for (Index v = 0; v < nv; ++v) {
    if (var[v] >= 0) P.row(v) = X.row(var[v]);
    else if (fixed_slot[v] >= 0) P.row(v) = fixed_pos.row(fixed_slot[v]);
    else if (vcomp[v] < 0) P.row(v) = ref.V.row(v);  // isolated: stays
    else P.row(v).setZero();                          // pinned (shifted below)
  }
  const Index ncomp = static_cast<Index>(comp_size.size());
  RowMatrixX3d mean = RowMatrixX3d::Zero(ncomp, 3);
  for (Index v = 0; v < nv; ++v)
    if (vcomp[v] >= 0) mean.row(vcomp[v]) += P.row(v);
  for (Index c = 0; c < ncomp; ++c) mean.row(c) = comp_centroid.row(c) - mean.row(c) / static_cast<double>(comp_size[c]);
  for (Index v = 0; v < nv; ++v) {
    const std::int32_t c = vcomp[v];
    if (c >= 0 && comp_shift[c]) P.row(v) += mean.row(c);
  }
  return P;
}

PoissonReconstructor::PoissonReconstructor(const TriMeshView& reference, const ReconstructParams& params,
                                           const std::vector<Index>& fixed_vertices, const ProgressCallback& progress) {
  check_mesh(reference, "PoissonReconstructor");
  params.validate();
  impl_ = std::make_unique<Impl>(params.solver, params.ordering);
  impl_->ref = reference.to_mesh();
  impl_->params = params;
  for (const Index v : fixed_vertices) {
    if (v < 0 || v >= reference.num_vertices()) {
      throw InvalidInputError("PoissonReconstructor: fixed vertex " + std::to_string(v) + " is out of range [0, " +
                              std::to_string(reference.num_vertices()) + ")");
    }
  }
  impl_->fixed = fixed_vertices;
  std::sort(impl_->fixed.begin(), impl_->fixed.end());
  impl_->fixed.erase(std::unique(impl_->fixed.begin(), impl_->fixed.end()), impl_->fixed.end());
  impl_->build(progress);
}

PoissonReconstructor::~PoissonReconstructor() = default;
PoissonReconstructor::PoissonReconstructor(PoissonReconstructor&&) noexcept = default;
PoissonReconstructor& PoissonReconstructor::operator=(PoissonReconstructor&&) noexcept = default;

namespace {
void check_normals(const Eigen::Ref<const RowMatrixX3d>& N, Index nf, const char* where) {
  if (N.rows() != nf) {
    throw InvalidInputError(std::string(where) + ": expected " + std::to_string(nf) + " target normals (one per face), got " +
                            std::to_string(N.rows()));
  }
  if (!N.allFinite()) throw InvalidInputError(std::string(where) + ": target normals contain NaN or Inf");
}
}  // namespace

RowMatrixX3d PoissonReconstructor::solve(const Eigen::Ref<const RowMatrixX3d>& target_normals) const {
  check_normals(target_normals, impl_->ref.num_faces(), "PoissonReconstructor::solve");
  const RowMatrixX3d fixed_pos = impl_->reference_fixed_positions();
  const Eigen::MatrixXd B = impl_->rhs_for(nullptr, &target_normals, fixed_pos);
  const Eigen::MatrixXd X = impl_->unknowns > 0 ? impl_->solver.solve(B) : B;
  return impl_->positions(X, fixed_pos);
}

FaceGradients PoissonReconstructor::target_gradients(const Eigen::Ref<const RowMatrixX3d>& target_normals) const {
  check_normals(target_normals, impl_->ref.num_faces(), "PoissonReconstructor::target_gradients");
  const Index nf = impl_->ref.num_faces();
  FaceGradients G = FaceGradients::Zero(nf, 9);
  for (Index f = 0; f < nf; ++f) {
    if (impl_->degenerate[f]) continue;
    FaceGeometry g;
    detail::face_geometry(impl_->ref.V, impl_->ref.F, f, g);
    const Matrix3d P = Matrix3d::Identity() - g.normal * g.normal.transpose();
    const Matrix3d J = impl_->target_map(g.normal, target_normals.row(f)) * P;
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(G.row(f).data()) = J;
  }
  return G;
}

FaceGradients PoissonReconstructor::reference_gradients() const {
  const Index nf = impl_->ref.num_faces();
  FaceGradients G = FaceGradients::Zero(nf, 9);
  for (Index f = 0; f < nf; ++f) {
    if (impl_->degenerate[f]) continue;
    FaceGeometry g;
    detail::face_geometry(impl_->ref.V, impl_->ref.F, f, g);
    const Matrix3d P = Matrix3d::Identity() - g.normal * g.normal.transpose();
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(G.row(f).data()) = P;
  }
  return G;
}

RowMatrixX3d PoissonReconstructor::solve_gradients(const FaceGradients& G, const RowMatrixX3d& fixed_positions) const {
  const Impl& s = *impl_;
  if (G.rows() != s.ref.num_faces()) {
    throw InvalidInputError("PoissonReconstructor::solve_gradients: expected " + std::to_string(s.ref.num_faces()) +
                            " rows of gradients, got " + std::to_string(G.rows()));
  }
  if (!G.allFinite()) throw InvalidInputError("PoissonReconstructor::solve_gradients: gradients contain NaN or Inf");
  RowMatrixX3d fixed_pos;
  if (fixed_positions.rows() == 0) {
    fixed_pos = s.reference_fixed_positions();
  } else if (fixed_positions.rows() == static_cast<Index>(s.fixed.size()) && fixed_positions.allFinite()) {
    fixed_pos = fixed_positions;
  } else {
    throw InvalidInputError("PoissonReconstructor::solve_gradients: expected " + std::to_string(s.fixed.size()) +
                            " finite fixed positions, got " + std::to_string(fixed_positions.rows()));
  }
  const Eigen::MatrixXd B = s.rhs_for(&G, nullptr, fixed_pos);
  const Eigen::MatrixXd X = s.unknowns > 0 ? s.solver.solve(B) : B;
  return s.positions(X, fixed_pos);
}

const std::vector<Index>& PoissonReconstructor::fixed_vertices() const { return impl_->fixed; }
const ReconstructParams& PoissonReconstructor::params() const { return impl_->params; }
const ReconstructInfo& PoissonReconstructor::info() const { return impl_->info; }
const TriMesh& PoissonReconstructor::reference() const { return impl_->ref; }

}  // namespace rgnf
