#pragma once
/// \file bilateral_normal.h
/// Baseline: bilateral normal filtering for mesh denoising, local iterative scheme (Zheng, Fu,
/// Au, Tai, "Bilateral normal filtering for mesh denoising", IEEE TVCG 2011), with its vertex
/// update (the iterative scheme of Sun et al. 2007 that Zheng et al. adopt).
///
/// Normal stage, repeated `normal_iterations` times on the input's centroids c and areas A:
///
///   n_i ← normalize( Σ_{j∈N(i)} A_j W_c(|c_i − c_j|) W_s(|n_i − n_j|) n_j ),
///   W_c(x) = exp(−x²/2σc²), W_s(x) = exp(−x²/2σs²),
///
/// where N(i) are the faces sharing a vertex with face i and n are the current (already filtered)
/// normals: unlike Eq. 1 of the rolling guidance filter, the signal itself is iterated.
///
/// Vertex stage, repeated `vertex_iterations` times (boundary vertices fixed):
///
///   v_i ← v_i + (1/|F_i|) Σ_{f∈F_i} n_f (n_f · (c_f − v_i)),
///
/// with F_i the faces of v_i and c_f the current centroids (gradient descent on
/// Σ_f Σ_{(j,k)∈∂f} (n_f · (v_j − v_k))²).

#include "rgnf/types.h"

namespace rgnf {

struct BilateralNormalParams {
  double sigma_c = 1.0;       ///< spatial σc in mean edge lengths of the input (--sigma-c)
  double sigma_s = 0.35;      ///< range σs on unit normals (--sigma-s)
  int normal_iterations = 20; ///< (--normal-iterations)
  int vertex_iterations = 10; ///< (--vertex-iterations)
  /// \throw InvalidInputError
  void validate() const;
};

/// #F by 3 filtered unit normals (the normal stage only). \throw InvalidInputError
RowMatrixX3d bilateral_normal_filter(const TriMesh& mesh, const BilateralNormalParams& params = {});

/// #V by 3 positions moved towards `target_normals` (#F by 3) by `iterations` steps of the vertex
/// update above. \throw InvalidInputError
RowMatrixX3d normal_guided_vertex_update(const TriMesh& mesh, const RowMatrixX3d& target_normals, int iterations);

/// Both stages: #V by 3 denoised positions. \throw InvalidInputError
RowMatrixX3d bilateral_normal_smooth(const TriMesh& mesh, const BilateralNormalParams& params = {});

}  // namespace rgnf
