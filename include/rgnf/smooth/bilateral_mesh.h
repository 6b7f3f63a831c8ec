#pragma once
/// \file bilateral_mesh.h
/// Baseline: bilateral mesh denoising (Fleishman, Drori, Cohen-Or, "Bilateral mesh denoising",
/// SIGGRAPH 2003). Each vertex v moves along its normal n by the bilateral average of the heights
/// h_q = n·(q − v) of its neighbours q:
///
///   v ← v + n · Σ_q W_c(|q − v|) W_s(h_q) h_q / Σ_q W_c(|q − v|) W_s(h_q),
///   W_c(t) = exp(−t²/2σc²), W_s(h) = exp(−h²/2σs²),
///
/// over the neighbourhood {q : |q − v| < ρ = 2σc} (the paper's radius), gathered along mesh edges
/// from v. n is the area-weighted normal of v's faces. All vertices move at once per iteration;
/// boundary and unreferenced vertices stay. O(iterations · #V · neighbourhood).

#include "rgnf/types.h"

namespace rgnf {

struct BilateralMeshParams {
  double sigma_c = 1.0;  ///< spatial σc in mean edge lengths of the input (--sigma-c)
  double sigma_s = 0.0;  ///< height (range) σs in mean edge lengths; 0 = per vertex, the standard
                         ///< deviation of the neighbourhood's heights (the paper's choice) (--sigma-s)
  int iterations = 5;    ///< (--iterations)
  /// \throw InvalidInputError
  void validate() const;
};

/// #V by 3 denoised positions (F unchanged). \throw InvalidInputError
RowMatrixX3d bilateral_mesh_denoise(const TriMesh& mesh, const BilateralMeshParams& params = {});

}  // namespace rgnf
