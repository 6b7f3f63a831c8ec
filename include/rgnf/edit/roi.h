#pragma once
/// \file roi.h
/// Region-of-interest texture editing (Wang et al. 2015, Sec. 4.2 "Interactive editing", Fig. 7):
/// E_Edit minimised over the vertices of selected regions only, with one or two rings of the
/// regions' boundary vertices fixed, and every vertex outside the regions left exactly where it is.
///
/// Regions are vertex sets S_r (from an index list, the corners of a face list, or a sphere). Let
/// S be their union. The fixed rings are inside S: ring 1 = vertices of S with a mesh neighbour
/// outside S, ring 2 = vertices of S adjacent to ring 1. The free (moving) vertices are S minus
/// the fixed rings; two fixed rings also hold the surface's slope at the rim, which is what
/// hides the seam. The system is Eq. 2 on the whole mesh with every non-free vertex fixed
/// (PoissonReconstructor's fixed vertices): it is factorised once for a set of regions and reused
/// for any t per region. Each face takes the mean of its corners' t, a corner outside every region
/// counting t = 1 (the input's own gradients); a face touching a free vertex has all its corners
/// in S, so inside one region it takes exactly that region's t. Where regions overlap, the later
/// region's t wins. With feather_rings = F > 0 a vertex's t ramps from 1 to its region's t over
/// the first F + 1 rings of free vertices (smoothstep of the ring distance from the fixed ones):
/// the paper's regions are cut with the full t right at the rim, which folds the surface where the
/// rim crosses texture whose sign the edit flips; a ramp spreads that change (measured in
/// docs/applications.md).

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rgnf/edit/texture_edit.h"
#include "rgnf/progress.h"
#include "rgnf/reconstruct/poisson_reconstructor.h"
#include "rgnf/types.h"

namespace rgnf {

/// Vertex indices from text: integers separated by white space or commas; '#' starts a comment to
/// the end of the line. `name` appears in messages. \throw FormatError (bad token, negative value;
/// the message has the line).
std::vector<Index> parse_index_list(std::string_view text, const std::string& name);
/// parse_index_list of a file. \throw IoError, FormatError
std::vector<Index> read_index_file(const std::string& path);

/// The region of a vertex list: sorted, duplicates removed. \throw InvalidInputError for an index
/// outside [0, #V) (the message names `where`) or an empty list.
std::vector<Index> region_from_vertices(const TriMesh& mesh, const std::vector<Index>& vertices,
                                        std::string_view where = "region_from_vertices");
/// The region of a face list: the corners of the faces, sorted and unique.
/// \throw InvalidInputError for an index outside [0, #F) or an empty list.
std::vector<Index> region_from_faces(const TriMesh& mesh, const std::vector<Index>& faces,
                                     std::string_view where = "region_from_faces");
/// The referenced vertices within `radius` (model units) of `center` (closed ball), sorted.
/// \throw InvalidInputError for a non-finite centre, radius <= 0, or a ball holding no vertex.
std::vector<Index> region_from_sphere(const TriMesh& mesh, const Eigen::RowVector3d& center, double radius);

/// Parameters of ROI editing; fields map 1:1 to CLI flags of `rgnf edit` and Python kwargs.
struct RoiParams {
  int fixed_rings = 2;  ///< rings of the regions' boundary vertices held fixed, 1 or 2 (--fixed-rings, fixed_rings)
  int feather_rings = 3;  ///< rings of free vertices over which t ramps up from 1, 0 = none (the paper) (--feather-rings, feather_rings)
  /// \throw InvalidInputError unless fixed_rings is 1 or 2 and feather_rings in [0, 1000].
  void validate() const;
};

/// How the edited surface meets the fixed one. Dihedral angle of an interior edge = the angle
/// between its two faces' normals (0 = flat), degrees. "Seam" edges are the interior edges whose
/// four vertices (two ends, two opposite corners) include both a free and a non-free vertex: the
/// band where the moving surface joins the fixed one. "Inside" edges have four free vertices.
struct RoiSeamReport {
  Index seam_edges = 0;
  double seam_max_increase_deg = 0.0;     ///< max over seam edges of θ_out − θ_in (>= 0): the sharpest jump the edit adds at the rim
  double seam_max_change_deg = 0.0;       ///< max over seam edges of |θ_out − θ_in|
  double seam_max_dihedral_deg = 0.0;     ///< max θ_out over seam edges
  double seam_input_max_dihedral_deg = 0.0;  ///< max θ_in over the same edges
  Index inside_edges = 0;
  double inside_max_change_deg = 0.0;     ///< max |θ_out − θ_in| inside the regions (what the edit does on purpose)
  double inside_max_dihedral_deg = 0.0;   ///< max θ_out inside the regions
  double moved_max = 0.0;                 ///< largest vertex displacement, model units
};

/// The constrained system of one set of regions (factorised once), reusable for any t per region.
class RoiEditor {
 public:
  /// \param regions vertex sets S_r (see region_from_*); indices must be in range.
  /// \param progress reports the factorisation's stages; may cancel.
  /// \throw InvalidInputError (bad mesh or parameters, no region, index out of range, or no free
  ///        vertex left once the rings are fixed), SolverError, CancelledError.
  RoiEditor(const TriMesh& mesh, std::vector<std::vector<Index>> regions, const RoiParams& params = {},
            const ReconstructParams& reconstruct = {}, const ProgressCallback& progress = {});
  ~RoiEditor();
  RoiEditor(RoiEditor&&) noexcept;
  RoiEditor& operator=(RoiEditor&&) noexcept;

  /// Per-face t for one t per region (#F): mean of the corners' t, 1 outside the regions (and
  /// ramped by feather_rings).
  /// \throw InvalidInputError unless region_t has one finite value per region.
  VectorXd face_t(const std::vector<double>& region_t) const;

  /// Edited positions (#V by 3): E_Edit with face_t(region_t) over the free vertices; every other
  /// row is copied from the input bit for bit. `gradients` from edit_gradients(reconstructor(), N̂).
  /// \throw InvalidInputError as face_t and blend_gradients.
  RowMatrixX3d edit(const EditGradients& gradients, const std::vector<double>& region_t) const;

  /// The reconstructor with every non-free vertex fixed (use it for edit_gradients).
  const PoissonReconstructor& reconstructor() const;
  Index num_regions() const;
  /// Per vertex: 1 when it moves, else 0. #V.
  const std::vector<char>& free_mask() const;
  Index num_free() const;
  /// Per vertex: the region it belongs to (the last one listing it), or -1. #V.
  const VectorXi& vertex_region() const;
  /// Per vertex: the ring distance from the nearest non-free vertex (0 for non-free ones). #V.
  const VectorXi& free_depth() const;
  /// Vertices per fixed ring inside S (ring 1 first).
  const std::vector<Index>& ring_sizes() const;

  /// Seam figures of `edited` (#V by 3) against the input. O(#E). Any positions of this mesh can be
  /// measured over this editor's seam band (e.g. a global edit, for comparison).
  RoiSeamReport seam_report(const RowMatrixX3d& edited) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rgnf
