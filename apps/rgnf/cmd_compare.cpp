// rgnf compare MESH GT [--json] [--sharp-angle DEG]: error measures of a mesh against a ground truth.

#include <cmath>
#include <cstdio>
#include <memory>

#include "cli_common.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/io/mesh_io.h"

namespace rgnf::cli {
namespace {

struct CompareArgs {
  std::string mesh;
  std::string gt;
  CompareOptions options;
  bool json = false;
};

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json report_json(const CompareArgs& a, const CompareReport& r) {
  return {{"mesh", a.mesh},
          {"ground_truth", a.gt},
          {"vertices", r.vertices},
          {"faces", r.faces},
          {"gt_vertices", r.gt_vertices},
          {"gt_faces", r.gt_faces},
          {"same_connectivity", r.same_connectivity},
          {"gt_mean_edge_length", r.gt_mean_edge_length},
          {"normal_error_mean_deg", r.normal_error_mean_deg},
          {"normal_error_p95_deg", r.normal_error_p95_deg},
          {"normal_error_max_deg", r.normal_error_max_deg},
          {"dist_to_gt_mean", r.dist_to_gt_mean},
          {"dist_to_gt_max", r.dist_to_gt_max},
          {"dist_from_gt_mean", r.dist_from_gt_mean},
          {"dist_from_gt_max", r.dist_from_gt_max},
          {"hausdorff", r.hausdorff},
          {"distance_unit", "gt mean edge length"},
          {"volume", r.volume},
          {"gt_volume", r.gt_volume},
          {"volume_change", number_or_null(r.volume_change)},
          {"closed", r.closed},
          {"flipped_faces", r.flipped_faces},
          {"sharp_angle_deg", a.options.sharp_angle_deg},
          {"sharp_edges", r.sharp_edges},
          {"dihedral_error_mean_deg", number_or_null(r.dihedral_error_mean_deg)},
          {"dihedral_error_max_deg", number_or_null(r.dihedral_error_max_deg)}};
}

void print_table(const CompareArgs& a, const CompareReport& r) {
  std::printf("%s vs %s (%s connectivity)\n", a.mesh.c_str(), a.gt.c_str(),
              r.same_connectivity ? "same" : "different: faces matched to the nearest GT face");
  std::printf("  normal error (deg)        mean %.3f  p95 %.3f  max %.3f\n", r.normal_error_mean_deg,
              r.normal_error_p95_deg, r.normal_error_max_deg);
  std::printf("  distance (GT mean edge lengths, l_e = %.6g)\n", r.gt_mean_edge_length);
  std::printf("    mesh -> GT              mean %.4f  max %.4f\n", r.dist_to_gt_mean, r.dist_to_gt_max);
  std::printf("    GT -> mesh              mean %.4f  max %.4f\n", r.dist_from_gt_mean, r.dist_from_gt_max);
  std::printf("    Hausdorff               %.4f\n", r.hausdorff);
  if (std::isfinite(r.volume_change)) {
    std::printf("  volume change             %+.4f %%%s\n", 100.0 * r.volume_change,
                r.closed ? "" : "  (open mesh: the volume depends on the origin)");
  } else {
    std::printf("  volume change             - (GT volume is zero)\n");
  }
  std::printf("  flipped faces             %lld\n", static_cast<long long>(r.flipped_faces));
  if (std::isfinite(r.dihedral_error_mean_deg)) {
    std::printf("  sharp-edge dihedral error mean %.3f  max %.3f deg over %lld GT edges turning > %g deg\n",
                r.dihedral_error_mean_deg, r.dihedral_error_max_deg, static_cast<long long>(r.sharp_edges),
                a.options.sharp_angle_deg);
  } else {
    std::printf("  sharp-edge dihedral error - (%s)\n",
                r.sharp_edges == 0 ? "the GT has no sharp edges" : "needs the same connectivity");
  }
}

CommandRunner setup_compare(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  app.add_option("mesh", args->mesh, "Mesh to evaluate")->required();
  app.add_option("gt", args->gt, "Ground truth (same connectivity gives face-by-face errors)")->required();
  app.add_option("--sharp-angle", args->options.sharp_angle_deg, "GT edges turning more than this (deg) are sharp")
      ->capture_default_str();
  app.add_flag("--json", args->json, "Print exactly one JSON object on stdout");
  return [args]() -> int {
    args->options.validate();
    const TriMesh mesh = read_mesh(args->mesh);
    const TriMesh gt = read_mesh(args->gt);
    const CompareReport r = compare_meshes(mesh, gt, args->options);
    if (args->json) {
      std::printf("%s\n", report_json(*args, r).dump(2).c_str());
    } else {
      print_table(*args, r);
    }
    return std::fflush(stdout) == 0 ? kExitOk : kExitIo;
  };
}

const Registrar kRegisterCompare{"compare", "Error measures of a mesh against a ground truth", 41, setup_compare};

}  // namespace
}  // namespace rgnf::cli
