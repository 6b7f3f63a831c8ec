#pragma once
/// \file decompose.h
/// Multi-scale decomposition (level of detail) with the rolling guidance normal filter: the base of
/// the input at each of K increasing scales σ_1 < ... < σ_K (filter at σ_k, then Eq. 2), and the
/// detail layers between consecutive scales,
///
///   D_1 = x − B_1,   D_k = B_{k−1} − B_k  (k = 2..K),   so   x = B_K + D_K + ... + D_1
///
/// telescopes: recombining with unit gains reproduces the input up to rounding (a few ulps of the
/// coordinates). Every base is reconstructed from the input mesh (each at its own σ), so all scales
/// share one factorisation. Layer D_k holds the geometry the filter removes between σ_{k−1} and
/// σ_k: structures whose size is between those scales.
///
/// Detail layers are per-vertex displacement vectors in model coordinates (the difference of
/// positions; exact by construction). A gain g_k scales layer k's vector at each vertex: the
/// displacement from the coarser base B_k to the finer B_{k−1}, which on a textured surface points
/// mostly along B_k's normal (the texture's height) with a small tangential part (how far the
/// vertex slid while that scale was filtered). g = 0 removes that scale of detail, g = 2 doubles
/// its height, g = −1 turns its bumps into dents (approximately: the tangential part flips too).

#include <vector>

#include "rgnf/filter/rolling_guidance.h"
#include "rgnf/progress.h"
#include "rgnf/reconstruct/poisson_reconstructor.h"
#include "rgnf/types.h"

namespace rgnf {

/// Parameters of a decomposition; fields map 1:1 to CLI flags of `rgnf decompose` and Python kwargs.
struct DecomposeParams {
  /// Scales in mean edge lengths, strictly increasing, finest first (--sigma-s, sigma_s).
  std::vector<double> sigma_s{2.0, 4.0, 8.0, 16.0};
  /// Scales in model units; when not empty they replace sigma_s (--sigma-s-abs, sigma_s_abs).
  std::vector<double> sigma_s_abs;
  FilterParams filter;            ///< σr, iterations, backend, threads (its sigma_s fields are ignored)
  ReconstructParams reconstruct;  ///< Eq. 2 for every base (update must be poisson)

  /// \throw InvalidInputError for an empty or non-increasing scale list, non-positive scales,
  ///        update = sun, or invalid filter/reconstruct parameters.
  void validate() const;
};

/// A decomposition of one mesh. K = sigma_s_abs.size() scales.
struct Decomposition {
  RowMatrixX3i F;                    ///< #F by 3 connectivity shared by every layer
  std::vector<double> sigma_s_abs;   ///< the K scales in model units, ascending
  double mean_edge_length = 0.0;     ///< l̄e of the input (sigma_s = sigma_s_abs / l̄e)
  std::vector<RowMatrixX3d> bases;   ///< K bases, #V by 3: bases[k] is the input filtered at sigma_s_abs[k]
  /// K detail layers, #V by 3: details[0] = input − bases[0], details[k] = bases[k−1] − bases[k].
  std::vector<RowMatrixX3d> details;
};

/// Filters the input at each scale and reconstructs each base with one factorisation.
/// \param progress reports the factorisation, then "filter" and "solve" per scale; may cancel.
/// \throw InvalidInputError (bad mesh or parameters), SolverError, CancelledError.
Decomposition decompose(const TriMesh& mesh, const DecomposeParams& params, const ProgressCallback& progress = {});

/// The decomposition for bases already reconstructed from `input` (#V by 3 each, finest first):
/// computes the detail layers. \throw InvalidInputError for mismatched shapes.
Decomposition decomposition_from_bases(const TriMesh& input, std::vector<RowMatrixX3d> bases,
                                       std::vector<double> sigma_s_abs);

/// B_K + Σ_k gains[k]·D_k, accumulated from the coarsest layer to the finest (the order in which unit
/// gains telescope back to the input). `coarsest_base` #V by 3, each detail #V by 3, one gain per
/// detail (finest first). \throw InvalidInputError for mismatched shapes or non-finite gains.
RowMatrixX3d recompose(const RowMatrixX3d& coarsest_base, const std::vector<RowMatrixX3d>& details,
                       const std::vector<double>& gains);
/// recompose(d.bases.back(), d.details, gains).
RowMatrixX3d recompose(const Decomposition& d, const std::vector<double>& gains);

}  // namespace rgnf
