#pragma once
/// \file vertex_update.h
/// The baselines of Sec. 3.3 and the one entry point the CLI uses for every vertex update:
/// - Sun et al. 2007's iterative update, which the paper compares against (Fig. 3-b),
/// - flip counting (faces whose new normal points against the target),
/// - VertexUpdater: built once per mesh, solve(normals) many times, for any UpdateMethod.

#include <memory>
#include <vector>

#include "rgnf/progress.h"
#include "rgnf/reconstruct/poisson_reconstructor.h"
#include "rgnf/types.h"

namespace rgnf {

/// Sun et al. 2007 vertex update, `iterations` times (Jacobi, all vertices at once):
///
///   v_i ← v_i + 1/|F_i| Σ_{f ∋ i} n̂_f (n̂_f · (c_f − v_i)),
///
/// with c_f the current centroid of face f and F_i the faces around vertex i. This is gradient
/// descent with a per-vertex fixed step on sun_energy, which it never increases. Starts at
/// mesh.V; unreferenced vertices stay. Zero target normals leave their faces out.
/// \param progress called once per iteration (stage "sun"); may cancel.
/// \return #V by 3 positions.
/// \throw InvalidInputError for a bad mesh, wrong shapes, non-finite normals, iterations < 1.
RowMatrixX3d sun_vertex_update(const TriMesh& mesh, const RowMatrixX3d& target_normals, int iterations = 20,
                               const ProgressCallback& progress = {});

/// The energy Sun's update descends: Σ_f Σ_{edges jk of f} (n̂_f · (v_j − v_k))², n̂ normalised
/// (the paper's E(V) without the face-area weights, as Sun et al. iterate it). Units: length².
double sun_energy(const TriMesh& mesh, const RowMatrixX3d& target_normals);

/// Faces whose normal in `mesh` has a negative dot product with their target normal (#F by 3).
/// Faces that became degenerate (zero normal) or have a zero target are not counted.
/// \throw InvalidInputError for wrong shapes.
Index count_flipped_faces(const TriMesh& mesh, const RowMatrixX3d& target_normals);
/// Indices of those faces, ascending.
std::vector<Index> flipped_faces(const TriMesh& mesh, const RowMatrixX3d& target_normals);

/// One vertex update for a fixed reference mesh: the Poisson update (Eq. 2) factorises in the
/// constructor and each solve is a right-hand side; the Sun update has nothing to precompute and
/// iterates from the reference positions in each solve.
class VertexUpdater {
 public:
  /// \param progress reports the factorisation's stages (Poisson only).
  /// \throw as PoissonReconstructor / ReconstructParams::validate.
  VertexUpdater(const TriMeshView& reference, const ReconstructParams& params, const ProgressCallback& progress = {});
  ~VertexUpdater();
  VertexUpdater(VertexUpdater&&) noexcept;
  VertexUpdater& operator=(VertexUpdater&&) noexcept;

  /// New #V by 3 positions for `target_normals` (#F by 3). \param progress per Sun iteration.
  /// \param repair what the Poisson update's flip repair did (left at zero for Sun; optional).
  RowMatrixX3d solve(const RowMatrixX3d& target_normals, const ProgressCallback& progress = {},
                     FlipRepairInfo* repair = nullptr) const;

  const ReconstructParams& params() const;
  /// The Poisson reconstructor, or nullptr for the Sun update.
  const PoissonReconstructor* poisson() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rgnf
