// Mesh I/O: round trips of every format and encoding (bit-exact), the three PLY encodings giving
// identical arrays, polygon triangulation (order, winding, area), OBJ/PLY/OFF/STL features,
// STL welding, the normals text format, format dispatch and atomic writing.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rgnf/errors.h"
#include "rgnf/io/mesh_io.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/primitives.h"
#include "rgnf/random.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

namespace fs = std::filesystem;

using test::ScratchDir;

::testing::AssertionResult same_bits(const RowMatrixX3d& a, const RowMatrixX3d& b) {
  if (a.rows() != b.rows()) return ::testing::AssertionFailure() << "rows " << a.rows() << " vs " << b.rows();
  for (Index i = 0; i < a.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (std::memcmp(&a(i, k), &b(i, k), sizeof(double)) != 0) {
        return ::testing::AssertionFailure() << "V(" << i << ", " << k << "): " << a(i, k) << " vs " << b(i, k);
      }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_faces(const RowMatrixX3i& a, const RowMatrixX3i& b) {
  if (a.rows() != b.rows()) return ::testing::AssertionFailure() << "rows " << a.rows() << " vs " << b.rows();
  for (Index i = 0; i < a.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (a(i, k) != b(i, k)) return ::testing::AssertionFailure() << "F(" << i << ", " << k << "): " << a(i, k) << " vs " << b(i, k);
  return ::testing::AssertionSuccess();
}

// A torus whose coordinates are hard to print: random digits, -0, subnormals, huge and tiny
// exponents, plus unreferenced vertices (one in the middle, one at the end).
TriMesh awkward_mesh() {
  TriMesh t = torus(2.0, 0.5, 10, 6);
  Rng rng(7);
  for (Index v = 0; v < t.V.rows(); ++v)
    for (int k = 0; k < 3; ++k) t.V(v, k) += rng.normal() * 1e-3;
  t.V(0, 0) = -0.0;
  t.V(1, 1) = 5e-324;
  t.V(2, 2) = 1e300;
  t.V(3, 0) = -1e-300;
  t.V(4, 1) = 0.1;
  t.V(5, 2) = 1.0 / 3.0;
  t.V(6, 0) = 123456789.0;
  t.V(7, 1) = -2.2250738585072014e-308;
  TriMesh m;
  m.V.resize(t.V.rows() + 2, 3);
  m.V.topRows(5) = t.V.topRows(5);
  m.V.row(5) << 9.75, -8.5, 7.25;  // unreferenced
  m.V.middleRows(6, t.V.rows() - 5) = t.V.bottomRows(t.V.rows() - 5);
  m.V.row(m.V.rows() - 1) << 1e-5, 2e-5, 3e-5;  // unreferenced
  m.F = t.F;
  for (Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) >= 5) ++m.F(f, k);
  return m;
}

// The mesh an STL file can hold: vertices in order of first use, all used, no -0.
TriMesh stl_canonical(const TriMesh& m) {
  std::vector<std::int32_t> map(static_cast<size_t>(m.V.rows()), -1);
  TriMesh out;
  out.F.resize(m.F.rows(), 3);
  std::vector<Index> order;
  for (Index f = 0; f < m.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      auto& slot = map[static_cast<size_t>(m.F(f, k))];
      if (slot < 0) {
        slot = static_cast<std::int32_t>(order.size());
        order.push_back(m.F(f, k));
      }
      out.F(f, k) = slot;
    }
  out.V.resize(static_cast<Index>(order.size()), 3);
  for (size_t i = 0; i < order.size(); ++i) out.V.row(static_cast<Index>(i)) = m.V.row(order[i]).array() + 0.0;
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RoundTripCase {
  const char* name;
  const char* ext;
  PlyEncoding ply;
};

class RoundTrip : public ::testing::TestWithParam<RoundTripCase> {};

TEST_P(RoundTrip, BitExact) {
  const TriMesh m = awkward_mesh();
  const ScratchDir scratch;
  const std::string path = scratch.path + "/m." + GetParam().ext;
  WriteOptions o;
  o.ply_encoding = GetParam().ply;
  write_mesh(path, m, o);
  MeshFileInfo info;
  const TriMesh back = read_mesh(path, {}, &info);
  EXPECT_TRUE(same_bits(m.V, back.V));
  EXPECT_TRUE(same_faces(m.F, back.F));
  EXPECT_EQ(info.file_vertices, m.V.rows());
  EXPECT_EQ(info.file_faces, m.F.rows());
  EXPECT_EQ(info.polygons_triangulated, 0);
  // The in-memory serialiser writes the same bytes as the file writer.
  EXPECT_EQ(format_mesh(m, *format_from_extension(path), o), slurp(path));
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(RoundTripCase{"obj", "obj", PlyEncoding::kAscii},
                                           RoundTripCase{"off", "off", PlyEncoding::kAscii},
                                           RoundTripCase{"ply_ascii", "ply", PlyEncoding::kAscii},
                                           RoundTripCase{"ply_le", "ply", PlyEncoding::kBinaryLittleEndian},
                                           RoundTripCase{"ply_be", "ply", PlyEncoding::kBinaryBigEndian}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(StlIo, AsciiRoundTripIsBitExact) {
  const TriMesh m = stl_canonical(awkward_mesh());
  const ScratchDir scratch;
  const std::string path = scratch.path + "/m.stl";
  write_stl(path, m, StlEncoding::kAscii);
  EXPECT_EQ(slurp(path).rfind("solid", 0), 0u);
  MeshFileInfo info;
  const TriMesh back = read_mesh(path, {}, &info);
  EXPECT_TRUE(same_bits(m.V, back.V));
  EXPECT_TRUE(same_faces(m.F, back.F));
  EXPECT_EQ(info.encoding, "ascii");
  EXPECT_EQ(info.file_vertices, 3 * m.F.rows());
  EXPECT_EQ(info.welded_vertices, 3 * m.F.rows() - m.V.rows());
}

TEST(StlIo, BinaryRoundTripOfFloatCoordinatesIsBitExact) {
  TriMesh m = stl_canonical(awkward_mesh());
  // float32 holds neither 1e300 nor the subnormal doubles: keep the rest of the awkward values.
  for (Index i = 0; i < m.V.size(); ++i) m.V.data()[i] = static_cast<float>(std::clamp(m.V.data()[i], -1e30, 1e30)) + 0.0;
  const ScratchDir scratch;
  const std::string path = scratch.path + "/m.stl";
  write_mesh(path, m);  // binary is the default
  EXPECT_NE(slurp(path).rfind("solid", 0), 0u) << "binary STL must not start with 'solid'";
  EXPECT_EQ(fs::file_size(path), 84u + 50u * static_cast<std::uintmax_t>(m.F.rows()));
  MeshFileInfo info;
  const TriMesh back = read_mesh(path, {}, &info);
  EXPECT_EQ(info.encoding, "binary");
  EXPECT_TRUE(same_bits(m.V, back.V));
  EXPECT_TRUE(same_faces(m.F, back.F));
}

TEST(StlIo, WeldingMergesIdenticalPositionsOnly) {
  // Cube fixture: 12 facets, 36 corners, 8 distinct positions.
  for (const char* name : {"cube_solid_header.stl", "cube_ascii.stl"}) {
    SCOPED_TRACE(name);
    MeshFileInfo info;
    const TriMesh m = read_mesh(test::test_data(std::string("ply/") + name), {}, &info);
    EXPECT_EQ(m.V.rows(), 8);
    EXPECT_EQ(m.F.rows(), 12);
    EXPECT_EQ(info.welded_vertices, 28);
    // Numbered in order of first use.
    Index next = 0;
    for (Index f = 0; f < m.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        EXPECT_LE(m.F(f, k), next);
        if (m.F(f, k) == next) ++next;
      }
    ReadOptions raw;
    raw.weld_stl = false;
    const TriMesh u = read_mesh(test::test_data(std::string("ply/") + name), raw);
    EXPECT_EQ(u.V.rows(), 36);
    for (Index f = 0; f < u.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(u.F(f, k), 3 * f + k);
        EXPECT_EQ(u.V.row(u.F(f, k)), m.V.row(m.F(f, k)));
      }
  }
  // Positions one ulp apart stay apart; -0 and +0 are one position.
  const std::string stl =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
      "facet normal 0 0 1\nouter loop\nvertex -0 0 0\nvertex 1.0000000000000002 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
      "endsolid t\n";
  const TriMesh w = parse_mesh(stl, "t.stl");
  EXPECT_EQ(w.V.rows(), 4);
  EXPECT_EQ(w.F(1, 0), 0);
  EXPECT_EQ(w.F(1, 1), 3);
  EXPECT_FALSE(std::signbit(w.V(0, 0)));
}

TEST(StlIo, BinaryRefusesCoordinatesBeyondFloat) {
  TriMesh m = grid_plane(1);
  m.V(0, 0) = 1e300;
  const ScratchDir scratch;
  const std::string& dir = scratch.path;
  EXPECT_THROW(write_mesh(dir + "/m.stl", m), InvalidInputError);
  EXPECT_TRUE(fs::is_empty(dir));
  write_stl(dir + "/m.stl", m, StlEncoding::kAscii);  // ascii holds doubles
  EXPECT_EQ(read_mesh(dir + "/m.stl").V(0, 0), 1e300);
}

// The cube of tests/data/make_io_fixtures.py (8 vertices, 6 outward quads).
TriMesh fixture_cube() {
  const double base[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  TriMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << base[i][0] * 2.5 - 1.25, base[i][1] * 0.5 + 0.125, base[i][2] * -3.0;
  m.F.resize(12, 3);
  for (int q = 0; q < 6; ++q) {
    const int r[4] = {quads[q][3], quads[q][2], quads[q][1], quads[q][0]};  // reversed in the fixture
    m.F.row(2 * q) << r[0], r[1], r[2];  // convex quad: fan from its first corner
    m.F.row(2 * q + 1) << r[0], r[2], r[3];
  }
  return m;
}

TEST(PlyIo, FixtureEncodingsGiveIdenticalArrays) {
  const TriMesh expected = fixture_cube();
  for (const char* name : {"cube_ascii.ply", "cube_le.ply", "cube_be.ply", "cube_vertex_index_le.ply",
                           "cube_vertex_index_be.ply"}) {
    SCOPED_TRACE(name);
    MeshFileInfo info;
    const TriMesh m = read_mesh(test::test_data(std::string("ply/") + name), {}, &info);
    EXPECT_TRUE(same_bits(expected.V, m.V));
    EXPECT_TRUE(same_faces(expected.F, m.F));
    EXPECT_EQ(info.polygons_triangulated, 6);
    EXPECT_EQ(info.file_faces, 6);
    // Extra properties and elements are skipped and reported.
    std::string skipped;
    for (const auto& s : info.skipped) skipped += s + ";";
    EXPECT_NE(skipped.find("vertex property 'nx' (float)"), std::string::npos) << skipped;
    EXPECT_NE(skipped.find("element 'material' (2 records)"), std::string::npos) << skipped;
    EXPECT_NE(skipped.find("element 'edge' (2 records)"), std::string::npos) << skipped;
    EXPECT_NE(skipped.find("face property 'weight' (double)"), std::string::npos) << skipped;
  }
}

TEST(PlyIo, SameMeshInThreeEncodingsIsIdentical) {
  const TriMesh m = awkward_mesh();
  const ScratchDir scratch;
  const std::string& dir = scratch.path;
  TriMesh back[3];
  const PlyEncoding enc[3] = {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian};
  for (int i = 0; i < 3; ++i) {
    const std::string path = dir + "/m" + std::to_string(i) + ".ply";
    write_ply(path, m, enc[i]);
    MeshFileInfo info;
    back[i] = read_ply(path, {}, &info);
    EXPECT_EQ(info.encoding, to_string(enc[i]));
  }
  for (int i = 1; i < 3; ++i) {
    EXPECT_TRUE(same_bits(back[0].V, back[i].V));
    EXPECT_TRUE(same_faces(back[0].F, back[i].F));
  }
}

TEST(PlyIo, TriangleStripsKeepWindingAndDropStitches) {
  for (const char* name : {"strips_ascii.ply", "strips_le.ply"}) {
    SCOPED_TRACE(name);
    MeshFileInfo info;
    const TriMesh m = read_mesh(test::test_data(std::string("ply/") + name), {}, &info);
    // Strip 0 1 2 3 | -1 | 4 5 6 6: (0,1,2), (2,1,3), (4,5,6); (6,5,6) is a stitch.
    RowMatrixX3i expected(3, 3);
    expected << 0, 1, 2, 2, 1, 3, 4, 5, 6;
    EXPECT_TRUE(same_faces(expected, m.F));
    EXPECT_EQ(info.strip_triangles, 3);
    EXPECT_EQ(info.strip_degenerates_dropped, 1);
    const RowMatrixX3d N = face_normals(m);
    EXPECT_GT(N(0, 2), 0.0);
    EXPECT_GT(N(1, 2), 0.0);  // the flipped second triangle keeps the strip's winding
  }
}

TEST(PlyIo, ElementWithoutPropertiesAndHugeCountIsSkippedQuickly) {
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement nothing 1099511627776\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string data = ply;
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  data.append(reinterpret_cast<const char*>(v), sizeof v);
  const char face[13] = {3, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0};
  data.append(face, sizeof face);
  const TriMesh m = parse_mesh(data, "x.ply");
  EXPECT_EQ(m.V.rows(), 3);
  EXPECT_EQ(m.F.rows(), 1);
}

TEST(PlyIo, FaceElementBeforeVertexElement) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_index\nelement vertex 3\n"
      "property double z\nproperty double y\nproperty double x\nend_header\n3 2 1 0\n1 2 3\n4 5 6\n7 8 9\n";
  const TriMesh m = parse_mesh(ply, "x.ply");
  ASSERT_EQ(m.V.rows(), 3);
  EXPECT_EQ(m.V(0, 0), 3.0);
  EXPECT_EQ(m.V(2, 2), 7.0);
  EXPECT_EQ(m.F(0, 0), 2);
  EXPECT_EQ(m.F(0, 2), 0);
}

TEST(ObjIo, FaceFormsRelativeIndicesAndIgnoredStatements) {
  const std::string obj =
      "# comment\r\nmtllib x.mtl\no thing\nv 0 0 0 1.0\r\nv 1 0 0 0.2 0.3 0.4\nv\t1 1 0\nv 0 1 0\n"
      "vt 0 0\nvn 0 0 1\ng a b\ns off\nusemtl m\n"
      "f 1/1/1 2/1/1 3/1/1\nf 1//1 3//1 4//1\nf -4/1 -2/1 -1/1\nf 1 2 \\\n 3\nl 1 2\nf 4 1 5\nv 2 2 2\n";
  MeshFileInfo info;
  const TriMesh m = parse_mesh(obj, "x.obj", {}, &info);
  ASSERT_EQ(m.V.rows(), 5);
  RowMatrixX3i expected(5, 3);
  expected << 0, 1, 2, 0, 2, 3, 0, 2, 3, 0, 1, 2, 3, 0, 4;  // the last one references a later vertex
  EXPECT_TRUE(same_faces(expected, m.F));
  EXPECT_EQ(m.V(4, 2), 2.0);
  EXPECT_EQ(info.file_faces, 5);
  std::string skipped;
  for (const auto& s : info.skipped) skipped += s + ";";
  EXPECT_NE(skipped.find("1 'vn' statements"), std::string::npos) << skipped;
  EXPECT_NE(skipped.find("1 'l' statements"), std::string::npos) << skipped;
}

TEST(ObjIo, ErrorsNameFileLineAndProblem) {
  try {
    parse_mesh("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 9001\n", "bad.obj");
    FAIL() << "no exception";
  } catch (const FormatError& e) {
    EXPECT_STREQ(e.what(), "read_obj: bad.obj: line 6: face 1 references vertex 9001, file has 3 vertices");
    EXPECT_EQ(e.line(), 6);
    EXPECT_EQ(e.path(), "bad.obj");
  }
}

// Polygons: triangles stay in file order, each polygon's triangles consecutive, n-2 of them,
// winding kept, areas adding up.
TEST(Triangulation, OrderAndFans) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nv 2 0 0\n"
      "f 1 2 3\nf 1 2 3 4\nf 1 2 3 5 4\nf 2 6 3\n";
  MeshFileInfo info;
  const TriMesh m = parse_mesh(obj, "p.obj", {}, &info);
  RowMatrixX3i expected(7, 3);
  expected << 0, 1, 2, 0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 4, 0, 4, 3, 1, 5, 2;
  EXPECT_TRUE(same_faces(expected, m.F));
  EXPECT_EQ(info.polygons_triangulated, 2);
  EXPECT_EQ(info.polygons_ear_clipped, 0);
  EXPECT_EQ(info.file_faces, 4);
}

double signed_area_z(const TriMesh& m, Index f) {
  const Eigen::RowVector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return 0.5 * (b - a).cross(c - a)[2];
}

TEST(Triangulation, ConcavePolygonIsEarClipped) {
  // A dart: corner 3 (1, 0.5) is reflex; the fan from corner 0 would make a flipped triangle.
  for (const bool reversed : {false, true}) {
    const std::string f = reversed ? "f 5 4 3 2 1\n" : "f 1 2 3 4 5\n";
    MeshFileInfo info;
    const TriMesh m = parse_mesh("v 0 0 0\nv 2 0 0\nv 2 2 0\nv 1 0.5 0\nv 0 2 0\n" + f, "d.obj", {}, &info);
    ASSERT_EQ(m.F.rows(), 3);
    EXPECT_EQ(info.polygons_ear_clipped, 1);
    double total = 0;
    for (Index i = 0; i < 3; ++i) {
      const double a = signed_area_z(m, i);
      EXPECT_GT(reversed ? -a : a, 0.0) << "triangle " << i << " flipped";
      total += a;
    }
    EXPECT_NEAR(total, reversed ? -2.5 : 2.5, 1e-12);
  }
}

TEST(Triangulation, RandomStarPolygonsTiltedInSpace) {
  Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 4 + static_cast<int>(rng.uniform() * 40);
    // Star-shaped (hence simple), usually non-convex, then rotated and shifted into 3D.
    Eigen::Matrix3d R = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized().toRotationMatrix();
    const Eigen::Vector3d shift(rng.normal(), rng.normal(), rng.normal());
    std::ostringstream obj;
    obj.precision(17);
    double area = 0;
    std::vector<Eigen::Vector2d> p(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double t = 2 * M_PI * (i + 0.4 * rng.uniform()) / n, r = 0.3 + rng.uniform();
      p[static_cast<size_t>(i)] = {r * std::cos(t), r * std::sin(t)};
    }
    for (int i = 0; i < n; ++i) {
      const auto& a = p[static_cast<size_t>(i)];
      const auto& b = p[static_cast<size_t>((i + 1) % n)];
      area += 0.5 * (a.x() * b.y() - b.x() * a.y());
      const Eigen::Vector3d q = R * Eigen::Vector3d(a.x(), a.y(), 0) + shift;
      obj << "v " << q.x() << ' ' << q.y() << ' ' << q.z() << '\n';
    }
    obj << "f";
    for (int i = 1; i <= n; ++i) obj << ' ' << i;
    obj << '\n';
    MeshFileInfo info;
    const TriMesh m = parse_mesh(obj.str(), "star.obj", {}, &info);
    ASSERT_EQ(m.F.rows(), n - 2);
    EXPECT_EQ(info.polygons_fan_fallback, 0);
    const Eigen::Vector3d normal = R.col(2);
    double total = 0;
    for (Index f = 0; f < m.F.rows(); ++f) {
      const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      const double s = 0.5 * (b - a).cross(c - a).dot(normal);
      EXPECT_GT(s, -1e-12) << "trial " << trial << ": triangle " << f << " flipped";
      total += s;
    }
    EXPECT_NEAR(total, area, 1e-9 * std::max(1.0, area)) << "trial " << trial;
  }
}

TEST(Triangulation, DegenerateAndHugePolygonsFallBackToFan) {
  MeshFileInfo info;
  TriMesh m = parse_mesh("v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3 4\n", "line.obj", {}, &info);
  EXPECT_EQ(m.F.rows(), 2);
  EXPECT_EQ(info.polygons_fan_fallback, 1);
  // A non-convex polygon with more corners than ear clipping takes.
  std::ostringstream obj;
  const int n = kMaxEarClipCorners + 2;
  for (int i = 0; i < n; ++i) {
    const double r = (i % 2) ? 1.0 : 0.5, t = 2 * M_PI * i / n;
    obj << "v " << r * std::cos(t) << ' ' << r * std::sin(t) << " 0\n";
  }
  obj << "f";
  for (int i = 1; i <= n; ++i) obj << ' ' << i;
  m = parse_mesh(obj.str() + "\n", "big.obj", {}, &info);
  EXPECT_EQ(m.F.rows(), n - 2);
  EXPECT_EQ(info.polygons_fan_fallback, 1);
}

TEST(OffIo, VariantsCommentsAndColours) {
  const std::string off =
      "# leading comment\nCOFF\n# counts next\n4 1 0\n0 0 0 255 0 0 255\n1 0 0 255 0 0 255 # colour\n"
      "1 1 0 0 255 0 255\n\n0 1 0 0 0 255 255\n4 0 1 2 3 1.0 0.0 0.0\n";
  MeshFileInfo info;
  const TriMesh m = parse_mesh(off, "q.off", {}, &info);
  EXPECT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.F.rows(), 2);
  EXPECT_EQ(info.polygons_triangulated, 1);
  const TriMesh same_line = parse_mesh("OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "s.off");
  EXPECT_EQ(same_line.F.rows(), 1);
}

TEST(MeshIo, EmptyMeshNeedsAllowEmpty) {
  EXPECT_THROW(parse_mesh("v 0 0 0\n", "e.obj"), FormatError);
  ReadOptions o;
  o.allow_empty = true;
  const TriMesh m = parse_mesh("v 0 0 0\n", "e.obj", o);
  EXPECT_EQ(m.V.rows(), 1);
  EXPECT_EQ(m.F.rows(), 0);
  // An empty mesh round-trips where the format can say so.
  const ScratchDir scratch;
  const std::string& dir = scratch.path;
  for (const char* ext : {"obj", "off", "ply"}) {
    write_mesh(dir + "/e." + ext, m);
    EXPECT_EQ(read_mesh(dir + "/e." + ext, o).V.rows(), 1);
    EXPECT_THROW(read_mesh(dir + "/e." + ext), FormatError);
  }
}

TEST(MeshIo, FormatFromExtensionAndSniffing) {
  EXPECT_EQ(format_from_extension("a/b.OBJ"), MeshFormat::kObj);
  EXPECT_EQ(format_from_extension("x.Ply"), MeshFormat::kPly);
  EXPECT_EQ(format_from_extension("x.off"), MeshFormat::kOff);
  EXPECT_EQ(format_from_extension("x.STL"), MeshFormat::kStl);
  EXPECT_EQ(format_from_extension("x.ply.gz"), std::nullopt);
  EXPECT_EQ(format_from_extension("dir.obj/x"), std::nullopt);
  const TriMesh m = grid_plane(2);
  const ScratchDir scratch;
  const std::string& dir = scratch.path;
  const struct {
    const char* file;
    MeshFormat format;
  } cases[] = {{"a.obj", MeshFormat::kObj}, {"a.ply", MeshFormat::kPly}, {"a.off", MeshFormat::kOff},
               {"a.stl", MeshFormat::kStl}};
  for (const auto& c : cases) {
    write_mesh(dir + "/" + c.file, m);
    const std::string renamed = dir + "/" + c.file + ".dat";
    fs::rename(dir + "/" + c.file, renamed);
    EXPECT_EQ(sniff_format(slurp(renamed)), c.format) << c.file;
    MeshFileInfo info;
    EXPECT_EQ(read_mesh(renamed, {}, &info).F.rows(), m.F.rows()) << c.file;
    EXPECT_EQ(info.format, c.format);
    ReadOptions forced;
    forced.format = c.format;
    EXPECT_EQ(parse_mesh(slurp(renamed), "noext", forced).F.rows(), m.F.rows());
  }
  write_mesh(dir + "/upper.PLY", m);
  EXPECT_EQ(read_mesh(dir + "/upper.PLY").F.rows(), m.F.rows());
  EXPECT_THROW(write_mesh(dir + "/x.xyz", m), InvalidInputError);
  EXPECT_THROW(parse_mesh("hello", "x.xyz"), InvalidInputError);
}

TEST(MeshIo, WritingIsAtomicAndValidated) {
  const ScratchDir scratch;
  const std::string& dir = scratch.path;
  const TriMesh good = grid_plane(2);
  // Into a missing folder: IoError, nothing created.
  EXPECT_THROW(write_mesh(dir + "/missing/x.obj", good), IoError);
  // Bad indices or non-finite coordinates: refused before anything is written.
  TriMesh bad = good;
  bad.F(3, 1) = 99;
  EXPECT_THROW(write_mesh(dir + "/bad.ply", bad), InvalidInputError);
  bad = good;
  bad.V(2, 0) = std::nan("");
  EXPECT_THROW(write_mesh(dir + "/bad.off", bad), InvalidInputError);
  EXPECT_TRUE(fs::is_empty(dir)) << "a failed write left a file behind";
  // Overwriting replaces the content whole.
  write_mesh(dir + "/x.obj", icosphere(2));
  write_mesh(dir + "/x.obj", good);
  EXPECT_EQ(read_mesh(dir + "/x.obj").F.rows(), good.F.rows());
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u) << "temporary files left behind";
}

TEST(NormalsIo, RoundTripIsBitExact) {
  RowMatrixX3d N = face_normals(awkward_mesh());
  N(0, 0) = -0.0;
  N(1, 1) = 5e-324;
  const ScratchDir scratch;
  const std::string path = scratch.path + "/n.txt";
  write_normals(path, N);
  EXPECT_TRUE(same_bits(N, read_normals(path, N.rows())));
  EXPECT_TRUE(same_bits(N, read_normals(path)));
  EXPECT_THROW(read_normals(path, N.rows() + 1), FormatError);
  EXPECT_THROW(read_normals(path, N.rows() - 1), FormatError);
  N(2, 2) = INFINITY;
  EXPECT_THROW(write_normals(path + "2", N), InvalidInputError);
  EXPECT_FALSE(fs::exists(path + "2"));
}

TEST(NormalsIo, CommentsBlankLinesAndMessages) {
  const RowMatrixX3d N = parse_normals("# header\n0 0 1\n\n  1 0 0  \r\n# c\n0 1 0", "n.txt", 3);
  ASSERT_EQ(N.rows(), 3);
  EXPECT_EQ(N(1, 0), 1.0);
  EXPECT_EQ(N(2, 1), 1.0);
  try {
    parse_normals("0 0 1\n0 0 1\n0 x 1\n", "n.txt", 3);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_STREQ(e.what(), "read_normals: n.txt: line 3: normal 2: bad number 'x'");
  }
  try {
    parse_normals("0 0 1\n", "n.txt", 2);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_STREQ(e.what(), "read_normals: n.txt: file has 1 normals, expected 2 (one per face)");
  }
}

}  // namespace
}  // namespace rgnf
