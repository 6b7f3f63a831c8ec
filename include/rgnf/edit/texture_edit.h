#pragma once
/// \file texture_edit.h
/// Geometry texture editing (Wang et al. 2015, Sec. 4.2): reconstruct from target gradients
/// interpolated or extrapolated between the input's own and the filtered mesh's,
///
///   E_Edit = Σ_i A_i/Ā Σ_k |∇g_{i,k} − (t·∇f⁰_{i,k} + (1 − t)·∇f̂_{i,k})|² + λ E_smooth / l̄e,
///
/// t = 1 keeps the texture, t = 0 removes it (the result of `rgnf filter`), t > 1 exaggerates it,
/// t < 0 engraves it (bumps become dents). Only the right-hand side of Eq. 2 changes with t, so one
/// PoissonReconstructor (one factorisation) serves every t, and one filter run every t.
///
/// Since the minimiser is linear in the targets, x(t) = t·x(1) + (1 − t)·x(0) exactly: the
/// displacement of the edited mesh from the texture-free result scales with t.

#include <vector>

#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/progress.h"
#include "rgnf/reconstruct/poisson_reconstructor.h"
#include "rgnf/types.h"

namespace rgnf {

/// Largest |t| accepted (values beyond it fold every face; they are almost certainly a typo).
inline constexpr double kMaxEditT = 1000.0;

/// The two gradient fields E_Edit blends, for one reference mesh and one filter run.
struct EditGradients {
  FaceGradients reference;  ///< ∇f⁰: the input's own gradients (PoissonReconstructor::reference_gradients), #F by 9
  FaceGradients filtered;   ///< ∇f̂: the targets of the filtered normals (PoissonReconstructor::target_gradients), #F by 9
};

/// ∇f⁰ and ∇f̂ for `filtered_normals` (#F by 3), with the reconstructor's target mode.
/// \throw InvalidInputError for a wrong shape or non-finite normals.
EditGradients edit_gradients(const PoissonReconstructor& reconstructor, const RowMatrixX3d& filtered_normals);

/// E_Edit's targets t·∇f⁰ + (1 − t)·∇f̂ for one t on every face. #F by 9. t = 0 gives ∇f̂ bit for bit.
/// \throw InvalidInputError for non-finite t, |t| > kMaxEditT or mismatched shapes.
FaceGradients blend_gradients(const EditGradients& gradients, double t);
/// The same with one t per face (`face_t`, #F): what ROI editing uses.
FaceGradients blend_gradients(const EditGradients& gradients, const VectorXd& face_t);

/// Positions minimising E_Edit for `t` (#V by 3): solve_gradients(blend_gradients(g, t)).
/// `reconstructor` must be the one `gradients` was computed with (same mesh, no fixed vertices for a
/// global edit). O(nnz of the factor) per call.
/// \throw InvalidInputError as blend_gradients.
RowMatrixX3d edit_positions(const PoissonReconstructor& reconstructor, const EditGradients& gradients, double t);

/// Parameters of a texture edit; fields map 1:1 to CLI flags of `rgnf edit` and Python kwargs.
struct TextureEditParams {
  std::vector<double> t{2.0};     ///< one result per value (--t, t); 1 keeps, 0 removes, > 1 exaggerates, < 0 engraves
  FilterParams filter;            ///< the rolling guidance filter (Eq. 1): --sigma-s, --sigma-r, ...
  ReconstructParams reconstruct;  ///< Eq. 2's λ, target mode, solver (update must be poisson)

  /// \throw InvalidInputError for an empty t list, non-finite t, |t| > kMaxEditT, update = sun, or
  ///        invalid filter/reconstruct parameters.
  void validate() const;
};

/// What texture_edit returns.
struct TextureEditResult {
  std::vector<RowMatrixX3d> positions;  ///< #V by 3 per value of params.t, in that order
  RowMatrixX3d filtered_normals;        ///< #F by 3 output of the filter (the t = 0 targets)
  double sigma_s_abs = 0.0;             ///< spatial σ used, model units
  FilterBackend backend = FilterBackend::kExact;  ///< the filter backend that ran
  ReconstructInfo reconstruct;          ///< the factorisation's statistics
};

/// One filter run, one factorisation, one solve per t.
/// \param progress reports "filter", then the factorisation's stages, then "edit" per t; may cancel.
/// \throw InvalidInputError (bad mesh or parameters), SolverError, CancelledError.
TextureEditResult texture_edit(const TriMesh& mesh, const TextureEditParams& params,
                               const ProgressCallback& progress = {});

}  // namespace rgnf
