// ROI editing (Sec. 4.2 "Interactive editing", Fig. 7): outside vertices bit for bit, the fixed
// rings, identities, several regions with their own t, the seam figures, region selection.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "rgnf/edit/roi.h"
#include "rgnf/edit/texture_edit.h"
#include "rgnf/errors.h"
#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/mesh/topology.h"
#include "support/test_support.h"
#include "test_edit_cases.h"

namespace rgnf {
namespace {

FilterParams filter_params(double sigma_s) {
  FilterParams p;
  p.sigma_s = sigma_s;
  p.backend = FilterBackend::kExact;
  return p;
}

bool same_bits(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

struct Fixture {
  test::BumpyCase c = test::bumpy_sphere(4, 16.0, 0.6);
  RowMatrixX3d filtered = rolling_guidance_filter(c.textured, filter_params(4.0)).normals;
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

TEST(RoiEdit, OutsideVerticesDoNotMoveAndRingsAreFixed) {
  const Fixture& fx = fixture();
  const TriMesh& m = fx.c.textured;
  const std::vector<Index> S = region_from_sphere(m, Eigen::RowVector3d(0.0, 0.0, 1.0), 0.6);
  const MeshTopology topo = MeshTopology::build(m.F, m.num_vertices());
  for (const int rings : {1, 2}) {
    RoiParams p;
    p.fixed_rings = rings;
    const RoiEditor editor(m, {S}, p);
    const std::vector<char>& free = editor.free_mask();
    std::vector<char> in(static_cast<size_t>(m.num_vertices()), 0);
    for (const Index v : S) in[v] = 1;
    // Ring 1 = vertices of S next to the outside; ring 2 = vertices of S next to ring 1.
    std::vector<char> ring1(in.size(), 0);
    for (Index e = 0; e < topo.num_edges(); ++e) {
      const auto a = topo.edges()(e, 0), b = topo.edges()(e, 1);
      if (in[a] && !in[b]) ring1[a] = 1;
      if (in[b] && !in[a]) ring1[b] = 1;
    }
    Index ring1_count = 0;
    for (Index v = 0; v < m.num_vertices(); ++v) {
      ring1_count += ring1[v];
      if (!in[v] || ring1[v]) EXPECT_FALSE(free[v]) << "vertex " << v << " must be fixed";
    }
    EXPECT_EQ(editor.ring_sizes()[0], ring1_count);
    for (Index e = 0; e < topo.num_edges(); ++e) {
      const auto a = topo.edges()(e, 0), b = topo.edges()(e, 1);
      // With two rings no free vertex touches ring 1.
      if (rings == 2) EXPECT_FALSE((free[a] && ring1[b]) || (free[b] && ring1[a])) << "edge " << e;
    }
    Index expected_free = 0;
    for (Index v = 0; v < m.num_vertices(); ++v) expected_free += free[v];
    EXPECT_EQ(editor.num_free(), expected_free);
    EXPECT_GT(editor.num_free(), 50);

    const EditGradients g = edit_gradients(editor.reconstructor(), fx.filtered);
    const RowMatrixX3d X = editor.edit(g, {2.5});
    Index moved = 0, outside_moved = 0;
    for (Index v = 0; v < m.num_vertices(); ++v) {
      const bool same = same_bits(X.row(v), m.V.row(v));
      if (!free[v] && !same) ++outside_moved;
      if (free[v] && !same) ++moved;
    }
    EXPECT_EQ(outside_moved, 0) << "non-free vertices must keep their bits";
    EXPECT_GT(moved, editor.num_free() / 2) << "the region should move";
  }
}

TEST(RoiEdit, TOneWithLambdaZeroKeepsTheRegion) {
  const Fixture& fx = fixture();
  const TriMesh& m = fx.c.textured;
  ReconstructParams rp;
  rp.lambda = 0.0;
  const RoiEditor editor(m, {region_from_sphere(m, Eigen::RowVector3d(1.0, 0.0, 0.0), 0.7)}, {}, rp);
  const EditGradients g = edit_gradients(editor.reconstructor(), fx.filtered);
  const RowMatrixX3d X = editor.edit(g, {1.0});
  EXPECT_LE((X - m.V).cwiseAbs().maxCoeff() / bounding_box(m.V).diagonal(), 1e-9);
}

TEST(RoiEdit, WholeClosedMeshIsTheGlobalEdit) {
  // A region covering a closed mesh has no boundary ring: nothing is fixed, and the ROI edit is
  // the global E_Edit (same reconstructor, up to the pinned vertex and the re-centring).
  const Fixture& fx = fixture();
  const TriMesh& m = fx.c.textured;
  std::vector<Index> all(static_cast<size_t>(m.num_vertices()));
  for (Index v = 0; v < m.num_vertices(); ++v) all[v] = v;
  const RoiEditor editor(m, {all});
  EXPECT_EQ(editor.num_free(), m.num_vertices());
  const EditGradients g = edit_gradients(editor.reconstructor(), fx.filtered);
  const PoissonReconstructor global(m);
  const RowMatrixX3d expected = edit_positions(global, edit_gradients(global, fx.filtered), 2.0);
  EXPECT_LE((editor.edit(g, {2.0}) - expected).cwiseAbs().maxCoeff() / bounding_box(m.V).diagonal(), 1e-12);
}

TEST(RoiEdit, SeveralRegionsWithTheirOwnT) {
  const Fixture& fx = fixture();
  const test::BumpyCase& c = fx.c;
  const TriMesh& m = c.textured;
  const std::vector<Index> a = region_from_sphere(m, Eigen::RowVector3d(0.0, 0.0, 1.0), 0.7);
  const std::vector<Index> b = region_from_sphere(m, Eigen::RowVector3d(0.0, 0.0, -1.0), 0.7);
  ReconstructParams rp;
  rp.lambda = 0.0;
  RoiParams p;
  p.fixed_rings = 2;
  p.feather_rings = 0;  // the full t right inside the fixed rings (faces below check it exactly)
  const RoiEditor editor(m, {a, b}, p, rp);
  ASSERT_EQ(editor.num_regions(), 2);
  const EditGradients g = edit_gradients(editor.reconstructor(), fx.filtered);
  const RowMatrixX3d X = editor.edit(g, {2.0, -1.0});
  // Heights over the base inside each region (free vertices) against the input's.
  const VectorXd h_in = test::heights(c, m.V), h = test::heights(c, X);
  for (int r = 0; r < 2; ++r) {
    double xy = 0.0, xx = 0.0;
    for (Index v = 0; v < m.num_vertices(); ++v) {
      if (!editor.free_mask()[v] || editor.vertex_region()[v] != r) continue;
      xy += h_in[v] * h[v];
      xx += h_in[v] * h_in[v];
    }
    std::printf("[figure] region %d (t = %+.0f): height slope %+.3f\n", r + 1, r == 0 ? 2.0 : -1.0, xy / xx);
    if (r == 0) EXPECT_NEAR(xy / xx, 2.0, 0.3);
    else EXPECT_NEAR(xy / xx, -1.0, 0.3);
  }
  // Per-face t: faces of region 1 take 2, of region 2 take -1, others 1.
  const VectorXd T = editor.face_t({2.0, -1.0});
  for (Index f = 0; f < m.num_faces(); ++f) {
    int r[3];
    for (int k = 0; k < 3; ++k) r[k] = editor.vertex_region()[m.F(f, k)];
    if (r[0] == 0 && r[1] == 0 && r[2] == 0) EXPECT_EQ(T[f], 2.0);
    if (r[0] == 1 && r[1] == 1 && r[2] == 1) EXPECT_EQ(T[f], -1.0);
    if (r[0] < 0 && r[1] < 0 && r[2] < 0) EXPECT_EQ(T[f], 1.0);
  }
  // One factorisation, any t: affine in t like the global edit.
  const RowMatrixX3d X0 = editor.edit(g, {0.0, 0.0}), X1 = editor.edit(g, {1.0, 1.0});
  const RowMatrixX3d X3 = editor.edit(g, {3.0, 3.0});
  EXPECT_LE((X3 - (3.0 * X1 - 2.0 * X0)).cwiseAbs().maxCoeff(), 1e-10);
}

TEST(RoiEdit, FeatheringRampsTFromTheRim) {
  const Fixture& fx = fixture();
  const TriMesh& m = fx.c.textured;
  RoiParams p;
  p.fixed_rings = 1;
  p.feather_rings = 3;
  const RoiEditor editor(m, {region_from_sphere(m, Eigen::RowVector3d(0.0, 0.0, 1.0), 0.8)}, p);
  const VectorXd T = editor.face_t({-1.0});
  const VectorXi& depth = editor.free_depth();
  for (Index f = 0; f < m.num_faces(); ++f) {
    int dmin = 1 << 30;
    for (int k = 0; k < 3; ++k) dmin = std::min(dmin, static_cast<int>(depth[m.F(f, k)]));
    EXPECT_GE(T[f], -1.0);
    EXPECT_LE(T[f], 1.0);
    if (dmin >= p.feather_rings + 1) EXPECT_EQ(T[f], -1.0) << "face " << f << " is past the ramp";
    if (dmin == 0) EXPECT_GT(T[f], 0.0) << "face " << f << " touches the fixed set";
  }
}

TEST(RoiEdit, SeamFigures) {
  // A seam would be a fold along the rim: dihedral angles there sharper than both the input's and
  // what the same edit gives there without a boundary (the global edit, measured over the same
  // band of edges).
  const Fixture& fx = fixture();
  const TriMesh& m = fx.c.textured;
  const std::vector<Index> S = region_from_sphere(m, Eigen::RowVector3d(0.0, 1.0, 0.0), 0.6);
  // Calibrated with the paper's E_smooth (with the residual term the feathered rim's worst jump is
  // 13.5° against 12.9° for the bound below, t = 2).
  ReconstructParams rp;
  rp.smooth_term = SmoothTerm::kPaper;
  const PoissonReconstructor global(m, rp);
  const EditGradients gg = edit_gradients(global, fx.filtered);
  struct Setting {
    int rings, feather;
  };
  for (const double t : {2.0, 0.0, -1.0}) {
    double previous_increase = 0.0;
    for (const Setting set : {Setting{1, 0}, Setting{2, 0}, Setting{2, 3}}) {
      RoiParams p;
      p.fixed_rings = set.rings;
      p.feather_rings = set.feather;
      const RoiEditor editor(m, {S}, p, rp);
      const RowMatrixX3d X = editor.edit(edit_gradients(editor.reconstructor(), fx.filtered), {t});
      const RoiSeamReport s = editor.seam_report(X);
      const RoiSeamReport sg = editor.seam_report(edit_positions(global, gg, t));
      std::printf("[figure] seam t=%+.0f rings=%d feather=%d: %ld seam edges: max dihedral %.2f deg (input %.2f, global edit "
                  "%.2f), max increase over the input %.2f deg (global edit %.2f); inside: max dihedral %.2f\n",
                  t, set.rings, set.feather, static_cast<long>(s.seam_edges), s.seam_max_dihedral_deg, s.seam_input_max_dihedral_deg,
                  sg.seam_max_dihedral_deg, s.seam_max_increase_deg, sg.seam_max_increase_deg,
                  s.inside_max_dihedral_deg);
      EXPECT_GT(s.seam_edges, 0);
      EXPECT_GT(s.inside_edges, 0);
      EXPECT_GT(s.inside_max_change_deg, 1.0);
      if (set.rings == 2) {
        EXPECT_LE(s.seam_max_dihedral_deg, std::max(s.seam_input_max_dihedral_deg, sg.seam_max_dihedral_deg) + 5.0)
            << "a fold at the rim";
      }
      if (set.feather > 0) {
        EXPECT_LE(s.seam_max_increase_deg, sg.seam_max_increase_deg + 6.0) << "a fold at the rim";
        EXPECT_LT(s.seam_max_increase_deg, previous_increase) << "feathering should soften the rim";
      }
      previous_increase = s.seam_max_increase_deg;
    }
  }
}

TEST(RoiEdit, RegionSelection) {
  const TriMesh m = icosphere(2);
  EXPECT_EQ(region_from_vertices(m, {5, 3, 5, 1}), (std::vector<Index>{1, 3, 5}));
  const std::vector<Index> fr = region_from_faces(m, {0, 1});
  for (const Index v : {m.F(0, 0), m.F(0, 1), m.F(0, 2), m.F(1, 0), m.F(1, 1), m.F(1, 2)})
    EXPECT_TRUE(std::binary_search(fr.begin(), fr.end(), static_cast<Index>(v)));
  EXPECT_LE(fr.size(), 6u);
  const std::vector<Index> sr = region_from_sphere(m, m.V.row(0), 0.5);
  for (Index v = 0; v < m.num_vertices(); ++v) {
    const bool inside = (m.V.row(v) - m.V.row(0)).norm() <= 0.5;
    EXPECT_EQ(std::binary_search(sr.begin(), sr.end(), v), inside) << v;
  }
  EXPECT_THROW(region_from_vertices(m, {m.num_vertices()}), InvalidInputError);
  EXPECT_THROW(region_from_vertices(m, {}), InvalidInputError);
  EXPECT_THROW(region_from_faces(m, {m.num_faces()}), InvalidInputError);
  EXPECT_THROW(region_from_sphere(m, Eigen::RowVector3d(5, 5, 5), 0.1), InvalidInputError);
  EXPECT_THROW(region_from_sphere(m, m.V.row(0), -1.0), InvalidInputError);

  EXPECT_EQ(parse_index_list("1 2,3\n# comment 9\n4\t5 # x\n", "t"), (std::vector<Index>{1, 2, 3, 4, 5}));
  try {
    parse_index_list("1 2\n3 x4\n", "idx.txt");
    FAIL() << "no FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("idx.txt:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_index_list("-1", "t"), FormatError);
  EXPECT_THROW(read_index_file(test::temp_dir() + "/missing.txt"), IoError);

  // Too small for two fixed rings: a clear error, no solve.
  RoiParams two;
  two.fixed_rings = 2;
  EXPECT_THROW(RoiEditor(m, {region_from_vertices(m, {0})}, two), InvalidInputError);
  RoiParams bad;
  bad.fixed_rings = 3;
  EXPECT_THROW(RoiEditor(m, {sr}, bad), InvalidInputError);
  RoiParams one;
  one.fixed_rings = 1;
  const RoiEditor editor(m, {sr}, one);
  const EditGradients g = edit_gradients(editor.reconstructor(), face_normals(m));
  EXPECT_THROW(editor.edit(g, {1.0, 2.0}), InvalidInputError);
  EXPECT_THROW(editor.edit(g, {std::nan("")}), InvalidInputError);
}

}  // namespace
}  // namespace rgnf
