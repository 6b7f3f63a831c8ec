#pragma once
/// \file laplacian.h
/// Baselines of the evaluation: uniform ("umbrella") Laplacian smoothing and Taubin's λ|μ
/// smoothing (Taubin, "A signal processing approach to fair surface design", SIGGRAPH 1995).
///
/// Both move each vertex by a fraction of its umbrella vector Δv_i = (1/|N(i)|) Σ_{j∈N(i)} (v_j − v_i)
/// over its edge neighbours N(i), all vertices at once (Jacobi). Vertices on boundary or
/// non-manifold edges and unreferenced vertices do not move. O(iterations · #E).

#include "rgnf/types.h"

namespace rgnf {

/// Uniform Laplacian smoothing v ← v + λ Δv, repeated.
struct LaplacianParams {
  double lambda = 0.5;  ///< step λ in (0, 1] (--lambda)
  int iterations = 10;  ///< number of steps (--iterations)
  /// \throw InvalidInputError
  void validate() const;
};

/// #V by 3 smoothed positions (F unchanged). \throw InvalidInputError
RowMatrixX3d laplacian_smooth(const TriMesh& mesh, const LaplacianParams& params = {});

/// Taubin λ|μ smoothing: each iteration is a shrinking step v ← v + λΔv followed by an inflating
/// step v ← v + μΔv with μ < −λ < 0, chosen from the pass-band frequency k_PB = 1/λ + 1/μ
/// (Taubin 1995, Sec. 4: 0 < k_PB < 1, typically 0.01 to 0.1). A low-pass filter without the
/// shrinkage of plain Laplacian smoothing.
struct TaubinParams {
  double lambda = 0.5;  ///< shrinking step λ in (0, 1] (--lambda)
  double kpb = 0.1;     ///< pass-band frequency k_PB in (0, min(1, 1/λ)) (--kpb); μ = 1 / (k_PB − 1/λ)
  int iterations = 10;  ///< number of λ|μ pairs (--iterations)
  /// μ for these λ and k_PB.
  double mu() const { return 1.0 / (kpb - 1.0 / lambda); }
  /// \throw InvalidInputError
  void validate() const;
};

/// #V by 3 smoothed positions (F unchanged). \throw InvalidInputError
RowMatrixX3d taubin_smooth(const TriMesh& mesh, const TaubinParams& params = {});

}  // namespace rgnf
