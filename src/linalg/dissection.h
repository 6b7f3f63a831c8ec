#pragma once
// Pieces shared by the nested dissection orderings (nested_dissection.cpp, hybrid_dissection.cpp).

#include <vector>

#include "rgnf/types.h"

namespace rgnf::detail {

/// A symmetric graph in CSR form: the neighbours of v are adj[xadj[v], xadj[v + 1]).
struct Graph {
  std::vector<int> xadj, adj;
};

/// The graph of a symmetric matrix from the pattern of its lower triangle, diagonal dropped.
Graph symmetric_adjacency(const SparseMatrixd& A);

/// geometric_nested_dissection on a graph given directly (points.rows() == vertices; the same
/// default leaf size).
std::vector<int> geometric_dissection(const Graph& g, const RowMatrixX3d& points, Index leaf_size = 32);

}  // namespace rgnf::detail
