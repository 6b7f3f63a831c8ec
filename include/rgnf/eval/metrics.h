#pragma once
/// \file metrics.h
/// Error measures of a processed mesh against a ground truth (`rgnf compare`, the benchmark):
/// face-normal angular error, vertex-to-surface distances both ways, volume change, flipped faces
/// and the error of the dihedral angles on the ground truth's sharp edges.
///
/// Angles between face normals are in degrees. Distances are reported in multiples of the ground
/// truth's mean edge length \f$\bar{l}_e\f$ so that numbers are comparable across cases and scales.

#include <cstdint>
#include <vector>

#include "rgnf/mesh/topology.h"
#include "rgnf/types.h"

namespace rgnf {

/// #rows angles in degrees between corresponding rows of A and B (#rows by 3, unit or zero
/// vectors; a zero row gives 90). atan2-based, accurate near 0 and 180.
VectorXd angles_deg(const RowMatrixX3d& A, const RowMatrixX3d& B);

/// The "turning" angle at every edge in degrees: the angle between the normals of its two faces
/// (0 = flat, 90 = a cube edge; 180 minus the interior dihedral angle). NaN for boundary and
/// non-manifold edges. #E values in the order of topology.edges().
VectorXd edge_turning_angles_deg(const RowMatrixX3d& face_normals, const MeshTopology& topology);

/// Edges (indices into topology.edges()) whose turning angle exceeds `threshold_deg`.
std::vector<std::int32_t> sharp_edges(const TriMesh& mesh, const MeshTopology& topology, double threshold_deg = 60.0);

/// Signed volume enclosed by the mesh (divergence theorem, Σ_f v0·(v1×v2)/6): the volume of a
/// closed, outward-oriented mesh; for an open mesh the value depends on the origin.
double signed_volume(const TriMesh& mesh);

/// Faces whose normal points away from the reference normal (dot product < 0); both #F by 3.
std::vector<std::int32_t> opposing_faces(const RowMatrixX3d& normals, const RowMatrixX3d& reference_normals);

/// Unsigned distance from each row of P (#P by 3) to the surface `surface` (nearest point of any
/// triangle), computed with an AABB tree: O((#F + #P) log #F). `nearest_face`, when given, receives
/// the face the nearest point lies on.
VectorXd point_to_surface_distances(const RowMatrixX3d& P, const TriMesh& surface,
                                    VectorXi* nearest_face = nullptr);

/// Options of compare_meshes().
struct CompareOptions {
  double sharp_angle_deg = 60.0;  ///< GT edges turning more than this are "sharp" (--sharp-angle)
  void validate() const;
};

/// What `rgnf compare MESH GT` reports. Distances in units of the GT's mean edge length.
struct CompareReport {
  Index vertices = 0;
  Index faces = 0;
  Index gt_vertices = 0;
  Index gt_faces = 0;
  bool same_connectivity = false;  ///< F equal: normals and edges are compared face by face
  double gt_mean_edge_length = 0;  ///< \f$\bar{l}_e\f$ of GT, the unit of the distances

  /// Face-normal angular error in degrees. With the same connectivity face f is compared with
  /// GT face f; otherwise with the GT face nearest to f's centroid.
  double normal_error_mean_deg = 0;
  double normal_error_p95_deg = 0;
  double normal_error_max_deg = 0;

  double dist_to_gt_mean = 0;    ///< mean over MESH vertices of the distance to the GT surface
  double dist_to_gt_max = 0;     ///< max of the same (one-sided Hausdorff)
  double dist_from_gt_mean = 0;  ///< mean over GT vertices of the distance to the MESH surface
  double dist_from_gt_max = 0;
  double hausdorff = 0;          ///< max of both one-sided maxima (vertex-sampled Hausdorff)

  double volume = 0;         ///< signed_volume(MESH)
  double gt_volume = 0;      ///< signed_volume(GT)
  double volume_change = 0;  ///< (volume - gt_volume) / |gt_volume|; NaN if gt_volume == 0
  bool closed = false;       ///< MESH and GT both closed manifolds (volume meaningful)

  Index flipped_faces = 0;  ///< faces whose normal opposes the matched GT face's normal

  Index sharp_edges = 0;                ///< GT edges turning more than sharp_angle_deg
  double dihedral_error_mean_deg = 0;   ///< mean |turning(MESH) - turning(GT)| on them; NaN if none or different F
  double dihedral_error_max_deg = 0;
};

/// Compares `mesh` with the ground truth `gt`. Both must be valid meshes (check_mesh).
/// \throw InvalidInputError for invalid meshes or options.
CompareReport compare_meshes(const TriMesh& mesh, const TriMesh& gt, const CompareOptions& options = {});

}  // namespace rgnf
