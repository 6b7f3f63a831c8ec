// Every mesh of ../shared/meshes reads with the counts its MANIFEST.md gives (vertices, faces,
// boundary edges, non-manifold edges, components, closed manifold), and round-trips bit-exactly
// through OBJ, OFF and the three PLY encodings (which give identical arrays).

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rgnf/io/mesh_io.h"
#include "rgnf/mesh/topology.h"
#include "support/test_support.h"

namespace rgnf {
namespace {

namespace fs = std::filesystem;

using test::ScratchDir;

struct ManifestRow {
  std::string file;
  Index vertices = -1, faces = -1, boundary_edges = -1, nonmanifold_edges = -1, components = -1;
  std::string closed;
};

std::string trim(std::string s) {
  const size_t b = s.find_first_not_of(" \t");
  const size_t e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  std::getline(s, cell, '|');  // before the first bar
  while (std::getline(s, cell, '|')) out.push_back(trim(cell));
  if (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

// The table of MANIFEST.md, columns found by their header names.
std::vector<ManifestRow> read_manifest(const std::string& path) {
  std::ifstream in(path);
  std::vector<ManifestRow> rows;
  std::vector<std::string> header;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("|", 0) != 0) continue;
    const auto c = cells(line);
    if (header.empty()) {
      header = c;
      continue;
    }
    if (!c.empty() && c[0].rfind("---", 0) == 0) continue;
    auto col = [&](const std::string& name) -> std::string {
      for (size_t i = 0; i < header.size() && i < c.size(); ++i)
        if (header[i] == name) return c[i];
      return {};
    };
    auto num = [&](const std::string& name) -> Index {
      const std::string v = col(name);
      return v.empty() ? -1 : std::stoll(v);
    };
    ManifestRow r;
    r.file = col("file");
    r.vertices = num("vertices");
    r.faces = num("faces");
    r.boundary_edges = num("boundary edges");
    r.nonmanifold_edges = num("non-manifold edges");
    r.components = num("components");
    r.closed = col("closed manifold");
    rows.push_back(r);
  }
  return rows;
}

bool same(const TriMesh& a, const TriMesh& b) {
  return a.V.rows() == b.V.rows() && a.F.rows() == b.F.rows() &&
         std::memcmp(a.V.data(), b.V.data(), sizeof(double) * static_cast<size_t>(a.V.size())) == 0 &&
         std::memcmp(a.F.data(), b.F.data(), sizeof(std::int32_t) * static_cast<size_t>(a.F.size())) == 0;
}

TEST(SharedMeshes, CountsMatchManifestAndRoundTrip) {
  const std::string manifest = test::shared_mesh("MANIFEST.md");
  if (!fs::exists(manifest)) GTEST_SKIP() << "no " << manifest;
  const auto rows = read_manifest(manifest);
  ASSERT_GE(rows.size(), 10u) << "MANIFEST.md table not understood";
  const ScratchDir scratch;
  const std::string& dir = scratch.path;
  for (const auto& row : rows) {
    SCOPED_TRACE(row.file);
    ASSERT_GE(row.vertices, 0);
    ASSERT_GE(row.faces, 0);
    ASSERT_GE(row.boundary_edges, 0);
    ASSERT_GE(row.nonmanifold_edges, 0);
    ASSERT_GE(row.components, 0);
    MeshFileInfo info;
    const TriMesh m = read_mesh(test::shared_mesh(row.file), {}, &info);
    const ValidationReport r = validate(m, MeshTopology::build(m.F, m.V.rows()));
    EXPECT_EQ(r.vertices, row.vertices);
    EXPECT_EQ(r.faces, row.faces);
    EXPECT_EQ(r.boundary_edges, row.boundary_edges);
    EXPECT_EQ(r.nonmanifold_edges, row.nonmanifold_edges);
    EXPECT_EQ(r.components, row.components);
    EXPECT_EQ(r.closed_manifold() ? "yes" : "no", row.closed);
    EXPECT_EQ(info.file_vertices, row.vertices);

    TriMesh ply[3];
    const PlyEncoding enc[3] = {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian, PlyEncoding::kBinaryBigEndian};
    for (int i = 0; i < 3; ++i) {
      const std::string path = dir + "/m" + std::to_string(i) + ".ply";
      write_ply(path, m, enc[i]);
      ply[i] = read_mesh(path);
      EXPECT_TRUE(same(ply[i], m)) << "PLY " << to_string(enc[i]);
    }
    for (const char* ext : {"obj", "off"}) {
      const std::string path = dir + "/m." + ext;
      write_mesh(path, m);
      EXPECT_TRUE(same(read_mesh(path), m)) << ext;
    }
  }
}

}  // namespace
}  // namespace rgnf
