// Cluster backend (prototype, scalar evaluation): a hierarchy of 6-D clusters with Gaussian moment
// corrections; far clusters are coarse, near ones fine; targets exact.
#include <algorithm>
#include <tuple>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <vector>

#include <Eigen/Cholesky>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "filter/backends.h"
#include "filter/point_set.h"
#include "filter/spatial_grid.h"

namespace rgnf::detail {
namespace {
std::atomic<long> g_pairs{0}, g_fb{0};

double env(const char* name, double def) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : def;
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr int kRec = 48;  // floats per cluster record: centre 6, U 21, v0 3, M1 18

struct LevelCells {
  std::array<std::int64_t, 3> dims{};
  std::vector<std::int64_t> keys;         // sorted occupied cells
  std::vector<std::int32_t> child_begin;  // per cell: range into child_cells (level 0: into sorted faces)
  std::vector<std::int32_t> child_cells;  // level l-1 cell indices (unused at level 0)
  std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z) const { return (z * dims[1] + y) * dims[0] + x; }
  std::array<std::int64_t, 3> coords(std::int64_t k) const { return {k % dims[0], (k / dims[0]) % dims[1], k / (dims[0] * dims[1])}; }
  // cells (x0..x1, y, z): index range [b, e) into keys
  std::pair<std::int32_t, std::int32_t> row(std::int64_t z, std::int64_t y, std::int64_t x0, std::int64_t x1) const {
    if (z < 0 || z >= dims[2] || y < 0 || y >= dims[1]) return {0, 0};
    x0 = std::max<std::int64_t>(x0, 0);
    x1 = std::min<std::int64_t>(x1, dims[0] - 1);
    if (x0 > x1) return {0, 0};
    const auto b = std::lower_bound(keys.begin(), keys.end(), key(x0, y, z));
    const auto e = std::upper_bound(b, keys.end(), key(x1, y, z));
    return {static_cast<std::int32_t>(b - keys.begin()), static_cast<std::int32_t>(e - keys.begin())};
  }
};

struct LevelClusters {
  std::vector<float> rec;                   // kRec floats per cluster
  std::vector<double> mass;                 // Σ a
  std::vector<Vec6> first;                  // Σ a p
  std::vector<std::int32_t> cell_begin;     // per cell: cluster range
  std::vector<std::int32_t> member_begin;   // per cluster: range into members
  std::vector<std::int32_t> members;        // level 0: sorted face positions; level l: level l-1 clusters
  Index size() const { return static_cast<Index>(mass.size()); }
};

class ClusterBackend final : public FilterBackendImpl {
 public:
  explicit ClusterBackend(const FilterInput& in)
      : in_(in),
        h0_(env("RGNF_CL_H", 0.5)),
        q0_(env("RGNF_CL_Q", 0.5)),
        nlev_(static_cast<int>(env("RGNF_CL_LEVELS", 2))),
        group_level_(static_cast<int>(env("RGNF_CL_GROUP", 1))),
        scaled_(ScaledPoints::scaled_positions(in)),
        kd_(env("RGNF_CL_KD", 0) > 0),
        grid_(scaled_, kd_ ? 2 * h0_ : h0_) {
    for (int l = 0; l < nlev_; ++l) {
      q_.push_back(std::min(env("RGNF_CL_QMAX", 1e9), q0_ * std::pow(2.0, l)));
      char name[32];
      std::snprintf(name, sizeof name, "RGNF_CL_R%d", l);
      r_.push_back(l == 0 ? 0.0 : env(name, l == 1 ? 2.5 : 3.5));
    }
    const Index nf = in.C.rows();
    const double mean_area = in.A.mean() > 0 ? in.A.mean() : 1.0;
    P_.resize(nf);
    v_.resize(nf);
    a_.resize(nf);
    for (Index i = 0; i < nf; ++i) {
      const auto f = grid_.order()[i];
      P_[i].head<3>() = scaled_.row(f).transpose();
      v_[i] = in.N.row(f).transpose() * (in.A(f) / mean_area);
      a_[i] = in.A(f) / mean_area;
    }
    // Level cells: level 0 = grid cells; level l groups level l-1 cells by coords >> 1.
    cells_.resize(std::max(nlev_, group_level_ + 1));
    LevelCells& c0 = cells_[0];
    c0.dims = grid_.dims();
    for (Index c = 0; c < grid_.num_cells(); ++c) {
      const auto x = grid_.cell_coords(c);
      c0.keys.push_back(c0.key(x[0], x[1], x[2]));
      c0.child_begin.push_back(grid_.cell_begin(c));
    }
    c0.child_begin.push_back(grid_.cell_begin(grid_.num_cells()));
    for (size_t l = 1; l < cells_.size(); ++l) {
      const LevelCells& lo = cells_[l - 1];
      LevelCells& hi = cells_[l];
      const int f = (kd_ && l == 1) ? 1 : 2;
      for (int d = 0; d < 3; ++d) hi.dims[d] = (lo.dims[d] + f - 1) / f;
      std::vector<std::pair<std::int64_t, std::int32_t>> pk;
      for (size_t c = 0; c < lo.keys.size(); ++c) {
        const auto x = lo.coords(lo.keys[c]);
        pk.emplace_back(hi.key(x[0] / f, x[1] / f, x[2] / f), static_cast<std::int32_t>(c));
      }
      std::sort(pk.begin(), pk.end());
      for (size_t i = 0; i < pk.size(); ++i) {
        if (i == 0 || pk[i].first != pk[i - 1].first) {
          hi.keys.push_back(pk[i].first);
          hi.child_begin.push_back(static_cast<std::int32_t>(i));
        }
        hi.child_cells.push_back(pk[i].second);
      }
      hi.child_begin.push_back(static_cast<std::int32_t>(pk.size()));
    }
    clusters_.resize(nlev_);
  }

  void iterate(const RowMatrixX3d* guide, RowMatrixX3d& out, const std::function<void(double)>& progress) override {
    const Index nf = in_.C.rows();
    const bool use_guide = guide != nullptr && std::isfinite(in_.sigma_r);
    const auto& order = grid_.order();
    for (Index i = 0; i < nf; ++i)
      P_[i].tail<3>() = use_guide ? Eigen::Vector3d(guide->row(order[i]).transpose() / in_.sigma_r) : Eigen::Vector3d::Zero();
    for (int l = 0; l < nlev_; ++l) build_level(l);
    gains.assign(nf, 0.0);

    const LevelCells& G = cells_[group_level_];
    const double R = kExactRadius;
    auto cell_size = [&](int l) { return kd_ ? grid_.cell() * std::pow(2.0, std::max(0, l - 1)) : grid_.cell() * std::pow(2.0, l); };
    const double hg = cell_size(group_level_);
    const int top = nlev_ - 1;
    const double htop = cell_size(top);
    tbb::parallel_for(tbb::blocked_range<Index>(0, static_cast<Index>(G.keys.size()), 1), [&](const tbb::blocked_range<Index>& range) {
      std::vector<CellRow> rows;
      std::vector<std::pair<int, std::int32_t>> used;
      std::vector<std::int32_t> targets;
      long pairs = 0, fallbacks = 0;
      for (Index g = range.begin(); g < range.end(); ++g) {
        const auto gc = G.coords(G.keys[g]);
        Eigen::Vector3d blo, bhi;
        for (int d = 0; d < 3; ++d) { blo(d) = grid_.origin()(d) + gc[d] * hg; bhi(d) = blo(d) + hg; }
        auto box_dist = [&](const float* rc) {
          double s = 0;
          for (int d = 0; d < 3; ++d) { const double p = rc[d]; const double t = p < blo(d) ? blo(d) - p : (p > bhi(d) ? p - bhi(d) : 0.0); s += t * t; }
          return std::sqrt(s);
        };
        used.clear();
        // Top-level cells near the group.
        std::array<std::int64_t, 3> tc;
        for (int d = 0; d < 3; ++d) tc[d] = static_cast<std::int64_t>(std::floor((0.5 * (blo(d) + bhi(d)) - grid_.origin()(d)) / htop));
        const LevelCells& T = cells_[top];
        // neighbour rows at the top level: radius R + group extent
        const std::int64_t m = static_cast<std::int64_t>(std::ceil((R + hg) / htop)) + 1;
        for (std::int64_t dz = -m; dz <= m; ++dz)
          for (std::int64_t dy = -m; dy <= m; ++dy) {
            const auto [cb, ce] = T.row(tc[2] + dz, tc[1] + dy, tc[0] - m, tc[0] + m);
            for (std::int32_t c = cb; c < ce; ++c)
              for (std::int32_t k = clusters_[top].cell_begin[c]; k < clusters_[top].cell_begin[c + 1]; ++k)
                traverse(top, k, box_dist, R, used);
          }
        // Targets: faces of the group's fine cells.
        targets.clear();
        collect_faces(group_level_, static_cast<std::int32_t>(g), targets);
        for (const std::int32_t t : targets) {
          Eigen::Vector3d s = Eigen::Vector3d::Zero();
          double M = 0;
          Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
          for (const auto& [l, k] : used) {
            const float* r = &clusters_[l].rec[static_cast<size_t>(k) * kRec];
            const Eigen::Vector3d c = contribution(r, P_[t]);
            s += c;
            M += c.norm();
            J += c * Eigen::Vector3d(P_[t](3) - r[3], P_[t](4) - r[4], P_[t](5) - r[5]).transpose();
          }
          {
            const Eigen::Vector3d u = s.normalized();
            const Eigen::Matrix3d Pp = Eigen::Matrix3d::Identity() - u * u.transpose();
            const double gain = use_guide ? (Pp * J).norm() / (s.norm() * in_.sigma_r) : 0.0;
            gains[order[t]] = gain;
          }
          static const double tau = env("RGNF_CL_TAU", 0.0);
          static const double gmax = env("RGNF_CL_GMAX", 1e30);
          if (s.norm() < tau * M || gains[order[t]] > gmax) {
            s.setZero();
            for (const auto& [l, k] : used)
              for_each_face_cluster(l, k, [&](std::int32_t f) { s += std::exp(-0.5 * (P_[f] - P_[t]).squaredNorm()) * v_[f]; });
            ++fallbacks;
          }
          static const int dbg = static_cast<int>(env("RGNF_CL_DEBUG_FACE", -1));
          if (order[t] == dbg) {
            Eigen::Vector3d se = Eigen::Vector3d::Zero();
            std::vector<std::tuple<double, int, std::int32_t, Eigen::Vector3d, Eigen::Vector3d, int>> rows2;
            for (const auto& [l, k] : used) {
              Eigen::Vector3d ex = Eigen::Vector3d::Zero(); int cnt = 0;
              for_each_face_cluster(l, k, [&](std::int32_t f) { ex += std::exp(-0.5 * (P_[f] - P_[t]).squaredNorm()) * v_[f]; ++cnt; });
              const Eigen::Vector3d ap = contribution(&clusters_[l].rec[static_cast<size_t>(k) * kRec], P_[t]);
              se += ex;
              rows2.emplace_back((ex - ap).norm(), l, k, ex, ap, cnt);
            }
            std::sort(rows2.begin(), rows2.end(), [](auto& a, auto& b) { return std::get<0>(a) > std::get<0>(b); });
            printf("face %d: exact %.4g %.4g %.4g approx %.4g %.4g %.4g\n", dbg, se(0), se(1), se(2), s(0), s(1), s(2));
            for (int q = 0; q < 8 && q < (int)rows2.size(); ++q) {
              auto& [err, l, k, ex, ap, cnt] = rows2[q];
              const float* r = &clusters_[l].rec[static_cast<size_t>(k) * kRec];
              Eigen::Vector3d x(P_[t](0) - r[0], P_[t](1) - r[1], P_[t](2) - r[2]);
              printf("  L%d k%d n=%d |x|=%.2f err %.3g exact %.3g %.3g %.3g approx %.3g %.3g %.3g v0 %.3g %.3g %.3g\n", l, k, cnt, x.norm(), err, ex(0), ex(1), ex(2), ap(0), ap(1), ap(2), r[27], r[28], r[29]);
              if (l == 0 && q < 3) for_each_face_cluster(l, k, [&](std::int32_t f) { printf("     face p %.3f %.3f %.3f v %.3f %.3f %.3f\n", P_[f](0), P_[f](1), P_[f](2), v_[f](0), v_[f](1), v_[f](2)); });
            }
          }
          pairs += used.size();
          const double len = s.norm();
          const auto f = order[t];
          if (len > 0.0 && std::isfinite(len)) out.row(f) = (s / len).transpose();
          else out.row(f) = in_.N.row(f);
        }
      }
      g_pairs += pairs; g_fb += fallbacks;
    });
    if (getenv("RGNF_CL_STATS")) {
      printf("  clusters");
      for (auto& L : clusters_) printf(" %ld", static_cast<long>(L.size()));
      int c1 = 0, c2 = 0, c4 = 0, c8 = 0; for (double g : gains) { c1 += g > 1; c2 += g > 2; c4 += g > 4; c8 += g > 8; }
      printf(" gain>1 %.1f%% >2 %.1f%% >4 %.1f%% >8 %.2f%%", 100.0*c1/nf, 100.0*c2/nf, 100.0*c4/nf, 100.0*c8/nf);
      if (getenv("RGNF_CL_GAINFACE")) printf(" [gain face %.2f]", gains[atoi(getenv("RGNF_CL_GAINFACE"))]);
      printf(" pairs/target %.0f fallbacks %.2f%%\n", double(g_pairs.exchange(0)) / nf, 100.0 * g_fb.exchange(0) / nf);
    }
    progress(1.0);
  }

 private:
  template <class BoxDist>
  void traverse(int l, std::int32_t k, const BoxDist& box_dist, double R, std::vector<std::pair<int, std::int32_t>>& used) const {
    const LevelClusters& L = clusters_[l];
    const double d = box_dist(&L.rec[static_cast<size_t>(k) * kRec]);
    if (d > R) return;
    if (l == 0 || d >= r_[l]) { used.emplace_back(l, k); return; }
    for (std::int32_t i = L.member_begin[k]; i < L.member_begin[k + 1]; ++i) traverse(l - 1, L.members[i], box_dist, R, used);
  }

  void collect_faces(int l, std::int32_t cell, std::vector<std::int32_t>& out) const {
    const LevelCells& C = cells_[l];
    if (l == 0) {
      for (std::int32_t t = C.child_begin[cell]; t < C.child_begin[cell + 1]; ++t) out.push_back(t);
      return;
    }
    for (std::int32_t i = C.child_begin[cell]; i < C.child_begin[cell + 1]; ++i) collect_faces(l - 1, C.child_cells[i], out);
  }

  template <class Fn>
  void for_each_face(int l, std::int32_t k, const Fn& fn) const {
    const LevelClusters& L = clusters_[l];
    for (std::int32_t i = L.member_begin[k]; i < L.member_begin[k + 1]; ++i) {
      if (l == 0) fn(L.members[i]);
      else for_each_face(l - 1, L.members[i], fn);
    }
  }

  template <class Fn>
  void for_each_face_cluster(int l, std::int32_t k, const Fn& fn) const {
    const LevelClusters& L = clusters_[l];
    for (std::int32_t i = L.member_begin[k]; i < L.member_begin[k + 1]; ++i) {
      if (l == 0) fn(L.members[i]);
      else for_each_face_cluster(l - 1, L.members[i], fn);
    }
  }

  // Range-part centre of an atom (face at level 0, child cluster above).
  Eigen::Vector3d atom_range(int l, std::int32_t a) const {
    if (l == 0) return P_[a].tail<3>();
    const LevelClusters& L = clusters_[l - 1];
    return L.first[a].tail<3>() / std::max(L.mass[a], 1e-300);
  }

  void build_level(int l) {
    LevelClusters& L = clusters_[l];
    const LevelCells& C = cells_[l];
    L.rec.clear(); L.mass.clear(); L.first.clear(); L.members.clear();
    L.cell_begin.assign(C.keys.size() + 1, 0);
    L.member_begin.assign(1, 0);
    std::vector<std::int32_t> atoms;
    for (size_t c = 0; c < C.keys.size(); ++c) {
      L.cell_begin[c] = static_cast<std::int32_t>(L.size());
      atoms.clear();
      if (l == 0) {
        for (std::int32_t t = C.child_begin[c]; t < C.child_begin[c + 1]; ++t) atoms.push_back(t);
      } else {
        for (std::int32_t i = C.child_begin[c]; i < C.child_begin[c + 1]; ++i) {
          const std::int32_t cc = C.child_cells[i];
          for (std::int32_t k = clusters_[l - 1].cell_begin[cc]; k < clusters_[l - 1].cell_begin[cc + 1]; ++k) atoms.push_back(k);
        }
      }
      split(l, atoms, 0, atoms.size());
    }
    L.cell_begin[C.keys.size()] = static_cast<std::int32_t>(L.size());
  }

  // Signal of an atom: A·n of a face, v0 of a child cluster.
  Eigen::Vector3d atom_signal(int l, std::int32_t a) const {
    if (l == 0) return v_[a];
    const float* r = &clusters_[l - 1].rec[static_cast<size_t>(a) * kRec];
    return Eigen::Vector3d(r[27], r[28], r[29]);
  }

  void split(int l, std::vector<std::int32_t>& m, size_t b, size_t e) {
    if (e - b == 1) { make_cluster(l, m, b, e); return; }
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    Eigen::Vector3d vs = Eigen::Vector3d::Zero(), slo = lo, shi = hi;
    double vn = 0;
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3d r = atom_range(l, m[i]);
      lo = lo.cwiseMin(r); hi = hi.cwiseMax(r);
      const Eigen::Vector3d v = atom_signal(l, m[i]);
      vs += v; vn += v.norm();
      const Eigen::Vector3d u = v.norm() > 0 ? Eigen::Vector3d(v.normalized()) : v;
      slo = slo.cwiseMin(u); shi = shi.cwiseMax(u);
    }
    int axis;
    double ext = (hi - lo).maxCoeff(&axis);
    static const double rho_min = env("RGNF_CL_RHO", 0.8);
    const bool incoherent = vs.norm() < rho_min * vn;
    int sp_axis = -1;
    double sp_mid = 0;
    if (kd_ && l == 0) {
      Eigen::Vector3d plo = Eigen::Vector3d::Constant(1e300), phi = -plo;
      for (size_t i = b; i < e; ++i) { plo = plo.cwiseMin(P_[m[i]].head<3>()); phi = phi.cwiseMax(P_[m[i]].head<3>()); }
      int pa;
      const double pext = (phi - plo).maxCoeff(&pa);
      if (pext / h0_ > ext / q_[l] && pext > h0_) { sp_axis = pa; sp_mid = 0.5 * (plo(pa) + phi(pa)); }
    }
    if (sp_axis < 0 && ext <= q_[l] && !incoherent) { make_cluster(l, m, b, e); return; }
    size_t s;
    if (sp_axis >= 0) {
      s = std::stable_partition(m.begin() + b, m.begin() + e, [&](std::int32_t x) { return P_[x](sp_axis) < sp_mid; }) - m.begin();
    } else if (ext > q_[l]) {
      const double mid = 0.5 * (lo(axis) + hi(axis));
      s = std::stable_partition(m.begin() + b, m.begin() + e, [&](std::int32_t x) { return atom_range(l, x)(axis) < mid; }) - m.begin();
    } else {
      (shi - slo).maxCoeff(&axis);
      const double mid = 0.5 * (slo(axis) + shi(axis));
      s = std::stable_partition(m.begin() + b, m.begin() + e, [&](std::int32_t x) {
        const Eigen::Vector3d v = atom_signal(l, x); return (v.norm() > 0 ? v(axis) / v.norm() : 0.0) < mid; }) - m.begin();
      if (s == b || s == e) s = b + (e - b) / 2;
    }
    split(l, m, b, s);
    split(l, m, s, e);
  }

  void make_cluster(int l, const std::vector<std::int32_t>& m, size_t b, size_t e) {
    LevelClusters& L = clusters_[l];
    for (size_t i = b; i < e; ++i) L.members.push_back(m[i]);
    L.member_begin.push_back(static_cast<std::int32_t>(L.members.size()));
    const std::int32_t k = static_cast<std::int32_t>(L.size());
    double W = 0; Vec6 WP = Vec6::Zero();
    if (l == 0) for (size_t i = b; i < e; ++i) { W += a_[m[i]]; WP += a_[m[i]] * P_[m[i]]; }
    else for (size_t i = b; i < e; ++i) { W += clusters_[l - 1].mass[m[i]]; WP += clusters_[l - 1].first[m[i]]; }
    L.mass.push_back(W);
    L.first.push_back(WP);
    const Vec6 c = W > 0 ? Vec6(WP / W) : (l == 0 ? P_[m[b]] : Vec6(clusters_[l - 1].first[m[b]]));
    Eigen::Vector3d v0 = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, 3, 6> m1 = Eigen::Matrix<double, 3, 6>::Zero();
    Mat6 S = Mat6::Zero();
    double ad = 0;
    auto acc = [&](std::int32_t f) {
      const Vec6 d = P_[f] - c;
      const double damp = std::exp(-0.5 * d.squaredNorm());
      const Eigen::Vector3d vt = v_[f] * damp;
      v0 += vt; m1 += vt * d.transpose(); S += (a_[f] * damp) * d * d.transpose(); ad += a_[f] * damp;
    };
    if (l == 0) for (size_t i = b; i < e; ++i) acc(m[i]);
    else for (size_t i = b; i < e; ++i) for_each_face(l - 1, m[i], acc);
    if (ad > 0) S /= ad;
    Mat6 B = Mat6::Identity() - S;
    Eigen::LLT<Mat6> llt(B);
    Mat6 U = llt.info() == Eigen::Success ? Mat6(llt.matrixU()) : Mat6::Identity();
    (void)k;
    float r[kRec];
    for (int i = 0; i < 6; ++i) r[i] = static_cast<float>(c(i));
    int q = 6;
    for (int i = 0; i < 6; ++i) for (int j = i; j < 6; ++j) r[q++] = static_cast<float>(U(i, j));
    for (int i = 0; i < 3; ++i) r[q++] = static_cast<float>(v0(i));
    for (int i = 0; i < 3; ++i) for (int j = 0; j < 6; ++j) r[q++] = static_cast<float>(m1(i, j));
    L.rec.insert(L.rec.end(), r, r + kRec);
  }

  static Eigen::Vector3d contribution(const float* r, const Vec6& p) {
    double x[6], y[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 6; ++i) x[i] = p(i) - r[i];
    int q = 6;
    for (int i = 0; i < 6; ++i) for (int j = i; j < 6; ++j) y[i] += r[q++] * x[j];
    double e = 0;
    for (int i = 0; i < 6; ++i) e += y[i] * y[i];
    const double w = std::exp(-0.5 * e);
    Eigen::Vector3d s;
    for (int i = 0; i < 3; ++i) {
      double v = r[27 + i];
      for (int j = 0; j < 6; ++j) v += r[30 + 6 * i + j] * x[j];
      s(i) = w * v;
    }
    return s;
  }

  std::vector<double> gains;
  FilterInput in_;
  double h0_, q0_;
  bool kd_;
  int nlev_, group_level_;
  std::vector<double> q_, r_;
  RowMatrixX3d scaled_;
  SpatialGrid grid_;
  std::vector<Vec6> P_;
  std::vector<Eigen::Vector3d> v_;
  std::vector<double> a_;
  std::vector<LevelCells> cells_;
  std::vector<LevelClusters> clusters_;
};

}  // namespace

std::unique_ptr<FilterBackendImpl> make_cluster_backend(const FilterInput& input) {
  return std::make_unique<ClusterBackend>(input);
}

}  // namespace rgnf::detail
