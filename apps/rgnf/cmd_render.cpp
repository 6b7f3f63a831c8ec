// rgnf render MESH -o OUT.png [--size WxH] [--view front|back|left|right|top|bottom|iso|AZ,EL]
//             [--color none|angle-diff|flips] [--reference REF | --normals FILE] [--max-angle DEG]
//             [--shading smooth|flat] [--frame-of MESH] [--title TEXT] [--json]
// Headless pictures (OSMesa): plain, the paper's Fig. 2 colour coding, or flipped faces in red.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.h"
#include "rgnf/errors.h"
#include "rgnf/eval/image.h"
#include "rgnf/eval/metrics.h"
#include "rgnf/eval/render.h"
#include "rgnf/io/mesh_io.h"
#include "rgnf/mesh/geometry.h"

namespace rgnf::cli {
namespace {

struct RenderArgs {
  std::string mesh;
  std::string output;
  std::string size = "1024x768";
  std::string view = "iso";
  std::string color = "none";
  std::string reference;
  std::string normals;
  double max_angle = 0.0;
  std::string shading = "smooth";
  double crease = 40.0;
  int supersample = 3;
  bool no_ao = false;
  double zoom = 1.0;
  std::string frame_of;
  std::string title;
  bool json = false;
  bool quiet = false;
};

void parse_size(const std::string& text, int& w, int& h) {
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2)
    throw InvalidInputError("render: --size must look like 1024x768, got '" + text + "'");
}

// A round number at or above v (1, 2, 5 steps) for the colour scale.
double nice_ceiling(double v) {
  if (!(v > 0.0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(v)));
  for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= v * (1 - 1e-12)) return m * p;
  return 10.0 * p;
}

CommandRunner setup_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  app.add_option("mesh", args->mesh, "Mesh to render")->required();
  app.add_option("-o,--output", args->output, "PNG file to write")->required();
  app.add_option("--size", args->size, "Image size WxH in pixels")->capture_default_str();
  app.add_option("--view", args->view, "front, back, left, right, top, bottom, iso, or AZ,EL in degrees")
      ->capture_default_str();
  app.add_option("--color", args->color,
                 "none; angle-diff: angle between MESH's face normals and the reference's, blue (0) to red "
                 "(--max-angle), as the paper's Fig. 2; flips: faces whose normal opposes the reference's in red")
      ->check(CLI::IsMember({"none", "angle-diff", "flips"}))
      ->capture_default_str();
  app.add_option("--reference", args->reference, "Reference mesh for --color (same faces as MESH)");
  app.add_option("--normals", args->normals, "Reference per-face normals file for --color (one 'nx ny nz' per face)");
  app.add_option("--max-angle", args->max_angle, "Angle (deg) shown red by angle-diff; 0 = the 99th percentile, rounded up");
  app.add_option("--shading", args->shading, "smooth (vertex normals) or flat (face normals)")
      ->check(CLI::IsMember({"smooth", "flat"}))
      ->capture_default_str();
  app.add_option("--crease-angle", args->crease, "Smooth shading keeps edges turning more than this (deg) sharp")
      ->capture_default_str();
  app.add_option("--supersample", args->supersample, "Anti-aliasing factor 1..4")->capture_default_str();
  app.add_flag("--no-ao", args->no_ao, "No ambient occlusion");
  app.add_option("--zoom", args->zoom, "Zoom factor (> 1 is closer)")->capture_default_str();
  app.add_option("--frame-of", args->frame_of, "Frame the camera on this mesh instead (same camera for several pictures)");
  app.add_option("--title", args->title, "Caption in the top-left corner");
  app.add_flag("--json", args->json, "Print exactly one JSON object on stdout");
  app.add_flag("-q,--quiet", args->quiet, "Print nothing on stderr on success");
  return [args]() -> int {
    RenderOptions o;
    parse_size(args->size, o.width, o.height);
    o.view = parse_view(args->view);
    o.shading = args->shading == "flat" ? Shading::kFlat : Shading::kSmooth;
    o.supersample = args->supersample;
    o.crease_angle_deg = args->crease;
    o.ambient_occlusion = !args->no_ao;
    o.zoom = args->zoom;
    o.validate();
    if (args->color == "none" && (!args->reference.empty() || !args->normals.empty()))
      throw InvalidInputError("render: --reference/--normals need --color angle-diff or flips");
    if (args->color != "none" && args->reference.empty() == args->normals.empty())
      throw InvalidInputError("render: --color " + args->color + " needs exactly one of --reference REF or --normals FILE");
    if (!(args->max_angle >= 0.0 && std::isfinite(args->max_angle)))
      throw InvalidInputError("render: --max-angle must be >= 0");
    const std::string ext = std::filesystem::path(args->output).extension().string();
    if (ext != ".png" && ext != ".PNG") throw InvalidInputError("render: " + args->output + ": the output must be a .png file");
    std::vector<std::string> inputs{args->mesh};
    for (const auto* p : {&args->reference, &args->normals, &args->frame_of})
      if (!p->empty()) inputs.push_back(*p);
    ensure_not_an_input(args->output, inputs);
    const std::filesystem::path folder = std::filesystem::path(args->output).parent_path();
    std::error_code ec;
    if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
      throw IoError("render: cannot create " + args->output + ": no folder " + folder.string(), args->output);

    Console console(args->quiet || args->json);
    Stopwatch watch;
    const TriMesh mesh = read_mesh(args->mesh);
    if (!args->frame_of.empty()) o.frame = frame_of(read_mesh(args->frame_of));
    nlohmann::json j = {{"mesh", args->mesh}, {"output", args->output}, {"width", o.width}, {"height", o.height},
                        {"view", {o.view.azimuth_deg, o.view.elevation_deg}}, {"color", args->color}};
    RowMatrixX3d colors;
    double max_angle = 0.0;
    if (args->color != "none") {
      RowMatrixX3d ref;
      if (!args->reference.empty()) {
        const TriMesh r = read_mesh(args->reference);
        if (r.F.rows() != mesh.F.rows())
          throw InvalidInputError("render: " + args->reference + " has " + std::to_string(r.F.rows()) + " faces, " +
                                  args->mesh + " has " + std::to_string(mesh.F.rows()) + ": --color needs the same faces");
        ref = face_normals(r);
      } else {
        ref = read_normals(args->normals, mesh.F.rows());
        for (Index f = 0; f < ref.rows(); ++f) {
          const double n = ref.row(f).norm();
          if (n > 0.0) ref.row(f) /= n;
        }
      }
      const RowMatrixX3d N = face_normals(mesh);
      if (args->color == "angle-diff") {
        const VectorXd ang = angles_deg(N, ref);
        if (args->max_angle > 0.0) {
          max_angle = args->max_angle;
        } else {
          VectorXd sorted = ang;
          std::sort(sorted.data(), sorted.data() + sorted.size());
          max_angle = nice_ceiling(std::max(1.0, sorted(static_cast<Index>(0.99 * static_cast<double>(sorted.size() - 1)))));
        }
        colors = angle_colors(ang, max_angle);
        j["max_angle_deg"] = max_angle;
        j["mean_angle_deg"] = ang.mean();
      } else {
        const auto flipped = opposing_faces(N, ref);
        colors = highlight_colors(mesh.F.rows(), flipped, o.base_color);
        j["flipped_faces"] = flipped.size();
      }
    }
    Image img = render_mesh(mesh, o, colors.rows() ? &colors : nullptr);
    if (args->color == "angle-diff") {
      char label[32];
      std::snprintf(label, sizeof label, "%g DEG", max_angle);
      draw_color_bar(img, "0", label);
    }
    if (!args->title.empty()) {
      const int scale = std::max(1, o.height / 240);
      draw_text(img, 6 * scale, 6 * scale, args->title, scale, {40, 40, 45, 255});
    }
    write_png(args->output, img);
    j["seconds"] = watch.seconds();
    if (args->json) {
      std::printf("%s\n", j.dump(2).c_str());
      return std::fflush(stdout) == 0 ? kExitOk : kExitIo;
    }
    std::string extra;
    if (j.contains("max_angle_deg")) extra = ", red = " + j["max_angle_deg"].dump() + " deg";
    if (j.contains("flipped_faces")) extra = ", " + j["flipped_faces"].dump() + " flipped faces in red";
    console.info("wrote " + args->output + " (" + std::to_string(o.width) + "x" + std::to_string(o.height) + extra + ")");
    return kExitOk;
  };
}

const Registrar kRegisterRender{"render", "Render a mesh to PNG (headless), optionally colour-coded", 43, setup_render};

}  // namespace
}  // namespace rgnf::cli
