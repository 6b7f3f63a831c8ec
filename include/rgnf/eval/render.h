#pragma once
/// \file render.h
/// Headless, deterministic pictures of meshes (`rgnf render`, the benchmark's contact sheets):
/// offscreen OpenGL through Mesa's OSMesa (llvmpipe, no display needed), shaded with a key, a fill
/// and a rim light over a sky/ground ambient term darkened by ray-cast ambient occlusion, so fine
/// relief reads at a glance; supersampled for smooth edges. Colour modes give the paper's Fig. 2
/// coding (angle between two normal fields, blue to red) and flipped faces in red (Fig. 3).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rgnf/eval/image.h"
#include "rgnf/types.h"

namespace rgnf {

/// Where the camera looks from: azimuth around the +y (up) axis from +z, elevation above the
/// horizon, both in degrees. The camera always looks at the frame's centre with +y up.
struct RenderView {
  double azimuth_deg = 30.0;
  double elevation_deg = 25.0;
};

/// "front" (0,0), "back" (180,0), "left" (-90,0), "right" (90,0), "top" (0,89.9), "bottom"
/// (0,-89.9), "iso" (30,25, the default) or "AZ,EL" in degrees. \throw InvalidInputError
RenderView parse_view(std::string_view text);

enum class Shading {
  kFlat,    ///< one normal per face: every facet visible (honest for normal-filtering results)
  kSmooth,  ///< area-weighted vertex normals interpolated across faces, split at creases
};

/// A fixed camera frame (centre and radius of a bounding sphere), so several meshes can be shown
/// with exactly the same camera.
struct RenderFrame {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1.0;
};
/// The sphere about the bounding-box centre through the farthest vertex.
RenderFrame frame_of(const TriMesh& mesh);

/// Options of render_mesh(); they map to `rgnf render` flags.
struct RenderOptions {
  int width = 1024;                  ///< output size in pixels (--size WxH)
  int height = 768;
  RenderView view;                   ///< (--view)
  Shading shading = Shading::kSmooth;  ///< (--shading smooth|flat)
  int supersample = 3;               ///< rendered at this factor and box-filtered down (--supersample)
  bool ambient_occlusion = true;     ///< ray-cast per-vertex occlusion (--no-ao turns it off)
  double ao_radius_rel = 8.0;        ///< occlusion ray length in mean edge lengths
  double crease_angle_deg = 40.0;    ///< smooth shading does not average across edges turning more (--crease-angle)
  double zoom = 1.0;                 ///< > 1 moves the camera closer (--zoom)
  std::optional<RenderFrame> frame;  ///< camera frame; default frame_of(mesh)
  Eigen::Vector3d base_color{0.78, 0.76, 0.72};  ///< sRGB clay colour of faces without a colour
  void validate() const;
};

/// Renders `mesh` to an image of options.width by options.height (RGBA, opaque background).
/// `face_colors` (#F by 3 sRGB in [0, 1]) colours faces individually when given.
/// Deterministic: the same mesh, options and Mesa build give the same bytes.
/// \throw InvalidInputError for a bad mesh/options, Error when no OSMesa context can be made.
Image render_mesh(const TriMesh& mesh, const RenderOptions& options = {}, const RowMatrixX3d* face_colors = nullptr);

/// sRGB colour map from blue (t = 0) through cyan, green, yellow to red (t = 1); t is clamped.
Eigen::Vector3d blue_to_red(double t);

/// #F by 3 sRGB colours of per-face angles (degrees) on blue_to_red over [0, max_deg].
RowMatrixX3d angle_colors(const VectorXd& angles_deg, double max_deg);

/// #F by 3 colours: `base` everywhere, red on the listed faces.
RowMatrixX3d highlight_colors(Index num_faces, const std::vector<std::int32_t>& faces,
                              const Eigen::Vector3d& base = {0.78, 0.76, 0.72},
                              const Eigen::Vector3d& highlight = {0.86, 0.08, 0.06});

/// Adds a horizontal colour bar for blue_to_red with "0" and `max_label` at its ends, in the
/// lower-left corner of `image`.
void draw_color_bar(Image& image, const std::string& min_label, const std::string& max_label);

}  // namespace rgnf
