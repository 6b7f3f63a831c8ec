// rgnf info MESH [--json]: counts and the validation report of a mesh file.

#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "rgnf/io/mesh_io.h"
#include "rgnf/mesh/geometry.h"
#include "rgnf/mesh/topology.h"

namespace rgnf::cli {
namespace {

struct InfoArgs {
  std::string mesh;
  bool json = false;
};

nlohmann::json info_report(const std::string& path, const TriMesh& mesh, const MeshFileInfo& file,
                           const ValidationReport& r) {
  const BoundingBox box = bounding_box(mesh.V);
  nlohmann::json j;
  j["file"] = path;
  j["format"] = std::string(to_string(file.format));
  j["encoding"] = file.encoding;
  j["file_bytes"] = file.file_bytes;
  j["vertices"] = r.vertices;
  j["faces"] = r.faces;
  j["edges"] = r.edges;
  j["file_vertices"] = file.file_vertices;
  j["file_faces"] = file.file_faces;
  j["boundary_edges"] = r.boundary_edges;
  j["nonmanifold_edges"] = r.nonmanifold_edges;
  j["nonmanifold_vertices"] = r.nonmanifold_vertices;
  j["components"] = r.components;
  j["degenerate_faces"] = r.degenerate_faces;
  j["duplicate_faces"] = r.duplicate_faces;
  j["unreferenced_vertices"] = r.unreferenced_vertices;
  j["inconsistent_edges"] = r.inconsistent_edges;
  j["consistently_oriented"] = r.inconsistent_edges == 0;
  j["closed_manifold"] = r.closed_manifold();
  j["euler_characteristic"] = r.euler_characteristic;
  // Genus only where it is defined: closed, consistently oriented manifolds, summed over components.
  if (r.closed_manifold() && r.inconsistent_edges == 0 && (2 * r.components - r.euler_characteristic) % 2 == 0) {
    j["genus"] = (2 * r.components - r.euler_characteristic) / 2;
  } else {
    j["genus"] = nullptr;
  }
  j["mean_edge_length"] = mean_edge_length(mesh);
  j["bbox_min"] = {box.min[0], box.min[1], box.min[2]};
  j["bbox_max"] = {box.max[0], box.max[1], box.max[2]};
  j["bbox_diagonal"] = box.diagonal();
  j["triangulated_polygons"] = file.polygons_triangulated;
  j["ear_clipped_polygons"] = file.polygons_ear_clipped;
  j["fan_fallback_polygons"] = file.polygons_fan_fallback;
  j["strip_triangles"] = file.strip_triangles;
  j["strip_degenerates_dropped"] = file.strip_degenerates_dropped;
  j["welded_vertices"] = file.welded_vertices;
  j["skipped"] = file.skipped;
  return j;
}

void print_table(const nlohmann::json& j, double read_seconds) {
  std::printf("%s: %s %s, %lld bytes, read in %.3f s\n", j["file"].get<std::string>().c_str(),
              j["format"].get<std::string>().c_str(), j["encoding"].get<std::string>().c_str(),
              static_cast<long long>(j["file_bytes"].get<std::int64_t>()), read_seconds);
  auto row = [&](const char* label, const std::string& value) { std::printf("  %-26s %s\n", label, value.c_str()); };
  auto num = [&](const char* label, const char* key) { row(label, j[key].dump()); };
  auto yes = [&](const char* key) { return std::string(j[key].get<bool>() ? "yes" : "no"); };
  num("vertices", "vertices");
  num("faces (triangles)", "faces");
  num("edges", "edges");
  num("boundary edges", "boundary_edges");
  num("non-manifold edges", "nonmanifold_edges");
  num("non-manifold vertices", "nonmanifold_vertices");
  num("components", "components");
  num("degenerate faces", "degenerate_faces");
  num("duplicate faces", "duplicate_faces");
  num("unreferenced vertices", "unreferenced_vertices");
  row("inconsistent edges", j["inconsistent_edges"].dump() + (j["consistently_oriented"].get<bool>()
                                                                   ? " (consistently oriented)"
                                                                   : " (orientation flips across these edges)"));
  row("closed manifold", yes("closed_manifold"));
  num("Euler characteristic", "euler_characteristic");
  row("genus", j["genus"].is_null() ? std::string("- (not a closed oriented manifold)") : j["genus"].dump());
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.6g", j["mean_edge_length"].get<double>());
  row("mean edge length", buf);
  const auto& mn = j["bbox_min"];
  const auto& mx = j["bbox_max"];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g, %.6g] .. [%.6g, %.6g, %.6g]", mn[0].get<double>(), mn[1].get<double>(),
                mn[2].get<double>(), mx[0].get<double>(), mx[1].get<double>(), mx[2].get<double>());
  row("bounding box", buf);
  std::snprintf(buf, sizeof buf, "%.6g", j["bbox_diagonal"].get<double>());
  row("bbox diagonal", buf);
  num("file vertex records", "file_vertices");
  num("file face records", "file_faces");
  row("triangulated polygons", j["triangulated_polygons"].dump() + " (ear-clipped " +
                                   j["ear_clipped_polygons"].dump() + ", fan fallback " +
                                   j["fan_fallback_polygons"].dump() + ")");
  if (j["strip_triangles"].get<Index>() > 0) {
    row("strip triangles", j["strip_triangles"].dump() + " (" + j["strip_degenerates_dropped"].dump() +
                               " degenerate stitches dropped)");
  }
  if (j["format"] == "stl") num("welded STL corners", "welded_vertices");
  for (const auto& s : j["skipped"]) row("skipped", s.get<std::string>());
}

CommandRunner setup_info(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  app.add_option("mesh", args->mesh, "Mesh file (.obj, .ply, .off, .stl)")->required();
  app.add_flag("--json", args->json, "Print exactly one JSON object on stdout");
  return [args]() {
    MeshFileInfo file;
    Stopwatch watch;
    const TriMesh mesh = read_mesh(args->mesh, {}, &file);
    const double read_seconds = watch.seconds();
    const MeshTopology topology = MeshTopology::build(mesh.F, mesh.V.rows());
    const ValidationReport report = validate(mesh, topology);
    const nlohmann::json j = info_report(args->mesh, mesh, file, report);
    if (args->json) {
      std::printf("%s\n", j.dump(2).c_str());
    } else {
      print_table(j, read_seconds);
    }
    return std::fflush(stdout) == 0 ? kExitOk : kExitIo;
  };
}

const Registrar kRegisterInfo{"info", "Print counts and the validation report of a mesh", 10, setup_info};

}  // namespace
}  // namespace rgnf::cli
